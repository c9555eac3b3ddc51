"""What one case does: build its environment, run :func:`~tactile_opt.exploration.explore`,
and return JSON-ready results.

:func:`run_case` is top level (picklable), so process pools and Dask workers can run it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt.environments.environment import Environment
from tactile_opt.errors import ConfigError

if TYPE_CHECKING:
    from tactile_opt.exploration import RunRecord
    from tactile_opt.geometry import Primitive
    from tactile_opt.studies.plan import Case

__all__ = [
    "EvaluatedEnvironment",
    "build_environment",
    "elliptic_wall_label",
    "judged_environment",
    "run_case",
]

#: Spawn key of the irregular walls' stream under a case's seed (``explore`` uses 0 and 1).
_WALL_STREAM = 2
#: Spawn key of the arm's encoder-noise stream under a case's seed.
_ARM_STREAM = 3


@dataclass(frozen=True, eq=False)
class EvaluatedEnvironment(Environment):
    """An environment judged against a different ground truth than its walls.

    The probe touches the real walls (e.g. an elliptic bore); the oracle compares the map with
    ``evaluation_truth`` (e.g. the circular cylinder of the ellipse's mean radius), label by label.
    """

    evaluation_truth: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        super().__post_init__()
        unknown = sorted(set(self.evaluation_truth) - {s.label for s in self.walls})
        if unknown:
            raise ConfigError(f"evaluation_truth names walls {unknown} not in {self.name!r}")
        object.__setattr__(self, "evaluation_truth", dict(self.evaluation_truth))

    @property
    def ground_truth(self) -> dict[str, Primitive]:
        """The walls' primitives, with those of ``evaluation_truth`` replaced."""
        truth = {s.label: s.primitive for s in self.walls}
        truth.update(self.evaluation_truth)
        return truth

    @classmethod
    def wrap(cls, env: Environment, truth: Mapping[str, Any]) -> EvaluatedEnvironment:
        """``env`` judged against ``truth`` for the labels it names."""
        fields = {f.name: getattr(env, f.name) for f in dataclasses.fields(env) if f.init}
        fields.pop("evaluation_truth", None)
        return cls(**fields, evaluation_truth=truth)


def elliptic_wall_label(env: Environment, requested: str = "auto") -> str:
    """The wall made elliptic: ``requested``, or for ``"auto"`` ``main_bore`` if present, else
    the first cylindrical wall."""
    if requested != "auto":
        return requested
    if "main_bore" in env.labels:
        return "main_bore"
    for s in env.walls:
        if s.primitive.kind == "cylinder":
            return s.label
    raise ConfigError(f"environment {env.name!r} has no cylindrical wall to make elliptic")


def build_environment(case: Case) -> Environment:
    """The environment of ``case``: the named one, with irregular walls and an elliptic bore as
    the case says. With an eccentricity > 0 the result is an :class:`EvaluatedEnvironment`
    judged against the circular cylinder of the ellipse's mean radius (the original bore)."""
    from tactile_opt.environments import get
    from tactile_opt.geometry import Cylinder

    env = get(case.env)
    if case.irregularity > 0:
        wall_seed = np.random.SeedSequence(case.seed, spawn_key=(_WALL_STREAM,))
        env = env.with_irregular_walls(
            case.irregularity,
            correlation_length=case.correlation_length,
            seed=int(wall_seed.generate_state(1)[0]),
        )
    if case.eccentricity > 0:
        label = elliptic_wall_label(env, case.elliptic_wall)
        circle = env.surface_spec(label).primitive
        if not isinstance(circle, Cylinder):
            raise ConfigError(f"wall {label!r} of {env.name!r} is a {circle.kind}, not a cylinder")
        env = EvaluatedEnvironment.wrap(
            env.with_elliptic_bore(label, case.eccentricity), {label: circle}
        )
    return env


def _plain(env: Environment) -> Environment:
    """The walls of ``env`` as a plain :class:`Environment` (no evaluation truth): what the
    probe touches (``Environment.eroded`` and friends rebuild plain environments)."""
    if not isinstance(env, EvaluatedEnvironment):
        return env
    return Environment(**{f.name: getattr(env, f.name) for f in dataclasses.fields(Environment)
                          if f.init})  # fmt: skip


def judged_environment(case: Case, env: Environment, tip_radius: float) -> Environment:
    """What the map of ``case`` is judged against when the probe reports the centre of a ball
    tip of ``tip_radius`` [m]: ``env`` (from :func:`build_environment`) eroded by the tip
    radius, and for an elliptic bore the mean-radius circle eroded alike."""
    if tip_radius == 0.0:
        return env
    if isinstance(env, EvaluatedEnvironment):
        # erode the plain walls, then judge against the eroded mean-radius circle
        eroded = _plain(env).eroded(tip_radius)
        circular = build_environment(dataclasses.replace(case, eccentricity=0.0))
        circular = circular.eroded(tip_radius)
        truth = {label: circular.surface_spec(label).primitive for label in env.evaluation_truth}
        return EvaluatedEnvironment.wrap(eroded, truth)
    return env.eroded(tip_radius)


def _arm_prober(case: Case, env: Environment) -> Any:
    from tactile_opt.sim import MujocoProber

    rng = np.random.default_rng(np.random.SeedSequence(case.seed, spawn_key=(_ARM_STREAM,)))
    return MujocoProber(_plain(env), rng=rng)


def map_sigma(case: Case, env: Environment) -> float:
    """The noise level the map is told [m]: the touch noise combined with the walls' expected
    deviation from ideal primitives.

    ``sqrt(noise² + Σ dev²)`` with, for irregular walls, ``dev = irregularity × r`` (r the
    largest wall radius) and, for an elliptic bore, ``dev = (a - b) / (2√2)``, the rms distance
    of the ellipse from its mean circle. A robot mapping a rough bore is configured with the
    roughness it expects; with the touch noise alone the map's 3σ gates would split any wall
    rougher than a millimetre into fragments.
    """
    dev2 = 0.0
    radii = [
        v for p in env.ground_truth.values() for k, v in p.dimensions().items() if "radius" in k
    ]
    if case.irregularity > 0 and radii:
        dev2 += (case.irregularity * max(radii)) ** 2
    if case.eccentricity > 0:
        from tactile_opt.geometry import EllipticCylinder

        for spec in env.surfaces:
            if isinstance(spec.primitive, EllipticCylinder):
                half = spec.primitive.semi_major - spec.primitive.semi_minor
                dev2 += (0.5 * half) ** 2 / 2.0
    return float(np.sqrt(max(case.noise, 1e-4) ** 2 + dev2))


def _wall_report(record: RunRecord, truth: Mapping[str, Primitive]) -> dict[str, Any]:
    """Per ground-truth wall: matched or not, worst relative error, identified within tolerance."""
    from tactile_opt.geometry.frames import axis_angle

    out: dict[str, Any] = {}
    for label, true in truth.items():
        match = next((p for p in record.primitives if p.closest_label == label), None)
        entry: dict[str, Any] = {"kind": true.kind, "matched": match is not None}
        if match is not None:
            if true.kind == "plane":
                fitted = match.primitive()
                err = float(axis_angle(fitted.normal, true.normal))
            else:
                td = true.dimensions()
                err = max(abs(match.dimensions[k] - v) / abs(v) for k, v in td.items())
            entry["max_error"] = float(err)
            entry["identified"] = bool(err <= record.tolerance)
        else:
            entry["max_error"] = None
            entry["identified"] = False
        out[label] = entry
    return out


def run_case(case: Case) -> dict[str, Any]:
    """Run one case.

    Returns
    -------
    dict
        JSON-ready: ``metrics`` (:meth:`RunRecord.summary` without timing, plus
        ``touches_to_identify``, ``motions``, per-wall ``walls`` verdicts and, for an elliptic
        bore (also at e = 0), ``cylinder_identified``: that wall matched by a cylinder of the
        mean radius within tolerance), ``record`` (touch points, labels and the final map, for
        Figure 8-style maps) and ``timing`` (compute times, which vary from run to run).
        On the arm (``case.prober == "arm"``) the walls are touched by the MuJoCo arm, the map
        is judged against :func:`judged_environment`, and ``metrics`` adds ``arm_time`` (its
        simulated time [s]), ``false_touches``, ``missed_touches`` and
        ``median_contact_error`` (encoder-only estimate against MuJoCo's tip centre [m]).
    """
    from tactile_opt.exploration import explore

    env = build_environment(case)
    prober = None
    if case.prober == "arm":
        prober = _arm_prober(case, env)
        env = judged_environment(case, env, prober.tip_radius)
    elif case.prober != "geometric":
        raise ConfigError(f"Case.prober: unknown prober {case.prober!r}; valid: geometric, arm")
    record = explore(
        env,
        case.strategy,
        seed=case.seed,
        noise=case.noise,
        tolerance=case.tolerance,
        stop=case.stop,
        max_touches=case.max_touches,
        max_path=case.max_path,
        sigma=map_sigma(case, env),
        prober=prober,
    )
    metrics = record.summary()
    median_compute = metrics.pop("median_compute_s")
    walls = _wall_report(record, env.ground_truth)
    metrics.update(
        {
            "touches_to_identify": record.touches_to_identify,
            "motions": int(record.extra.get("motions", 0)),
            "n_primitives": len(record.primitives),
            "primitive_kinds": sorted(p.kind for p in record.primitives),
            "walls": walls,
        }
    )
    if prober is not None:
        evs = prober.evaluations
        errors = [ev.error for ev in evs if ev.detected and np.isfinite(ev.error)]
        metrics.update(
            {
                "arm_time": float(prober.elapsed),
                "false_touches": sum(1 for ev in evs if ev.detected and ev.first_center is None),
                "missed_touches": sum(
                    1 for ev in evs if ev.first_center is not None and not ev.detected
                ),
                "median_contact_error": float(np.median(errors)) if errors else None,
            }
        )
    if isinstance(env, EvaluatedEnvironment):
        (label,) = env.evaluation_truth
    else:
        try:
            label = elliptic_wall_label(env, case.elliptic_wall)
        except ConfigError:
            label = None
    if label in walls:  # the bore an eccentricity study makes elliptic (even at e = 0)
        metrics["elliptic_wall"] = label
        metrics["cylinder_identified"] = bool(walls[label]["identified"])
    full = record.to_dict(include_path=False)
    stored = {k: full[k] for k in ("touch_points", "true_points", "touch_labels", "primitives")}
    ct = np.asarray(record.compute_times)
    timing = {
        "median_compute_s": median_compute,
        "total_compute_s": float(ct.sum()) if ct.size else 0.0,
    }
    return {"metrics": metrics, "record": stored, "timing": timing}
