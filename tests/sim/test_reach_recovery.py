"""A tip left just beyond the arm's reach is brought back inside, so later paths can move
(without it the exploration loop saw only zero-length paths and ended "stuck")."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.sim import MujocoProber

pytestmark = pytest.mark.sim


def _beyond_reach(pr: MujocoProber, excess: float) -> np.ndarray:
    """Put the arm at rest with the tip ``excess`` beyond the workspace's outer radius."""
    r = pr.workspace.outer_radius + excess
    x = np.array([0.0, r * 0.85, -r * np.sqrt(1 - 0.85**2)])
    q = pr.arm.inverse(x)
    pr.data.qpos[:] = q
    pr.data.qvel[:] = 0.0
    pr._mj.mj_forward(pr.model, pr.data)
    pr._tau = pr._gravity(q)
    pr._q_hat = pr._read_encoders()
    pr._qd_hat = np.zeros(pr.arm.n_joints)
    return x


def test_a_tip_beyond_the_reach_is_brought_back(floor_env) -> None:
    pr = MujocoProber(floor_env, rng=np.random.default_rng(0))
    _beyond_reach(pr, 0.002)
    assert not pr.workspace.contains(pr.position[None])[0]
    r = pr.move_line([1.0, 0.0, 0.0], max_travel=0.02)  # outwards: nothing to do but recover
    assert r.touch is None and r.length > 0.0
    assert pr.workspace.contains(pr.position[None])[0]
    # and the next path moves
    r = pr.move_line([-1.0, 0.0, 0.0], max_travel=0.02)
    assert r.length == pytest.approx(0.02, abs=0.003)


def test_a_tip_too_near_the_shoulder_is_moved_out(floor_env) -> None:
    pr = MujocoProber(floor_env, rng=np.random.default_rng(0))
    inner = pr.workspace.inner_radius
    x = np.array([0.0, 0.5, -0.866]) * (inner - 0.002)
    q = pr.arm.inverse(x)
    pr.data.qpos[:] = q
    pr._mj.mj_forward(pr.model, pr.data)
    pr._tau = pr._gravity(q)
    pr._q_hat = pr._read_encoders()
    assert not pr.workspace.contains(pr.position[None])[0]
    r = pr.move_line([0.0, 1.0, 0.0], max_travel=0.01)
    assert r.length > 0.0 and pr.workspace.contains(pr.position[None])[0]
