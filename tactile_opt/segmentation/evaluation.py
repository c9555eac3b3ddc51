"""Random touch sets and the structural check used to evaluate segmentation (numpy only)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.environments import Environment
from tactile_opt.errors import InvalidInputError
from tactile_opt.segmentation.mapped import MappedPrimitive

__all__ = [
    "CaseResult",
    "TouchSet",
    "evaluate",
    "evaluate_case",
    "random_touch_set",
    "structure_correct",
]


@dataclass(frozen=True, eq=False)
class TouchSet:
    """Noisy touches with their ground truth (for evaluation only)."""

    points: FloatArray  # (N, 3) measured [m]
    true_points: FloatArray  # (N, 3) exact wall hits [m]
    labels: np.ndarray  # (N,) wall label of each touch


def random_touch_set(
    env: Environment, n: int, sigma: float, rng: np.random.Generator
) -> TouchSet:
    """``n`` touches: rays cast in uniformly random directions from uniformly random points of
    the free space inside the workspace, kept when the hit is inside the workspace, with
    isotropic Gaussian noise ``sigma`` [m] added to each hit."""
    if int(n) != n or n < 1:
        raise InvalidInputError(f"n must be a positive integer, got {n}")
    ws = env.workspace
    r = ws.outer_radius
    ends = np.vstack([ws.shoulder, ws.shoulder_end])
    lo, hi = ends.min(axis=0) - r, ends.max(axis=0) + r
    pts, labs = [], []
    count = 0
    for _ in range(1000):
        o = rng.uniform(lo, hi, (4 * n, 3))
        o = o[env.contains(o) & ws.contains(o)]
        if o.shape[0] == 0:
            continue
        d = rng.normal(size=o.shape)
        hits = env.cast_rays(o, d)
        ok = hits.hit & ws.contains(np.where(hits.hit[:, None], hits.points, o))
        pts.append(hits.points[ok])
        labs.append(hits.labels[ok])
        count += int(ok.sum())
        if count >= n:
            break
    true = np.vstack(pts)[:n]
    labels = np.concatenate(labs)[:n]
    noisy = true + rng.normal(0.0, sigma, true.shape)
    return TouchSet(noisy, true, labels)


def structure_correct(
    primitives: tuple[MappedPrimitive, ...], expected_kinds: list[str] | tuple[str, ...]
) -> bool:
    """Whether the primitives are exactly the expected multiset of kinds."""
    return Counter(p.kind for p in primitives) == Counter(expected_kinds)


@dataclass(frozen=True)
class CaseResult:
    """Segmentation of one random touch set, scored against the ground truth."""

    case_id: str
    n_points: int
    expected_kinds: tuple[str, ...]  # kinds of every wall
    supported_kinds: tuple[str, ...]  # kinds of walls with >= min_touches true touches
    found_kinds: tuple[str, ...]
    correct: bool  # found == every wall
    correct_supported: bool  # found == walls with enough touches
    oracle: bool
    truth_free: bool
    n_outliers: int
    seconds: float


def evaluate_case(
    env: Environment, n: int, sigma: float, seed: int, *, min_touches: int = 8
) -> CaseResult:
    """Draw a random touch set (seed ``seed``), segment it and score it."""
    import time

    from tactile_opt.segmentation.fit_and_grow import segment
    from tactile_opt.segmentation.identification import oracle_status, truth_free_status

    rng = np.random.default_rng(seed)
    ts = random_touch_set(env, n, sigma, rng)
    t0 = time.perf_counter()
    seg = segment(ts.points, sigma)
    dt = time.perf_counter() - t0
    gt = env.ground_truth
    counts = Counter(ts.labels.tolist())
    expected = tuple(sorted(p.kind for p in gt.values()))
    supported = tuple(sorted(p.kind for lab, p in gt.items() if counts[lab] >= min_touches))
    found = tuple(sorted(seg.kinds))
    return CaseResult(
        case_id=f"{env.name}-n{n}-seed{seed}",
        n_points=n,
        expected_kinds=expected,
        supported_kinds=supported,
        found_kinds=found,
        correct=found == expected,
        correct_supported=found == supported,
        oracle=oracle_status(seg, gt).identified,
        truth_free=truth_free_status(seg).identified,
        n_outliers=int(seg.outliers.size),
        seconds=dt,
    )


def evaluate(
    env: Environment, n_cases: int, sigma: float, base_seed: int, n_range: tuple[int, int]
) -> list[CaseResult]:
    """``n_cases`` cases with touch counts uniform in ``n_range`` (inclusive); each case's
    seed comes from ``SeedSequence(base_seed).spawn``."""
    seqs = np.random.SeedSequence(base_seed).spawn(n_cases)
    out = []
    for seq in seqs:
        seed = int(seq.generate_state(1)[0])
        n = int(np.random.default_rng(seed).integers(n_range[0], n_range[1] + 1))
        out.append(evaluate_case(env, n, sigma, seed))
    return out
