"""Random touch sets and the structural check used to evaluate segmentation (numpy only)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.environments import Environment
from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.segmentation.mapped import MappedPrimitive

__all__ = [
    "MODES",
    "CaseResult",
    "TouchSet",
    "evaluate",
    "evaluate_case",
    "grey_zone_correct",
    "matched_walls",
    "random_touch_set",
    "shared_points",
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


def matched_walls(
    primitives: tuple[MappedPrimitive, ...], labels: np.ndarray
) -> list[str | None]:
    """The wall each primitive stands for: the majority true label of its supporting points
    (``labels`` (N,) the wall of every touch), or None for a primitive with no support."""
    out: list[str | None] = []
    for p in primitives:
        labs = Counter(labels[np.asarray(p.indices, dtype=np.int64)].tolist())
        out.append(labs.most_common(1)[0][0] if labs else None)
    return out


def grey_zone_correct(
    primitives: tuple[MappedPrimitive, ...],
    labels: np.ndarray,
    wall_kinds: Mapping[str, str],
    min_touches: int,
) -> bool:
    """The *grey-zone* criterion: every wall with at least ``min_touches`` touches is found
    with its kind, and no primitive is found that is not a wall.

    Each primitive stands for the wall most of its supporting points lie on
    (:func:`matched_walls`); it must have that wall's kind and no two primitives may stand
    for the same wall. Walls with fewer than ``min_touches`` touches (the grey zone) may be
    found (with their kind) or not.
    """
    walls = matched_walls(primitives, labels)
    if any(w is None for w in walls) or len(set(walls)) != len(walls):
        return False
    if any(p.kind != wall_kinds[w] for p, w in zip(primitives, walls, strict=True)):  # type: ignore[index]
        return False
    counts = Counter(labels.tolist())
    supported = {lab for lab in wall_kinds if counts[lab] >= min_touches}
    return supported <= set(walls)  # type: ignore[arg-type]


def shared_points(primitives: tuple[MappedPrimitive, ...], assignment: np.ndarray) -> int:
    """Number of points that more than one primitive lists as support, or whose assignment
    disagrees with the primitive listing them (0 for a valid segmentation)."""
    n = assignment.shape[0]
    owners = np.zeros(n, dtype=np.int64)
    bad = 0
    for p in primitives:
        idx = np.asarray(p.indices, dtype=np.int64)
        owners[idx] += 1
        bad += int(np.count_nonzero(assignment[idx] != p.id))
    return int(np.count_nonzero(owners > 1)) + bad


#: How a touch set is segmented: the batch ``segment`` or the incremental ``MapState``.
MODES = ("batch", "incremental")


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
    correct_grey: bool  # supported walls found, nothing that is not a wall (grey_zone_correct)
    shared: int  # points in two primitives (shared_points; must be 0)
    oracle: bool
    truth_free: bool
    n_outliers: int
    seconds: float
    wall_touches: tuple[tuple[str, int], ...] = ()  # touches per wall label


def evaluate_case(
    env: Environment,
    n: int,
    sigma: float,
    seed: int,
    *,
    min_touches: int = 8,
    mode: str = "batch",
) -> CaseResult:
    """Draw a random touch set (seed ``seed``), segment it and score it.

    ``mode`` "batch" runs :func:`~tactile_opt.segmentation.segment`; "incremental" adds the
    touches one at a time to a :class:`~tactile_opt.segmentation.MapState` in the random order
    ``default_rng(seed + 1).permutation(n)`` (``seconds`` is then the total of the adds).
    """
    import time

    from tactile_opt.segmentation.fit_and_grow import segment, snapshot
    from tactile_opt.segmentation.identification import oracle_status, truth_free_status
    from tactile_opt.segmentation.map_state import MapState

    if mode not in MODES:
        raise UnknownNameError("evaluation mode", mode, list(MODES))
    rng = np.random.default_rng(seed)
    ts = random_touch_set(env, n, sigma, rng)
    points, labels = ts.points, ts.labels
    t0 = time.perf_counter()
    if mode == "batch":
        seg = segment(points, sigma)
    else:
        order = np.random.default_rng(seed + 1).permutation(points.shape[0])
        points, labels = points[order], labels[order]
        m = MapState(sigma)
        for p in points:
            m.add(p)
        seg = snapshot(m)
    dt = time.perf_counter() - t0
    if seg.points.shape[0] != points.shape[0]:  # a duplicate merged: score on the stored ones
        keep = [int(np.argmin(np.linalg.norm(points - q, axis=1))) for q in seg.points]
        labels = labels[keep]
    gt = env.ground_truth
    counts = Counter(labels.tolist())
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
        correct_grey=grey_zone_correct(
            seg.primitives, labels, {lab: p.kind for lab, p in gt.items()}, min_touches
        ),
        shared=shared_points(seg.primitives, seg.assignment),
        oracle=oracle_status(seg, gt).identified,
        truth_free=truth_free_status(seg).identified,
        n_outliers=int(seg.outliers.size),
        seconds=dt,
        wall_touches=tuple(sorted((str(k), int(v)) for k, v in counts.items())),
    )


def evaluate(
    env: Environment,
    n_cases: int,
    sigma: float,
    base_seed: int,
    n_range: tuple[int, int],
    *,
    mode: str = "batch",
) -> list[CaseResult]:
    """``n_cases`` cases with touch counts uniform in ``n_range`` (inclusive); each case's
    seed comes from ``SeedSequence(base_seed).spawn``."""
    seqs = np.random.SeedSequence(base_seed).spawn(n_cases)
    out = []
    for seq in seqs:
        seed = int(seq.generate_state(1)[0])
        n = int(np.random.default_rng(seed).integers(n_range[0], n_range[1] + 1))
        out.append(evaluate_case(env, n, sigma, seed, mode=mode))
    return out
