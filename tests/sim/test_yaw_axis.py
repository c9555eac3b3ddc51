"""The arm near its yaw axis and at the edge of its reach: no touch in open space, and every
motion ends with a clear status (the fixes of issue 7's false touches)."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.environments import generic, lab_tank
from tactile_opt.errors import InvalidInputError
from tactile_opt.exploration import explore
from tactile_opt.probing import Workspace
from tactile_opt.sim import MujocoProber
from tactile_opt.sim.contact import ContactDetector

pytestmark = pytest.mark.sim


@pytest.mark.parametrize(
    ("start", "direction"),
    [
        ((0.004, 0.0, -0.25), (0.0, 1.0, 0.0)),  # across the arm's plane, 4 mm off the axis
        ((0.0, 0.0, -0.25), (0.0, -1.0, 0.2)),  # on the axis
        ((0.002, -0.003, -0.3), (-1.0, 0.5, 0.0)),
    ],
)
def test_motion_near_the_yaw_axis_in_free_space_does_not_touch(start, direction):
    pr = MujocoProber(lab_tank(), rng=np.random.default_rng(0), start=start)
    r = pr.move_line(direction, max_travel=0.04)
    assert r.touch is None and r.status == "max_travel"
    ev = pr.evaluations[-1]
    assert not ev.detected and ev.first_center is None
    # the tip followed the line: it ends near the commanded end
    d = np.asarray(direction) / np.linalg.norm(direction)
    assert np.linalg.norm(r.end - (np.asarray(start) + 0.04 * d)) < 0.003


def test_a_path_through_the_yaw_axis_region_is_executed_with_a_touch():
    """Passing ~1 mm from the axis the yaw must turn by ~π (and here past its limit on one
    labelling): the stiff near-axis yaw turns it while the set point waits, and the motion
    goes on to the wall: a touch, not a "yaw did not follow" status."""
    start = np.array([-0.001, 0.004, -0.254])
    d = np.array([0.39, -0.86, -0.33])
    d /= np.linalg.norm(d)
    pr = MujocoProber(lab_tank(), rng=np.random.default_rng(0), start=start)
    r = pr.move_line(d, max_travel=0.04)
    assert r.touch is None and r.status == "max_travel"
    assert not pr.evaluations[-1].detected and pr.evaluations[-1].first_center is None
    # the flip happens in free space; the tip then follows the line to its end
    assert np.linalg.norm(r.end - (start + 0.04 * d)) < 0.003
    r = pr.move_line(d)
    ev = pr.evaluations[-1]
    assert r.status == "contact" and ev.first_center is not None
    assert ev.error < 0.002
    assert not pr._lost_plan


@pytest.mark.parametrize(
    ("start", "direction"),
    [
        ((0.0005, 0.0, -0.25), (0.0, 1.0, 0.0)),
        ((0.02, 0.0, -0.3), (-1.0, 1e-4, 0.0)),  # across the axis at 2 µm
    ],
)
def test_lines_across_the_axis_reach_the_wall(start, direction):
    pr = MujocoProber(lab_tank(), rng=np.random.default_rng(1), start=start)
    r = pr.move_line(direction)
    ev = pr.evaluations[-1]
    assert r.status == "contact" and ev.first_center is not None and ev.error < 0.002


def test_an_arc_past_the_yaw_range_ends_at_the_limit_without_a_touch():
    """A full turn about the yaw axis from yaw ≈ -0.5 rad passes the +225° limit: the motion
    stops there with status "workspace" (the joint's reach), the detector silent."""
    pr = MujocoProber(lab_tank(), rng=np.random.default_rng(0), start=(-0.0313, 0.0169, -0.3984))
    r = pr.move_arc((0.0, 0.0, -0.4), (0.0, 0.0, 1.0))
    ev = pr.evaluations[-1]
    assert r.status == "workspace" and r.touch is None
    assert not ev.detected and ev.first_center is None
    hi = pr.arm.limits[0, 1]
    assert hi - 0.15 < pr._q_hat[0] < hi


@pytest.mark.parametrize(("external_force", "false_touch"), [(0.0, True), (0.3, False)])
def test_the_residual_test_removes_a_free_space_stall(external_force, false_touch):
    """Crossing near the yaw axis the tip lags its set point: the stall test alone (residual
    off) declares a touch in free space; the residual of the robot's model (no external
    force) rejects it and the motion runs to its end."""
    pr = MujocoProber(lab_tank(), rng=np.random.default_rng(0), start=(-0.0019, 0.0196, -0.2311),
                      detector=ContactDetector(external_force=external_force))  # fmt: skip
    r = pr.move_line((0.1247, -0.7405, -0.6604), max_travel=0.05)
    ev = pr.evaluations[-1]
    assert ev.first_center is None  # free space throughout
    assert ev.detected is false_touch
    assert r.status == ("contact" if false_touch else "max_travel")


def test_workspace_is_thinned_to_a_well_conditioned_elbow():
    env = lab_tank()
    pr = MujocoProber(env, rng=np.random.default_rng(0))
    ws = pr.workspace
    assert env.workspace.inner_radius < ws.inner_radius < ws.outer_radius
    assert ws.outer_radius < env.workspace.outer_radius
    # a motion to the edge of the reach ends inside it, so the next motion can start
    r = pr.move_line([0.2, -0.47, -0.86])
    assert r.status == "workspace" and r.touch is None
    assert ws.contains(r.end[None])[0]
    assert pr.evaluations[-1].first_center is None and not pr.evaluations[-1].detected
    r2 = pr.move_line([0.0, 0.0, 1.0], max_travel=0.02)
    assert r2.status == "max_travel" and r2.length > 0.015


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"min_reach": 0.01}, "min_reach must be in"),
        ({"max_reach": 0.5}, "max_reach must be in"),
        ({"min_reach": 0.2, "max_reach": 0.1}, "must be < max_reach"),
    ],
)
def test_bad_reach_raises(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        Workspace(shoulder=(0.0, 0.0, 0.0), **kwargs)


def test_explore_with_the_arm_terminates_with_a_status():
    env = generic()
    pr = MujocoProber(env, rng=np.random.default_rng(0))
    rec = explore(env, "best-cone", prober=pr, tolerance=0.02, max_touches=4, max_motions=12)
    assert rec.stop_reason in {"identified", "max_touches", "max_motions", "max_path", "stuck"}
    assert rec.stop_reason != "stuck"
    assert 1 <= rec.n_touches <= 4
    # every declared touch had a true contact (no false touches)
    detected = [ev for ev in pr.evaluations if ev.detected]
    assert detected and all(ev.first_center is not None for ev in detected)
    assert pr.elapsed > 0.0
