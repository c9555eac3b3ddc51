"""Seeds of fit-and-grow segmentation: small groups of nearby touches and the tests that a
group (or a grown region) is explained by one primitive.

A region is *consistent* with its fit when the χ² of the geometric residuals passes at level
``1 − α``: ``Σ d²/σ² ≤ χ²_{1−α}(N − dof)`` (each touch has Gaussian noise σ along the normal).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import ConvergenceError, DegenerateError, TooFewPointsError
from tactile_opt.fitting import ConstrainedFitResult, FitResult, bic, fit
from tactile_opt.fitting.parameterisations import kind_spec

__all__ = [
    "chi2_bound",
    "consistent",
    "nearest_neighbours",
    "seed_fit",
    "simplest_consistent",
    "simplest_explaining",
]

#: Significance level of the χ² consistency test.
ALPHA = 1e-3
#: Stricter level for seeds: a seed must look clean, growth may be tolerant.
SEED_ALPHA = 0.05
#: Iterations and scale (in σ) of the reweighted seed fit, and its inlier gate (in σ).
ROBUST_ITERATIONS = 4
ROBUST_SCALE = 2.0
INLIER_GATE = 3.0
#: Largest residual of an accepted seed, in σ.
SEED_MAX_RESIDUAL = 2.5
#: Residual degrees of freedom a fit needs before its χ² test means anything.
MIN_REDUNDANCY = 3
#: A seed may be a kind with more parameters than a cylinder (cone, torus) only with at least
#: this many points per parameter: on a handful of touches a cone or torus bends to fit two
#: walls at once, so the complex kinds must come from a grown region, not from a small seed.
COMPLEX_SEED_RATIO = 2


@functools.cache
def chi2_bound(dof: int, alpha: float = ALPHA) -> float:
    """Upper ``1 − alpha`` quantile of a χ² with ``dof`` degrees of freedom (``dof >= 1``)."""
    from scipy.stats import chi2

    return float(chi2.ppf(1.0 - alpha, max(int(dof), 1)))


def consistent(
    result: FitResult | ConstrainedFitResult, sigma: float, dof: int, alpha: float = ALPHA
) -> bool:
    """Whether a fit's residuals are explained by noise ``sigma`` [m] (χ² test at level
    ``1 − alpha``, ``dof`` residual degrees of freedom) and the solver converged."""
    if not result.converged or not np.isfinite(result.cost):
        return False
    return bool(result.cost / sigma**2 <= chi2_bound(dof, alpha))


def nearest_neighbours(
    points: FloatArray, centre: int, candidates: np.ndarray, k: int
) -> np.ndarray:
    """The ``k`` candidates nearest ``points[centre]`` (the centre first if it is a candidate),
    sorted by distance; fewer if there are fewer candidates."""
    d = np.linalg.norm(points[candidates] - points[centre], axis=1)
    order = np.argsort(d, kind="stable")
    return np.asarray(candidates[order[:k]], dtype=np.int64)


def simplest_consistent(
    ranking: Sequence[FitResult], sigma: float, n: int, alpha: float = ALPHA
) -> FitResult | None:
    """Among fits of the same ``n`` points, the consistent one with the fewest parameters
    (BIC breaks ties); a fit needs ``MIN_REDUNDANCY`` residual degrees of freedom. Occam's
    rule: a cone or torus is used only when no simpler kind explains the points."""
    ok = [r for r in ranking
          if n - r.dof >= MIN_REDUNDANCY and consistent(r, sigma, n - r.dof, alpha)]
    if not ok:
        return None
    return min(ok, key=lambda r: (r.dof, bic(r, sigma)))


def simplest_explaining(
    points: FloatArray,
    kinds: Sequence[str],
    sigma: float,
    *,
    max_release: float,
    alpha: float = ALPHA,
    max_residual: float = np.inf,
    initial: Mapping[str, FitResult] | None = None,
    min_points: Mapping[str, int] | None = None,
) -> tuple[FitResult, np.ndarray] | None:
    """The simplest kind that explains all but at most ``max_release`` (a fraction) of the
    points: kinds are tried by increasing number of parameters; for each, while the fit fails
    the χ² test (level ``1 − alpha``) or has a residual beyond ``max_residual·σ``, the point
    farthest from it is dropped and the fit is redone, warm-started. ``min_points`` (by kind)
    raises the number of kept points a kind needs (default ``dof + MIN_REDUNDANCY``).

    Returns
    -------
    (FitResult, (k,) int ndarray) or None
        The fit and the rows of ``points`` it keeps.
    """
    n = points.shape[0]
    budget = int(np.floor(max_release * n))
    initial = initial or {}
    min_points = min_points or {}
    for kind in sorted(kinds, key=lambda k: kind_spec(k).dof):
        dof = kind_spec(kind).dof
        need = max(dof + MIN_REDUNDANCY, min_points.get(kind, 0))
        keep = np.arange(n)
        start: FitResult | None = initial.get(kind)
        while keep.size >= need:
            try:
                res = fit(points[keep], kind, sigma=sigma, initial=start)
            except (TooFewPointsError, DegenerateError, ConvergenceError):
                break
            worst = int(np.argmax(np.abs(res.residuals)))
            ok = consistent(res, sigma, keep.size - dof, alpha) and (
                abs(res.residuals[worst]) <= max_residual * sigma
            )
            if ok:
                return res, keep
            if n - keep.size >= budget:
                break
            if keep.size == n:
                robust = _robust_inliers(points, kind, sigma, res, need, n - budget)
                if robust is not None and _passes(robust[0], sigma, alpha, max_residual):
                    return robust
            keep = np.delete(keep, worst)
            start = res
    return None


def _passes(res: FitResult, sigma: float, alpha: float, max_residual: float) -> bool:
    return consistent(res, sigma, res.n_points - res.dof, alpha) and bool(
        np.max(np.abs(res.residuals)) <= max_residual * sigma
    )


def _robust_inliers(
    points: FloatArray, kind: str, sigma: float, start: FitResult, need: int, least: int
) -> tuple[FitResult, np.ndarray] | None:
    """Inliers of an iteratively reweighted fit (Cauchy weights ``1/(1 + (d/cσ)²)``, ``c =
    ROBUST_SCALE``) started from ``start``: the points within ``INLIER_GATE·σ`` of it, refitted
    unweighted; None if fewer than ``max(need, least)`` remain. Dropping the worst point one at
    a time follows a fit pulled between two walls; the reweighted fit lets the majority win."""
    res = start
    try:
        for _ in range(ROBUST_ITERATIONS):
            w = 1.0 / (1.0 + (res.residuals / (ROBUST_SCALE * sigma)) ** 2)
            res = fit(points, kind, sigma=sigma, weights=w, initial=res)
        d = np.abs(res.primitive.signed_distance(points))
        keep = np.flatnonzero(d <= INLIER_GATE * sigma)
        if keep.size < max(need, least) or keep.size == points.shape[0]:
            return None
        return fit(points[keep], kind, sigma=sigma, initial=res), keep
    except (TooFewPointsError, DegenerateError, ConvergenceError):
        return None


def seed_fit(
    points: FloatArray, kinds: Sequence[str], sigma: float, min_size: int
) -> tuple[FitResult, np.ndarray] | None:
    """Fit a seed group (its points nearest-first): the simplest kind that explains it after
    dropping at most a quarter of it (down to ``min_size`` points), at the strict seed level
    (``SEED_ALPHA``, residuals within ``SEED_MAX_RESIDUAL·σ``); a cone or torus needs
    ``COMPLEX_SEED_RATIO`` points per parameter.

    Returns
    -------
    (FitResult, (k,) int ndarray) or None
        The fit and the positions (rows of ``points``) of the kept points.
    """
    n = points.shape[0]
    release = min(0.25, max(0.0, (n - min_size) / n))
    return simplest_explaining(
        points, kinds, sigma, max_release=release, alpha=SEED_ALPHA,
        max_residual=SEED_MAX_RESIDUAL, min_points=_seed_min_points(kinds),
    )


def _seed_min_points(kinds: Sequence[str]) -> dict[str, int]:
    simple = kind_spec("cylinder").dof
    return {k: COMPLEX_SEED_RATIO * kind_spec(k).dof for k in kinds if kind_spec(k).dof > simple}
