"""The map of touches recorded elsewhere: :func:`map_touches`.

The touches go through the same map a run builds (:class:`~tactile_opt.segmentation.MapState`:
fit and grow, model choice, constrained fits of related primitives), one by one in their order;
the result is the wall map (:mod:`~tactile_opt.maps.wall`) with its intervals and the
truth-free verdict.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import as_nonnegative, as_points, as_tolerance
from tactile_opt.errors import InvalidInputError
from tactile_opt.maps.fitted import FittedMap
from tactile_opt.runs import defaults

__all__ = ["map_touches"]


def map_touches(
    points: ArrayLike,
    sigma: float = defaults.NOISE,
    *,
    tolerance: float = defaults.TOLERANCE,
    tip_radius: float = 0.0,
    approach: ArrayLike | None = None,
    reference: ArrayLike | None = None,
    source: str = "touch log",
) -> FittedMap:
    """Map touch points recorded elsewhere.

    Parameters
    ----------
    points : (N, 3) array_like
        Touch points (tip centres) in the order they were made [m].
    sigma : float
        Noise level of the touches [m] (at least 0.1 mm is assumed).
    tolerance : float
        Relative tolerance the truth-free verdict uses.
    tip_radius : float
        Radius of the ball tip [m]: the map is offset by it to the wall.
    approach : (N, 3) array_like, optional
        Direction of travel at each touch (tells each wall's free side; rows of NaN unknown).
    reference : (3,) array_like, optional
        A point known to be free, used for the free side when ``approach`` is not given.
    source : str
        What the touches are (named in the map).

    Returns
    -------
    FittedMap
        ``extra`` holds ``confidence_identified`` (the truth-free verdict: every dimension's
        simultaneous 95 % interval within ``tolerance``) and ``approach``.
    """
    from tactile_opt.exploration.record import summarise_map
    from tactile_opt.maps.wall import WallMap
    from tactile_opt.segmentation import MapState, truth_free_status

    pts = as_points(points, "points")
    sig = max(as_nonnegative(sigma, "sigma"), defaults.MIN_SIGMA)
    tol = as_tolerance(tolerance)
    tip = as_nonnegative(tip_radius, "tip_radius")
    app = None if approach is None else np.asarray(approach, dtype=float).reshape(-1, 3)
    if app is not None and app.shape != pts.shape:
        raise InvalidInputError(
            f"approach must have the shape of points {pts.shape}, got {app.shape}"
        )
    ref = None if reference is None else as_points(reference, "reference")[0]
    world = MapState(sigma=sig, tolerance=tol)
    for p in pts:
        world.add(p)
    walls = WallMap.of(world, tip, approach=app, reference=ref)
    status = truth_free_status(walls if tip > 0 else world, tol)
    summaries = summarise_map(walls)
    extra: dict[str, Any] = {
        "confidence_identified": bool(status.identified),
        "summaries": summaries,
    }
    if app is not None:
        extra["approach"] = app
    return FittedMap.from_summaries(
        summaries,
        pts,
        sigma=sig,
        tolerance=tol,
        tip_radius=tip,
        source=source,
        extra=extra,
    )
