"""The record of one exploration run (numpy only): everything a study stores."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._validation import FloatArray

if TYPE_CHECKING:
    from tactile_opt.segmentation.relations import RelationLink

__all__ = ["MappedSummary", "RunRecord", "summarise_map"]


@dataclass(frozen=True, eq=False)
class MappedSummary:
    """A primitive of the final map, in plain values.

    Parameters
    ----------
    id : int
        The map's primitive id.
    kind : str
        Primitive kind.
    params : (P,) ndarray
        ``primitive.to_params()``.
    dimensions : dict
        Named dimensions [m, rad].
    std : dict
        Standard deviations of the named dimensions.
    n_points : int
        Supporting touches.
    covariance : (P, P) ndarray or None
        Covariance of ``params`` (when the fit provides one).
    relations : tuple of RelationLink
        Constraints applied (tangency, intersecting axes, ...); JSON: a list of
        :meth:`~tactile_opt.segmentation.relations.RelationLink.to_dict` objects.
    matched_label : str or None
        Ground-truth wall it identifies: the oracle paired it with that wall *and* every
        error is within the run's tolerance (evaluation only).
    closest_label : str or None
        Ground-truth wall the oracle paired it with, within tolerance or not.
    closest_error : float or None
        Its largest error against that wall: relative for dimensions, radians for a plane's
        normal.
    point_indices : tuple of int
        Indices of its supporting touches in the run's ``touch_points``.
    tip_params : (P,) ndarray or None
        The tip-centre surface the fit describes, when it differs from the wall ``params``
        (a ball tip: ``params`` is that surface offset by the tip radius, see
        :mod:`tactile_opt.maps.wall`).
    side : int
        +1: the free space lies in the wall's solid (a bore touched from inside); -1: outside.
    """

    id: int
    kind: str
    params: FloatArray
    dimensions: dict[str, float]
    std: dict[str, float]
    n_points: int
    covariance: FloatArray | None = None
    relations: tuple[RelationLink, ...] = ()
    matched_label: str | None = None
    point_indices: tuple[int, ...] = ()
    closest_label: str | None = None
    closest_error: float | None = None
    tip_params: FloatArray | None = None
    side: int = 1

    def primitive(self) -> Any:
        """The geometry value type of this primitive."""
        from tactile_opt.geometry import primitive_from_params

        return primitive_from_params(self.kind, self.params)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (``tip_params`` and ``side`` only for a ball tip)."""
        out = {
            "id": self.id,
            "kind": self.kind,
            "params": np.asarray(self.params).tolist(),
            "dimensions": dict(self.dimensions),
            "std": dict(self.std),
            "n_points": self.n_points,
            "covariance": None if self.covariance is None else np.asarray(self.covariance).tolist(),
            "relations": [link.to_dict() for link in self.relations],
            "matched_label": self.matched_label,
            "closest_label": self.closest_label,
            "closest_error": self.closest_error,
            "point_indices": list(self.point_indices),
        }
        if self.tip_params is not None:
            out["tip_params"] = np.asarray(self.tip_params).tolist()
            out["side"] = int(self.side)
        return out


@dataclass(frozen=True, eq=False)
class RunRecord:
    """The outcome of :func:`~tactile_opt.exploration.explore`.

    Parameters
    ----------
    env : str
        Environment name.
    strategy : dict
        Strategy name and parameters.
    seed : int
        The run's seed.
    noise, tolerance : float
        Measurement noise [m] and identification tolerance (relative).
    stop_rule : str
        ``"oracle"`` or ``"confidence"``.
    identified : bool
        Whether the stop rule was met (the oracle's verdict with ``stop_rule="oracle"``).
    oracle_identified, confidence_identified : bool
        Both verdicts on the final map, whatever the stop rule.
    stop_reason : str
        ``"identified"``, ``"max_touches"``, ``"max_path"``, ``"max_motions"`` or ``"stuck"``.
    touch_points : (T, 3) ndarray
        Measured touches [m].
    true_points : (T, 3) ndarray
        Their noise-free positions [m] (evaluation only).
    touch_labels : tuple of str
        Ground-truth wall of each touch (evaluation only).
    path : (K, 3) ndarray
        The tip's whole path [m].
    path_length : float
        Its length [m].
    motion_time : float
        Motion time from the motion-time model [s].
    compute_times : (S,) ndarray
        Compute time of each step (map update + choice of the next path) [s].
    primitives : tuple of MappedSummary
        The final map.
    touches_to_identify : int or None
        Touches when the oracle first held (None if never).
    extra : dict
        Further figures (``motions``, ``tip_radius`` [m], the spec).
    approach : (T, 3) ndarray
        Unit direction of travel at each touch (what tells the free side of a wall).
    """

    env: str
    strategy: dict[str, Any]
    seed: int
    noise: float
    tolerance: float
    stop_rule: str
    identified: bool
    oracle_identified: bool
    confidence_identified: bool
    stop_reason: str
    touch_points: FloatArray
    true_points: FloatArray
    touch_labels: tuple[str | None, ...]
    path: FloatArray
    path_length: float
    motion_time: float
    compute_times: FloatArray
    primitives: tuple[MappedSummary, ...]
    touches_to_identify: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    approach: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def n_touches(self) -> int:
        """Number of touches."""
        return len(self.touch_points)

    def summary(self) -> dict[str, Any]:
        """The headline numbers (JSON-ready)."""
        ct = np.asarray(self.compute_times)
        return {
            "env": self.env,
            "strategy": self.strategy.get("name"),
            "seed": self.seed,
            "touches": self.n_touches,
            "path_length_m": float(self.path_length),
            "motion_time_s": float(self.motion_time),
            "identified": bool(self.identified),
            "oracle_identified": bool(self.oracle_identified),
            "confidence_identified": bool(self.confidence_identified),
            "stop_reason": self.stop_reason,
            "median_compute_s": float(np.median(ct)) if ct.size else 0.0,
        }

    def to_dict(self, *, include_path: bool = True) -> dict[str, Any]:
        """Everything, JSON-ready."""
        out = self.summary()
        out.update(
            {
                "strategy_params": dict(self.strategy),
                "noise": self.noise,
                "tolerance": self.tolerance,
                "stop_rule": self.stop_rule,
                "touches_to_identify": self.touches_to_identify,
                "touch_points": np.asarray(self.touch_points).tolist(),
                "true_points": np.asarray(self.true_points).tolist(),
                "touch_labels": list(self.touch_labels),
                "compute_times_s": np.asarray(self.compute_times).tolist(),
                "primitives": [p.to_dict() for p in self.primitives],
                "extra": dict(self.extra),
            }
        )
        if include_path:
            out["path"] = np.asarray(self.path).tolist()
            out["approach"] = np.asarray(self.approach).tolist()
        return out


def summarise_map(
    wall: Any,
    matched: dict[int, str] | None = None,
    closest: dict[int, tuple[str, float]] | None = None,
) -> tuple[MappedSummary, ...]:
    """The map's primitives as :class:`MappedSummary` values: ``wall`` is the map's
    :class:`~tactile_opt.maps.wall.WallMap` (the walls; its source holds the tip-centre fits);
    ``matched`` and ``closest`` are the oracle's verdicts by primitive id (evaluation only)."""
    matched, closest = matched or {}, closest or {}
    tips = {p.id: p.primitive for p in wall.source.primitives}
    out = []
    for p in wall.primitives:
        tip = tips[p.id].to_params() if wall.tip_radius > 0 else None
        out.append(
            MappedSummary(
                id=p.id,
                kind=p.kind,
                params=p.primitive.to_params(),
                dimensions=p.primitive.dimensions(),
                std=dict(p.std),
                n_points=len(p.indices),
                covariance=None if p.covariance is None else np.asarray(p.covariance),
                relations=tuple(p.relations),
                matched_label=matched.get(p.id),
                closest_label=closest.get(p.id, (None, None))[0],
                closest_error=closest.get(p.id, (None, None))[1],
                point_indices=tuple(int(i) for i in p.indices),
                tip_params=tip,
                side=int(wall.sides[p.id]),
            )
        )
    return tuple(out)
