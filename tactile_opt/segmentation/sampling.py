"""Seeds by random sample consensus among the unexplained touches.

A seed of ``k`` *nearest* touches fails on a sparse wall: when a lateral bore has 8–14 touches
spread over 2 m next to a main bore, every neighbourhood mixes the two walls and no group is
explained by one primitive. Sample consensus does not need the wall's touches to be each
other's neighbours: small random samples of the unexplained touches are fitted, each fit counts
the touches its surface explains (``|d| <= gate·σ``), and the hypothesis with the largest
consensus wins. A sample drawn from one wall is found after about ``1/w^s`` draws (``w`` the
wall's share of the touches, ``s`` the sample size), so the number of draws adapts to the best
consensus so far (the usual RANSAC bound, at confidence ``CONFIDENCE``).

The hypotheses are cheap where a closed form exists (a plane by PCA, a sphere by the algebraic
Kåsa fit); a cylinder is fitted by the geometric least squares of
:func:`~tactile_opt.fitting.fit`. Kinds are tried simplest first on each sample and the first
that explains it is kept (Occam's rule). Every draw comes from the ``rng`` passed in.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import fit
from tactile_opt.fitting.initialisation import pca, sphere_algebraic
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.geometry import Plane, Primitive, Sphere

__all__ = ["Consensus", "sample_consensus"]

#: Points per random sample (a cylinder has 5 parameters: one residual degree of freedom).
SAMPLE_SIZE = 6
#: Largest residual of a sample's fit, in σ.
SAMPLE_RESIDUAL = 2.5
#: Confidence of the adaptive number of draws.
CONFIDENCE = 0.99
#: Kinds with more parameters than a cylinder are not hypothesised (they bend to two walls).
MAX_DOF = 5


@dataclass(frozen=True)
class Consensus:
    """The best sample-consensus hypothesis.

    Attributes
    ----------
    kind : str
        Kind of the hypothesis.
    primitive : Primitive
        Its surface, refitted on its consensus set.
    inliers : (k,) int ndarray
        Rows of the searched points it explains within the gate.
    """

    kind: str
    primitive: Primitive
    inliers: np.ndarray


def _hypothesis(sample: FloatArray, kinds: Sequence[str], sigma: float) -> Primitive | None:
    """The simplest primitive of ``kinds`` through ``sample`` (every residual within
    ``SAMPLE_RESIDUAL·σ``), or None."""
    lim = SAMPLE_RESIDUAL * sigma
    w = np.ones(sample.shape[0])
    for kind in kinds:
        prim: Primitive | None = None
        try:
            if kind == "plane":
                m, _, e = pca(sample, w)
                prim = Plane(m, e[:, 2])
            elif kind == "sphere":
                alg = sphere_algebraic(sample, w)
                if alg is not None:
                    prim = Sphere(alg[0], alg[1])
            else:
                res = fit(sample, kind, sigma=sigma)
                prim = res.primitive if res.converged else None
        except TactileOptError:
            prim = None
        if prim is not None and np.max(np.abs(prim.signed_distance(sample))) <= lim:
            return prim
    return None


def sample_consensus(
    points: FloatArray,
    kinds: Sequence[str],
    sigma: float,
    rng: np.random.Generator,
    *,
    gate: float = 3.0,
    min_inliers: int = 8,
    candidates: np.ndarray | None = None,
    min_candidates: int | None = None,
    max_others: int | None = None,
    max_draws: int = 60,
    sample_size: int = SAMPLE_SIZE,
    neighbourhood: int = 24,
) -> Consensus | None:
    """The primitive that explains the most of ``points`` by random sample consensus.

    Samples are drawn among the ``candidates`` (the unexplained points); the consensus
    counts every point. Each draw takes a random anchor candidate and ``sample_size − 1``
    random candidates among its ``neighbourhood`` nearest, fits the simplest kind that
    explains the sample, and counts the points within ``gate·σ`` of that surface. The number
    of draws is ``min(max_draws, log(1 − CONFIDENCE) / log(1 − w^s))``, ``w`` the best
    consensus fraction of the candidates so far. The winner is refitted once on its consensus
    set (warm start) and recounted.

    Parameters
    ----------
    points : (N, 3) ndarray
        Touch points [m].
    kinds : sequence of str
        Kinds that may be hypothesised (those with at most ``MAX_DOF`` parameters are used).
    sigma : float
        Touch noise [m].
    rng : numpy.random.Generator
        Source of every random draw.
    gate : float
        Consensus gate, in σ.
    min_inliers : int
        Smallest consensus returned (all points).
    candidates : (N,) ndarray of bool, optional
        Points samples are drawn from (default all).
    min_candidates : int, optional
        Smallest number of candidates in the consensus (default ``min_inliers``).
    max_others : int, optional
        Largest number of non-candidates in the consensus (default: no limit). Among the
        hypotheses within both limits, the one explaining the most points wins.
    max_draws, sample_size, neighbourhood : int
        Limits of the search.

    Returns
    -------
    Consensus or None
        None when no hypothesis explains ``min_inliers`` points.
    """
    cand = np.ones(points.shape[0], bool) if candidates is None else np.asarray(candidates, bool)
    need_c = min_inliers if min_candidates is None else int(min_candidates)
    most = points.shape[0] if max_others is None else int(max_others)
    pool = np.flatnonzero(cand)
    n = pool.size
    use = sorted((k for k in kinds if kind_spec(k).dof <= MAX_DOF), key=lambda k: kind_spec(k).dof)
    if n < max(need_c, sample_size) or not use:
        return None
    score = _Score(points, cand, gate * sigma, need_c, min_inliers, most)
    sub = points[pool]
    dist = np.linalg.norm(sub[:, None, :] - sub[None, :, :], axis=2)
    near = np.argsort(dist, axis=1, kind="stable")[:, : max(sample_size, neighbourhood)]
    best = _search(sub, near, use, sigma, rng, score, max_draws, sample_size)
    if best is None:
        return None
    prim = best
    count, _, inl = score(prim)
    try:
        res = fit(points[inl], prim.kind, sigma=sigma, initial=prim)
        again, _, inl2 = score(res.primitive)
        if res.converged and again >= count:
            prim, inl = res.primitive, inl2
    except TactileOptError:
        pass
    return Consensus(prim.kind, prim, np.flatnonzero(inl))


@dataclass(frozen=True, eq=False)
class _Score:
    """The consensus of a hypothesis: ``(count, candidates, inlier mask)``, ``count = -1``
    when it breaks a limit (fewer than ``need_c`` candidates or ``min_inliers`` points, more
    than ``most`` non-candidates)."""

    points: FloatArray
    cand: np.ndarray
    lim: float
    need_c: int
    min_inliers: int
    most: int

    def __call__(self, prim: Primitive) -> tuple[int, int, np.ndarray]:
        inl = np.abs(prim.signed_distance(self.points)) <= self.lim
        nc = int(np.count_nonzero(inl & self.cand))
        total = int(np.count_nonzero(inl))
        ok = nc >= self.need_c and total >= self.min_inliers and total - nc <= self.most
        return (total if ok else -1), nc, inl


def _search(
    sub: FloatArray,
    near: np.ndarray,
    kinds: Sequence[str],
    sigma: float,
    rng: np.random.Generator,
    score: _Score,
    max_draws: int,
    sample_size: int,
) -> Primitive | None:
    """The adaptive RANSAC draws among the candidates ``sub`` (``near``: each one's nearest
    candidates): the hypothesis with the largest valid consensus, or None."""
    n = sub.shape[0]
    best: tuple[int, Primitive] | None = None
    draws, needed = 0, max_draws
    while draws < min(needed, max_draws):
        draws += 1
        anchor = int(rng.integers(n))
        others = near[anchor][near[anchor] != anchor]
        pick = rng.choice(others, size=sample_size - 1, replace=False)
        prim = _hypothesis(sub[np.concatenate([[anchor], pick])], kinds, sigma)
        if prim is None:
            continue
        count, nc, _ = score(prim)
        if count > 0 and (best is None or count > best[0]):
            best = (count, prim)
            w = nc / n
            if w >= 1.0:
                break
            needed = int(np.ceil(np.log(1.0 - CONFIDENCE) / np.log(1.0 - w**sample_size)))
    return None if best is None else best[1]
