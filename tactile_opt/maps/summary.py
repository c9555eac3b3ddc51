"""A map for people (:func:`map_lines`) and programs (:func:`map_json`).

Every interval says what it is: ``± … (95 %)`` is 1.96 σ of the fitted dimension; the JSON
gives ``std_1sigma`` and ``ci95`` (``[lo, hi]``). Where a truth is given, the error is in % of
the true dimension.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._intervals import Z95, dimension_text
from tactile_opt.maps.fitted import FittedMap, MapSurface

if TYPE_CHECKING:
    from tactile_opt.geometry import Primitive

__all__ = ["map_json", "map_lines"]


def _surface_text(s: MapSurface, true: Primitive | None) -> str:
    text = dimension_text(
        s.dimensions, s.std, true.dimensions() if true is not None else None, label="(95 %)"
    )
    parts = [text] if text else []
    if s.kind == "plane":
        normal = np.asarray(s.wall.to_params()[3:6], dtype=float)
        parts.append("normal (" + ", ".join(f"{c:+.4f}" for c in normal) + ")")
    return "; ".join(parts)


def map_lines(fitted: FittedMap, truth: Mapping[str, Primitive] | None = None) -> list[str]:
    """The text report of a map: its source, verdict, and each wall with labelled 95 %
    intervals (``truth``: true walls by surface label, for the errors)."""
    truth = truth or {}
    verdict = fitted.extra.get("confidence_identified")
    lines = [
        f"map of {fitted.source}: {len(fitted.touches)} touches, {len(fitted.surfaces)} "
        f"surfaces, σ {1e3 * fitted.sigma:g} mm, tip radius {1e3 * fitted.tip_radius:g} mm",
    ]
    if verdict is not None:
        lines.append(
            "  truth-free verdict: "
            + ("identified" if verdict else "NOT identified")
            + f" (simultaneous 95 % intervals within {100 * fitted.tolerance:g} %)"
        )
    lines.append(f"  free space: {fitted.free_space()}")
    for s in fitted.surfaces:
        rel = ", ".join(f"{n} {p}" for n, p in s.relations)
        lines.append(
            f"  {s.label:14s} {s.n_points:3d} pts  {_surface_text(s, truth.get(s.label))}"
            + (f"  [{rel}]" if rel else "")
        )
    return lines


def map_json(fitted: FittedMap) -> dict[str, Any]:
    """The map, JSON-ready: per surface its wall and tip-centre parameters, dimensions,
    ``std_1sigma``, ``ci95`` and relations."""
    return {
        "source": fitted.source,
        "touches": len(fitted.touches),
        "sigma": fitted.sigma,
        "tolerance": fitted.tolerance,
        "tip_radius": fitted.tip_radius,
        "confidence_identified": fitted.extra.get("confidence_identified"),
        "free_space": fitted.free_space(),
        "intervals": "std_1sigma: one standard deviation; ci95: [lo, hi] = ± 1.96 σ",
        "surfaces": [
            {
                "label": s.label,
                "kind": s.kind,
                "params": np.asarray(s.wall.to_params()).tolist(),
                "tip_params": np.asarray(s.tip.to_params()).tolist(),
                "side": s.side,
                "dimensions": s.dimensions,
                "std_1sigma": dict(s.std),
                "ci95": {k: list(v) for k, v in s.interval(Z95).items()},
                "n_points": s.n_points,
                "relations": [list(r) for r in s.relations],
                "point_indices": list(s.point_indices),
            }
            for s in fitted.surfaces
        ],
    }
