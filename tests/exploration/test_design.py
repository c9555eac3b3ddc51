"""The Cramér–Rao floor: a certified lower bound, met by no strategy run."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.environments import generic
from tactile_opt.exploration import crb_floor, explore, touch_floor
from tactile_opt.fitting import crb
from tactile_opt.geometry import Cylinder

SIGMA, TOL = 1e-3, 0.01


def test_full_turn_of_a_bore_needs_the_textbook_count() -> None:
    # uniform touches around a full turn: var(r) = σ²/N, so N >= (Z95 σ / (tol r))²
    c = Cylinder([0, 0, 0], [0, 0, 1], 0.115)
    rng = np.random.default_rng(0)
    phi, z = rng.uniform(0, 2 * np.pi, 800), rng.uniform(-0.3, 0.3, 800)
    pts = np.column_stack([0.115 * np.cos(phi), 0.115 * np.sin(phi), z])
    f = touch_floor(c, pts, SIGMA, TOL)
    assert f.bound == pytest.approx((1.959963984540054 * SIGMA / (TOL * 0.115)) ** 2, rel=0.02)
    assert f.bound <= f.design + 1e-9
    assert f.touches == f.dof == 5


def test_no_design_of_fewer_touches_meets_the_tolerance() -> None:
    # a partial arc: the floor is above dof; random designs of floor - 1 points never meet it
    c = Cylinder([0, 0, 0], [0, 0, 1], 0.115)
    rng = np.random.default_rng(1)
    phi, z = rng.uniform(0, 1.2, 600), rng.uniform(-0.2, 0.2, 600)
    pts = np.column_stack([0.115 * np.cos(phi), 0.115 * np.sin(phi), z])
    f = touch_floor(c, pts, SIGMA, TOL)
    assert f.touches > f.dof
    n = f.touches - 1
    for _ in range(200):
        sub = pts[rng.choice(len(pts), n, replace=False)]
        assert 1.96 * crb(c, sub, SIGMA).std["radius"] > TOL * 0.115


@pytest.mark.slow
def test_no_strategy_reaches_the_tolerance_in_fewer_touches_than_the_floor() -> None:
    env = generic()
    floor = crb_floor(env, TOL, SIGMA)
    assert {w.label for w in floor.walls} == set(env.ground_truth)
    for strategy in ("best-cone", "info-gain"):
        rec = explore(env, strategy, seed=3, max_touches=150)
        if rec.oracle_identified:
            assert rec.n_touches >= floor.touches
