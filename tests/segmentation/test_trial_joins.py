"""Trial-refit joins of far touches (``trial_joins.trial_region`` and ``trial_group``).

A bore touched on one stretch and then again farther along: the gate leaves the far touch
unexplained (beyond ``reach``, the extrapolation a few σ uncertain), the trial refit joins it.
A touch off the surface, or touches of another wall, are not joined. Every test goes through
the public ``add``; ``explains`` (the gate alone) checks that the trial is what joins.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from tactile_opt.segmentation import MapState

SIGMA = 0.001
RADIUS = 0.115
#: The gate is 3σ; a fixed reach keeps "beyond reach" independent of the spacing.
REACH = 0.1
SEEDS = range(10)
#: True joins the χ² test may still refuse (χ²/dof <= 2 on 5–11 dof rejects a few %).
MIN_JOINED = 8


def _on_bore(theta: np.ndarray, z: np.ndarray, radius: float = RADIUS, x0: float = 0.0):
    """Points of the cylinder ``(x − x0)² + y² = radius²`` (axis z), shape (N, 3)."""
    theta, z = np.broadcast_arrays(np.atleast_1d(theta), np.atleast_1d(z))
    return np.column_stack([x0 + radius * np.cos(theta), radius * np.sin(theta), z])


def _noisy(pts: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return pts + rng.normal(0.0, SIGMA, pts.shape)


def _stretch(rng: np.random.Generator, n: int, length: float) -> np.ndarray:
    """``n`` noisy touches on a helix round the bore over ``z ∈ [0, length]`` (every side)."""
    theta = np.arange(n) * (2 * np.pi * 3 / 8) + rng.uniform(-0.2, 0.2, n)
    return _noisy(_on_bore(theta, np.linspace(0.0, length, n)), rng)


def _bore_map(rng: np.random.Generator, n: int, length: float) -> MapState:
    m = MapState(SIGMA, reach=REACH)
    m.extend(_stretch(rng, n, length))
    (mp,) = m.primitives
    assert mp.kind == "cylinder" and mp.n_points == n
    return m


def test_a_far_touch_along_an_established_bore_joins_it() -> None:
    joined = 0
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        m = _bore_map(rng, 16, 0.2)  # >= TRIAL_SUPPORT (12) touches on z in [0, 0.2]
        pid = m.primitives[0].id
        far = _noisy(_on_bore(1.0, 0.4), rng)[0]  # 0.2 m past the last touch: 2 reaches
        assert m.explains(far) is None  # the gate alone leaves it unexplained
        up = m.add(far)
        if up.known:
            assert up.primitive_id == pid and m.assignment[up.index] == pid
            assert m.primitives[0].n_points == 17
            joined += 1
        else:
            assert up.primitive_id is None
    assert joined >= MIN_JOINED


def test_a_touch_off_the_bore_there_does_not_join() -> None:
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        m = _bore_map(rng, 16, 0.2)
        # 2 cm (20 σ) inside the bore at the far place, and 12 mm (12 σ: within the band
        # 3·√(1 + 5²)·σ the trial looks at, beyond the prediction 3·√(σ² + s²), s ≈ 2–4 σ)
        # outside it. (6 mm off still joins on most seeds: the extrapolation cannot tell.)
        for off in (-0.02, 0.012):
            trial = copy.deepcopy(m)
            p = _noisy(_on_bore(2.5, 0.4, RADIUS + off), rng)[0]
            assert trial.explains(p) is None
            up = trial.add(p)
            assert not up.known and up.primitive_id is None, (seed, off)
            assert trial.primitives[0].n_points == 16


def _patch_map(rng: np.random.Generator) -> MapState:
    """A seed-sized patch: 8 touches (GROUP_SUPPORT) on z in [0, 0.15]."""
    return _bore_map(rng, 8, 0.15)


def _far_pair(rng: np.random.Generator, radius: float = RADIUS, x0: float = 0.0) -> np.ndarray:
    """Two touches 0.15 and 0.21 m past the patch (beyond reach), on opposite sides."""
    return _noisy(_on_bore(np.array([1.0, 3.5]), np.array([0.3, 0.36]), radius, x0), rng)


def test_two_far_touches_of_the_same_bore_join_a_seed_sized_patch_together() -> None:
    joined = 0
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        m = _patch_map(rng)
        pid = m.primitives[0].id
        a, b = _far_pair(rng)
        assert m.explains(a) is None and m.explains(b) is None
        first = m.add(a)
        # one far touch is never joined to a seed-sized patch: it bends to fit any point
        assert not first.known and first.primitive_id is None
        second = m.add(b)
        if second.known:
            assert second.primitive_id == pid
            assert m.assignment[first.index] == pid and m.assignment[second.index] == pid
            assert m.primitives[0].n_points == 10
            joined += 1
        else:
            assert m.assignment[first.index] == -1
    assert joined >= MIN_JOINED


def test_one_far_touch_alone_is_not_joined_to_a_seed_sized_patch() -> None:
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        m = _patch_map(rng)
        up = m.add(_far_pair(rng)[0])
        assert not up.known and up.primitive_id is None
        assert m.primitives[0].n_points == 8


def _other_walls(rng: np.random.Generator) -> dict[str, np.ndarray]:
    return {
        # a parallel bore 5 cm off, touched on its side away from the first (d ≈ 5 cm)
        "bore 5 cm off": _noisy(
            _on_bore(np.array([0.0, 0.4]), np.array([0.3, 0.36]), RADIUS, 0.05), rng
        ),
        # a coaxial bore 6 mm (6 σ) wider: within the patch's prediction band at each touch,
        # so only the refit can tell
        "bore 6 mm wider": _far_pair(rng, RADIUS + 0.006),
        # a flat wall 5 cm beyond the bore
        "plane": _noisy(np.array([[RADIUS + 0.05, 0.02, 0.3], [RADIUS + 0.05, -0.03, 0.36]]), rng),
    }


@pytest.mark.parametrize("wall", ["bore 5 cm off", "bore 6 mm wider", "plane"])
def test_two_far_touches_of_another_wall_are_not_joined(wall: str) -> None:
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        m = _patch_map(rng)
        pts = _other_walls(rng)[wall]
        assert all(m.explains(p) is None for p in pts)
        ups = [m.add(p) for p in pts]
        assert not any(u.known for u in ups), (seed, wall)
        assert np.all(m.assignment[[u.index for u in ups]] == -1)
        assert m.primitives[0].n_points == 8
