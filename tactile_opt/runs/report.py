"""The report of one run, for people (:func:`report_lines`) and for programs (:func:`report_json`).

Every interval says what it is: the text shows 95 % confidence intervals (± 1.96 σ of each
fitted dimension; for a plane's normal the 95 % cone), the JSON gives ``std_1sigma`` (one
standard deviation) and ``ci95`` (``[lo, hi]``). Where the truth is known the error is given in
% of the true dimension (for a plane, the angle between the normals).
"""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._intervals import Z95, dimension_text
from tactile_opt.runs.execution import RunOutcome

if TYPE_CHECKING:
    from tactile_opt.exploration.record import MappedSummary
    from tactile_opt.geometry import Primitive

__all__ = ["INTERVALS", "Z95", "primitive_json", "report_json", "report_lines"]

#: What the report's intervals are (printed once, and stored in the JSON).
INTERVALS = (
    "± is a 95 % confidence interval (1.96 σ of the fitted dimension; for a plane, the 95 % "
    "cone of its normal); error = (fitted - true) / true"
)


def _verdict(outcome: RunOutcome) -> str:
    record = outcome.record
    if record.identified:
        return f"identified after {record.touches_to_identify} touches"
    return f"NOT identified (stopped by {record.stop_reason})"


def report_lines(outcome: RunOutcome) -> list[str]:
    """The text report of ``outcome``: verdict, stop rule, costs and the fitted map."""
    from tactile_opt.exploration.stop_rules import STOP_RULES

    spec, record = outcome.spec, outcome.record
    lines = [
        f"{record.env} / {spec.strategy.name} / seed {outcome.built.seed}: {_verdict(outcome)} "
        f"(tolerance {100 * spec.tolerance:g} %)",
        *textwrap.wrap(
            f"stop rule {spec.stop}: {STOP_RULES[spec.stop]}",
            96,
            initial_indent="  ",
            subsequent_indent="    ",
        ),
        f"  touches {record.n_touches} (cap {spec.limits.max_touches}), "
        f"path {record.path_length:.3f} m, motion time {record.motion_time:.1f} s (modelled)",
        f"  wall time {outcome.wall_time:.1f} s, "
        f"median compute {1e3 * float(np.median(record.compute_times)):.1f} ms per step",
    ]
    arm = outcome.prober_metrics
    if arm:
        prober = outcome.built.prober
        lines += [
            f"  arm: simulated time {arm['arm_time']:.1f} s in {prober.medium.name}",
            f"  (the map is the wall: tip-centre fits offset by the tip radius "
            f"{1e3 * prober.tip_radius:g} mm, judged against the true walls)",
        ]
    lines += textwrap.wrap(INTERVALS, 96, initial_indent="  ", subsequent_indent="    ")
    truth = outcome.truth
    # the kind column as wide as the longest kind in the map (9: "cylinder" and a space)
    width = max([9, *(len(p.kind) + 1 for p in record.primitives)])
    for p in record.primitives:
        # a wall it identifies (within tolerance), else "~wall" for the closest one, whose true
        # dimensions the errors are then measured against
        wall = p.matched_label or p.closest_label
        true = truth.get(wall) if wall is not None else None
        text = _plane_text(p, true) if p.kind == "plane" else _dimension_text(p, true)
        label = p.matched_label or (f"~{p.closest_label}" if p.closest_label else "-")
        lines.append(f"  #{p.id:<3d} {p.kind:{width}s} {p.n_points:3d} pts  -> {label:13s} {text}")
    return lines


def _dimension_text(p: MappedSummary, true: Primitive | None) -> str:
    return dimension_text(p.dimensions, p.std, true.dimensions() if true is not None else None)


def plane_cone(p: MappedSummary) -> float:
    """The 95 % cone of a fitted plane's normal [rad]: the largest angle of the normal's
    confidence ellipse (NaN without a covariance)."""
    from tactile_opt.segmentation import confidence_quantiles

    if p.covariance is None:
        return float("nan")
    cov = np.asarray(p.covariance, dtype=float)[3:6, 3:6]
    if not np.all(np.isfinite(cov)):
        return float("nan")
    top = max(float(np.linalg.eigvalsh(cov)[-1]), 0.0)
    return float(confidence_quantiles(0.95, 1)[1] * np.sqrt(top))


def _plane_angle(p: MappedSummary, true: Primitive) -> float:
    from tactile_opt.geometry.frames import axis_angle

    normal = np.asarray(p.params[3:6], dtype=float)
    return float(axis_angle(normal, np.asarray(true.to_params()[3:6], dtype=float)))


def _plane_text(p: MappedSummary, true: Primitive | None) -> str:
    normal = np.asarray(p.params[3:6], dtype=float)
    text = "normal (" + ", ".join(f"{c:+.4f}" for c in normal) + ")"
    text += f" ± {np.degrees(plane_cone(p)):.2f}°"
    if true is not None:
        text += f" (true normal {np.degrees(_plane_angle(p, true)):.2f}° away)"
    return text


def primitive_json(p: MappedSummary, true: Primitive | None) -> dict[str, Any]:
    """One fitted primitive, JSON-ready, with labelled intervals and, where the truth is known,
    ``error_pct`` per dimension (a plane: ``normal_error_deg``). ``true`` is the matched wall,
    else the closest one (``closest_label``, ``closest_error``)."""
    out: dict[str, Any] = {
        "id": p.id,
        "kind": p.kind,
        "params": np.asarray(p.params).tolist(),
        "dimensions": dict(p.dimensions),
        "std_1sigma": dict(p.std),
        "ci95": {
            k: [v - Z95 * p.std.get(k, float("nan")), v + Z95 * p.std.get(k, float("nan"))]
            for k, v in p.dimensions.items()
        },
        "n_points": p.n_points,
        "matched_label": p.matched_label,
        "closest_label": p.closest_label,
        "closest_error": p.closest_error,
        "relations": [link.to_dict() for link in p.relations],
        "point_indices": [int(i) for i in p.point_indices],
    }
    if p.tip_params is not None:  # a ball tip: params are the wall's, these the tip centre's
        out["tip_params"] = np.asarray(p.tip_params).tolist()
        out["side"] = int(p.side)
    if p.kind == "plane":
        out["normal_cone95_deg"] = float(np.degrees(plane_cone(p)))
    if true is not None:
        true_dims = true.dimensions()
        out["true_dimensions"] = dict(true_dims)
        out["error_pct"] = {
            k: 100 * (v - true_dims[k]) / abs(true_dims[k])
            for k, v in p.dimensions.items()
            if k in true_dims
        }
        if p.kind == "plane":
            out["normal_error_deg"] = float(np.degrees(_plane_angle(p, true)))
    return out


def report_json(outcome: RunOutcome) -> dict[str, Any]:
    """The JSON report: the record's headline numbers, the fitted map with labelled intervals,
    wall time, the spec and seed, and the study's ``metrics`` and ``record`` (byte-identical to
    what a study stores for the same spec and seed)."""
    from tactile_opt.exploration.stop_rules import STOP_RULES

    record, truth = outcome.record, outcome.truth
    out = record.summary()
    result = outcome.result()
    out.update(
        {
            "wall_time_s": outcome.wall_time,
            "stop_rule": outcome.spec.stop,
            "stop_rule_meaning": STOP_RULES[outcome.spec.stop],
            "intervals": "std_1sigma: one standard deviation; ci95: 95 % confidence interval "
            "[lo, hi] (± 1.96 σ); error_pct: (fitted - true) / true in % against the matched wall, "
            "else the closest one",
            "primitives": [
                primitive_json(p, truth.get(p.matched_label or p.closest_label or ""))
                for p in record.primitives
            ],
            # the true wall of each touch, in order (None: no wall within the casting tolerance)
            "touch_labels": list(record.touch_labels),
            "spec": outcome.spec.to_dict(),
            "metrics": result["metrics"],
            "record": result["record"],
        }
    )
    if outcome.prober_metrics:
        out["simulated_time"] = outcome.prober_metrics["arm_time"]
        out["medium"] = outcome.built.prober.medium.name
    return out
