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


def test_a_yaw_flip_near_the_axis_is_a_clear_status_not_a_touch():
    """Passing ~1 mm from the axis the plan flips the yaw branch by ~π; the arm may not manage
    it in the time budget (a known gap), but then the motion says so ("workspace")."""
    pr = MujocoProber(lab_tank(), rng=np.random.default_rng(0), start=(-0.001, 0.004, -0.254))
    r = pr.move_line((0.39, -0.86, -0.33), max_travel=0.04)
    assert r.touch is None and r.status in ("max_travel", "workspace")
    assert not pr.evaluations[-1].detected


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
