"""Run a spec: ``run(spec, seed) -> RunRecord``, and the judged results of a run.

:func:`execute` builds the run (:func:`~tactile_opt.runs.build.build_run`), calls
:func:`~tactile_opt.exploration.explore` and returns a :class:`RunOutcome`: the record, the
judged truth and the prober's figures. :meth:`RunOutcome.result` is what a study stores per
case and what ``tactile-opt explore --json`` prints under ``metrics`` and ``record``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt.runs.build import Built, build_run
from tactile_opt.runs.spec import RunSpec, check_spec

if TYPE_CHECKING:
    from tactile_opt.exploration import RunRecord
    from tactile_opt.geometry import Primitive

__all__ = ["RunOutcome", "execute", "run", "wall_report"]

#: The parts of a record a study stores (the path and compute times are left out).
STORED_RECORD = ("touch_points", "true_points", "touch_labels", "primitives")


@dataclass(frozen=True, eq=False)
class RunOutcome:
    """A finished run and what it is judged against.

    Parameters
    ----------
    built : Built
        The run's parts (spec, seed, walls, judged environment, map σ, prober).
    record : RunRecord
        What :func:`~tactile_opt.exploration.explore` returned (``extra["spec"]`` holds the
        spec's nested dict).
    wall_time : float
        Wall-clock time of the run [s].
    prober_metrics : dict
        The arm's figures (``arm_time`` [s], ``false_touches``, ``missed_touches``,
        ``median_contact_error`` [m]); empty for the geometric probe.
    """

    built: Built
    record: RunRecord
    wall_time: float
    prober_metrics: dict[str, Any] = field(default_factory=dict)

    @property
    def spec(self) -> RunSpec:
        """The run's spec."""
        return self.built.spec

    @property
    def truth(self) -> dict[str, Primitive]:
        """The judged ground truth, wall by wall."""
        return self.built.truth

    def metrics(self) -> dict[str, Any]:
        """The headline numbers, JSON-ready and free of timing (the same on every machine).

        :meth:`RunRecord.summary` without the compute time, plus ``touches_to_identify``,
        ``motions``, ``n_primitives``, ``primitive_kinds``, per-wall ``walls`` verdicts
        (:func:`wall_report`), the prober's figures and, where the environment has a wall an
        eccentricity would make elliptic (also at e = 0), :func:`bore_metrics` (``elliptic_wall``,
        ``bore_identified``, ``cylinder_identified``, ``bore_kind``, ``ovality``,
        ``ovality_true``).
        """
        record = self.record
        metrics = record.summary()
        metrics.pop("median_compute_s")
        walls = wall_report(record, self.truth)
        metrics.update(
            {
                "touches_to_identify": record.touches_to_identify,
                "motions": int(record.extra.get("motions", 0)),
                "n_primitives": len(record.primitives),
                "primitive_kinds": sorted(p.kind for p in record.primitives),
                "walls": walls,
            }
        )
        metrics.update(self.prober_metrics)
        label = self.built.elliptic_label
        if label in walls:
            metrics.update(bore_metrics(record, self.truth[label], walls, label))
        return metrics

    def result(self) -> dict[str, Any]:
        """JSON-ready ``metrics``, ``record`` (touch points, labels and the final map) and
        ``timing`` (compute times, which vary from run to run) [s]."""
        full = self.record.to_dict(include_path=False)
        ct = np.asarray(self.record.compute_times)
        timing = {
            "median_compute_s": float(np.median(ct)) if ct.size else 0.0,
            "total_compute_s": float(ct.sum()) if ct.size else 0.0,
        }
        return {
            "metrics": self.metrics(),
            "record": {k: full[k] for k in STORED_RECORD},
            "timing": timing,
        }


def wall_report(record: RunRecord, truth: Mapping[str, Primitive]) -> dict[str, Any]:
    """Per ground-truth wall: ``matched``, ``matched_kind``, ``max_error`` (the worst error of
    the kind's identification rule, :meth:`~tactile_opt.kinds.base.PrimitiveKind.dimension_errors`:
    relative for dimensions, the angle between the normals for a plane [rad]; against the
    stand-in of the match's kind for an oval bore matched by a cylinder) and ``identified``
    (within the record's tolerance)."""
    out: dict[str, Any] = {}
    for label, true in truth.items():
        match = next((p for p in record.primitives if p.closest_label == label), None)
        entry: dict[str, Any] = {"kind": true.kind, "matched": match is not None}
        errors = None if match is None else _wall_errors(match.primitive(), true)
        entry["matched_kind"] = None if match is None else match.kind
        entry["max_error"] = None if not errors else float(max(errors.values()))
        entry["identified"] = bool(errors) and entry["max_error"] <= record.tolerance
        out[label] = entry
    return out


def _wall_errors(fitted: Primitive, true: Primitive) -> dict[str, float] | None:
    """The identification errors of ``fitted`` against ``true`` or the stand-in of its kind
    (:meth:`~tactile_opt.kinds.base.PrimitiveKind.stand_ins`); None if no kind matches."""
    from tactile_opt.kinds import kind_of

    for wall in (true, *kind_of(true).stand_ins(true)):
        if wall.kind == fitted.kind:
            return kind_of(wall).dimension_errors(fitted, wall)
    return None


def bore_metrics(
    record: RunRecord, truth: Primitive, walls: Mapping[str, Any], label: str
) -> dict[str, Any]:
    """The elliptic (or would-be elliptic) bore ``label``: ``bore_identified`` (as an elliptic
    cylinder with both semi-axes within tolerance, or as the cylinder of its mean radius),
    ``cylinder_identified`` (the latter), ``bore_kind`` (the kind matched), ``ovality_true``
    and ``ovality`` (the mapped one, ``(a − b)/mean``; 0 for a cylinder, None if unmatched)."""
    from tactile_opt.kinds import kind_of

    entry = walls[label]
    match = next((p for p in record.primitives if p.closest_label == label), None)
    ovality = None
    if match is not None:
        prim = match.primitive()
        ovality = float(kind_of(prim).measures(prim).get("ovality", 0.0))
    return {
        "elliptic_wall": label,
        "bore_identified": bool(entry["identified"]),
        "cylinder_identified": bool(entry["identified"]) and entry["matched_kind"] == "cylinder",
        "bore_kind": entry["matched_kind"],
        "ovality_true": float(kind_of(truth).measures(truth).get("ovality", 0.0)),
        "ovality": ovality,
    }


def _arm_metrics(prober: Any) -> dict[str, Any]:
    evs = prober.evaluations
    errors = [ev.error for ev in evs if ev.detected and np.isfinite(ev.error)]
    return {
        "arm_time": float(prober.elapsed),
        "false_touches": sum(1 for ev in evs if ev.detected and ev.first_center is None),
        "missed_touches": sum(1 for ev in evs if ev.first_center is not None and not ev.detected),
        "median_contact_error": float(np.median(errors)) if errors else None,
    }


def execute(
    spec: RunSpec, seed: int, *, callback: Callable[[dict[str, Any]], None] | None = None
) -> RunOutcome:
    """Build and run ``spec`` with ``seed``.

    Parameters
    ----------
    spec : RunSpec
    seed : int
        The run's seed (>= 0): every random stream of the run is spawned from it.
    callback : callable, optional
        Progress callback of :func:`~tactile_opt.exploration.explore`.

    Returns
    -------
    RunOutcome
    """
    from tactile_opt.exploration import explore

    built = build_run(check_spec(spec), seed)
    tic = time.perf_counter()
    record = explore(
        built.judged,
        spec.strategy.name,
        seed=built.seed,
        noise=spec.noise,
        tolerance=spec.tolerance,
        stop=spec.stop,
        prober=built.prober,
        strategy_options=dict(spec.strategy.options),
        sigma=built.sigma,
        max_touches=spec.limits.max_touches,
        max_path=spec.limits.max_path,
        max_motions=spec.limits.max_motions,
        callback=callback,
    )
    wall = time.perf_counter() - tic
    record = replace(record, extra={**record.extra, "spec": spec.to_dict()})
    arm = {} if built.prober is None else _arm_metrics(built.prober)
    return RunOutcome(built, record, wall, arm)


def run(spec: RunSpec, seed: int) -> RunRecord:
    """The record of ``spec`` run with ``seed`` (see :func:`execute`)."""
    return execute(spec, seed).record
