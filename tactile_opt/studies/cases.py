"""What one case does: run its :class:`~tactile_opt.runs.RunSpec` with its seed through the same
front door as ``tactile-opt explore`` (:func:`tactile_opt.runs.execute`), and return JSON-ready
results.

:func:`run_case` is top level (picklable), so process pools and Dask workers can run it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tactile_opt.runs import build as _build
from tactile_opt.runs.truth import EvaluatedEnvironment, elliptic_wall_label
from tactile_opt.studies.plan import Case

if TYPE_CHECKING:
    from tactile_opt.environments import Environment

__all__ = [
    "EvaluatedEnvironment",
    "build_environment",
    "elliptic_wall_label",
    "judged_environment",
    "map_sigma",
    "run_case",
]


def build_environment(case: Case) -> Environment:
    """The environment of ``case`` (:func:`tactile_opt.runs.build.build_environment` of its
    spec and seed): with an eccentricity > 0 the bore's truth is the ellipse itself (the
    oracle also accepts the cylinder of its mean radius)."""
    return _build.build_environment(case.spec.environment, case.seed)


def judged_environment(case: Case, env: Environment, tip_radius: float) -> Environment:
    """What the map of ``case`` is judged against when the probe reports the centre of a ball
    tip of ``tip_radius`` [m] (see :func:`tactile_opt.runs.build.judged_environment`)."""
    return _build.judged_environment(case.spec.environment, case.seed, env, tip_radius)


def map_sigma(case: Case, env: Environment) -> float:
    """The noise level the map of ``case`` is told [m] (see
    :func:`tactile_opt.runs.build.map_sigma`)."""
    return _build.map_sigma(case.spec, env)


def run_case(case: Case) -> dict[str, Any]:
    """Run one case.

    Returns
    -------
    dict
        :meth:`tactile_opt.runs.RunOutcome.result`: JSON-ready ``metrics``
        (:meth:`RunRecord.summary` without timing, plus ``touches_to_identify``, ``motions``,
        per-wall ``walls`` verdicts and, where the environment has a bore an eccentricity makes
        elliptic (also at e = 0), ``cylinder_identified``), ``record`` (touch points, labels
        and the final map, for Figure 8-style maps) and ``timing`` (compute times, which vary
        from run to run). On the arm the map is judged against :func:`judged_environment`, and
        ``metrics`` adds ``arm_time`` (its simulated time [s]), ``false_touches``,
        ``missed_touches`` and ``median_contact_error`` (encoder-only estimate against
        MuJoCo's tip centre [m]).
    """
    from tactile_opt.runs.execution import execute

    return execute(case.spec, case.seed).result()
