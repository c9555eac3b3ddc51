"""MujocoProber: touches from encoders only, against MuJoCo's true contact and the exact wall."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.environments import generic
from tactile_opt.errors import (
    InvalidInputError,
    OutsideFreeSpaceError,
    SimulationError,
)
from tactile_opt.sim import ImpedanceGains, MujocoProber

pytestmark = pytest.mark.sim

#: The issue's bound on the encoder-only estimate; backlash (0.1°, compensated) and 16-bit×100
#: encoders give ~0.01 mm, MuJoCo's soft contact at the 0.5 N threshold ~0.01 mm.
TOUCH_TOL = 0.002


def _check_touch(pr, result, wall_center):
    assert result.status == "contact"
    ev = pr.evaluations[-1]
    touch = result.touch
    assert ev.detected and ev.first_center is not None  # MuJoCo did touch
    assert np.linalg.norm(touch.point - touch.true_point) < TOUCH_TOL  # encoders vs truth
    assert np.linalg.norm(touch.point - wall_center) < TOUCH_TOL  # vs the exact wall
    assert 0.0 < ev.detection_delay < 0.1
    # after the back-off the tip is free again and inside the workspace
    assert pr.env.eroded(pr.tip_radius).contains(result.end[None])[0]


def test_flat_floor_touch(floor_env):
    pr = MujocoProber(floor_env, rng=np.random.default_rng(0))
    r = pr.move_line([0.0, 0.0, -1.0])
    p0 = floor_env.start
    _check_touch(pr, r, np.array([p0[0], p0[1], -0.3 + pr.tip_radius]))
    assert r.touch.label == "floor"
    np.testing.assert_allclose(r.touch.normal, [0.0, 0.0, -1.0], atol=1e-9)
    assert r.length == pytest.approx(0.035 + pr.retract, abs=0.003)
    assert pr.elapsed > r.length / pr.speed  # simulated time, ramps included


def test_cylinder_touch_off_the_normal():
    env = generic()
    pr = MujocoProber(env, rng=np.random.default_rng(0), start=(0.05, 0.0, 0.05))
    d = np.array([1.0, 0.4, -0.1])
    d /= np.linalg.norm(d)
    hit = env.eroded(pr.tip_radius).cast_rays(pr.position[None], d[None])
    r = pr.move_line(d)
    _check_touch(pr, r, np.asarray(hit.points[0]))
    assert r.touch.label == "body"


def test_irregular_wall_touches():
    """On a wall with 1.3 % (1.5 mm) bumps the detector still fires, and the estimate is where
    MuJoCo's tip touches the *perturbed* wall, not the ideal cylinder."""
    env = generic().with_irregular_walls(0.013, correlation_length=0.05, seed=3)
    start = (0.07, 0.0, 0.05)
    pr = MujocoProber(env, rng=np.random.default_rng(0), start=start)
    ideal = env.ground_truth["body"]
    off_ideal = []
    for d in ([1.0, 0.0, 0.0], [0.6, 0.8, 0.0], [1.0, -0.5, 0.2]):
        pr.reset(start)
        r = pr.move_line(d)
        assert r.status == "contact"
        assert np.linalg.norm(r.touch.point - r.touch.true_point) < TOUCH_TOL
        # the ball touches the perturbed wall: its centre is one radius inside it
        sd = float(env.signed_distance(r.touch.point[None])[0])
        assert sd == pytest.approx(-pr.tip_radius, abs=5e-4)
        off_ideal.append(abs(float(ideal.signed_distance(r.touch.point[None])[0]) + pr.tip_radius))
    assert max(off_ideal) > 5e-4  # the bumps are really there


def test_perturbed_environment_touches():
    pytest.importorskip("tactile_opt.geometry.perturbation")
    env = generic().with_irregular_walls(0.01, seed=3)
    pr = MujocoProber(env, rng=np.random.default_rng(0))
    r = pr.move_line([1.0, 0.2, 0.0])
    assert r.status == "contact"
    assert np.linalg.norm(r.touch.point - r.touch.true_point) < TOUCH_TOL
    assert pr.evaluations[-1].wall_distance < TOUCH_TOL


def test_arc_and_max_travel():
    env = generic()
    pr = MujocoProber(env, rng=np.random.default_rng(0), start=(0.06, 0.0, 0.05))
    r = pr.move_line([0.0, 0.0, 1.0], max_travel=0.01)
    assert r.status == "max_travel" and r.touch is None
    np.testing.assert_allclose(r.end, [0.06, 0.0, 0.06], atol=1e-3)
    r = pr.move_arc([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], max_angle=0.3)
    assert r.status == "max_travel"
    assert np.linalg.norm(r.end[:2]) == pytest.approx(0.06, abs=1e-3)
    assert np.arctan2(r.end[1], r.end[0]) == pytest.approx(0.3, abs=0.02)


def test_joint_limits_stop_the_motion():
    env = generic()
    limits = [(-0.2, 0.2), (-2.8, 2.8), (-2.8, 2.8)]
    pr = MujocoProber(env, rng=np.random.default_rng(0), start=(0.05, 0.0, 0.05), limits=limits)
    r = pr.move_line([0.0, 1.0, 0.0])  # the yaw would have to exceed 0.2 rad at y ≈ 0.01 m
    assert r.status == "workspace" and r.touch is None
    assert r.end[1] < 0.015


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"gains": ImpedanceGains(stiffness=3e6, damping=15.0)}, InvalidInputError,
         "unstable gains"),
        ({"gains": ImpedanceGains(stiffness=300.0, damping=3e3)}, InvalidInputError,
         "unstable gains"),
        ({"control_period": 0.003}, InvalidInputError, "multiple of the timestep"),
        ({"start": (0.2, 0.0, 0.05)}, OutsideFreeSpaceError, "not in the free space"),
        ({"tip_radius": 0.0}, InvalidInputError, "tip_radius"),
        ({"rng": 0}, InvalidInputError, "Generator"),
    ],
)  # fmt: skip
def test_bad_setup_raises(kwargs, error, match):
    args = {"rng": np.random.default_rng(0)} | kwargs
    with pytest.raises(error, match=match):
        MujocoProber(generic(), **args)


def test_gain_table_rejects_nonsense():
    with pytest.raises(InvalidInputError, match="stiffness"):
        ImpedanceGains(stiffness=-1.0)


def test_blow_up_is_detected():
    pr = MujocoProber(generic(), rng=np.random.default_rng(0))
    pr.data.qvel[:] = 1e3  # as if the integrator had diverged
    with pytest.raises(SimulationError, match="unstable"):
        pr.move_line([1.0, 0.0, 0.0])
