"""The arm's kinematics and statics against MuJoCo and finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_opt.errors import InvalidInputError, OutsideWorkspaceError
from tactile_opt.probing import Workspace
from tactile_opt.sim.arm import ArmKinematics
from tactile_opt.sim.mjcf import ModelOptions, arm_mjcf

FIXED = ArmKinematics(shoulder=(0.0, 0.0, 0.1), yaw_axis=(0.3, -0.2, 1.0))
FIELD = ArmKinematics(shoulder=(0.0, 0.0, 0.0), stroke=2.6, stroke_axis=(0.0, 0.0, -1.0))
ARMS = {"fixed": FIXED, "field": FIELD}

angles = st.floats(-2.8, 2.8)


def _q(arm: ArmKinematics, s: float, a: float, b: float, c: float) -> np.ndarray:
    return np.array(([s] if arm.prismatic else []) + [a, b, c])


@pytest.mark.sim
@pytest.mark.parametrize("name", ARMS)
def test_forward_jacobian_gravity_match_mujoco(name):
    import mujoco

    arm = ARMS[name]
    m = mujoco.MjModel.from_xml_string(arm_mjcf(arm, ModelOptions(n_tiles=1)))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    site = m.site("tip").id
    for _ in range(20):
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1])
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        jp = np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jp, None, site)
        x, jac, grav = arm.state(q)
        # exact same maths in double precision: agreement to rounding
        np.testing.assert_allclose(d.site_xpos[site], arm.forward(q), atol=1e-12)
        np.testing.assert_allclose(x, arm.forward(q), atol=1e-12)
        np.testing.assert_allclose(jp, arm.jacobian(q), atol=1e-12)
        np.testing.assert_allclose(jac, jp, atol=1e-12)
        np.testing.assert_allclose(d.qfrc_bias, arm.gravity_torque(q), atol=1e-10)
        np.testing.assert_allclose(grav, d.qfrc_bias, atol=1e-10)


@given(st.floats(0.0, 2.6), angles, angles, angles)
def test_jacobian_matches_finite_differences(s, a, b, c):
    q = _q(FIELD, s, a, b, c)
    h = 1e-6
    fd = np.column_stack(
        [(FIELD.forward(q + h * e) - FIELD.forward(q - h * e)) / (2 * h) for e in np.eye(4)]
    )
    # central differences: error ~ h² |x'''| ≈ 1e-12 m, rounding ~ 1e-16 / h
    np.testing.assert_allclose(FIELD.jacobian(q), fd, atol=1e-8)


@given(angles, st.floats(-2.5, 2.5), st.floats(0.2, 2.7).map(lambda v: v * np.sign(v)))
def test_inverse_recovers_the_tip(a, b, c):
    q = _q(FIXED, 0.0, a, b, c)
    x = FIXED.forward(q)
    q_back = FIXED.inverse(x, q_ref=q)
    np.testing.assert_allclose(FIXED.forward(q_back), x, atol=1e-9)


def test_from_workspace_copies_the_base_pose():
    ws = Workspace(shoulder=(1.0, 2.0, 3.0), stroke=0.5, yaw_axis=(0, 1, 1))
    arm = ArmKinematics.from_workspace(ws)
    assert arm.n_joints == 4
    np.testing.assert_allclose(arm.yaw_axis, ws.yaw_axis)
    # the arm's reach is the workspace shell: a stretched arm reaches L1 + L2
    x = arm.forward(np.array([0.0, 0.3, 0.4, 0.0]))
    assert np.linalg.norm(x - ws.shoulder) == pytest.approx(ws.outer_radius)


@pytest.mark.parametrize(
    ("target", "error", "match"),
    [
        ((0.0, 0.0, 0.6), OutsideWorkspaceError, "arm reaches"),
        ((0.0, 0.0, 0.1), OutsideWorkspaceError, "arm reaches"),
        ((np.nan, 0.0, 0.0), InvalidInputError, "finite"),
        ((0.0, 0.0), InvalidInputError, "shape"),
    ],
)
def test_inverse_rejects_bad_targets(target, error, match):
    with pytest.raises(error, match=match):
        FIXED.inverse(target)


def test_inverse_respects_joint_limits():
    narrow = ArmKinematics(shoulder=(0, 0, 0), limits=[(-0.1, 0.1), (-2.8, 2.8), (-2.8, 2.8)])
    # straight sideways along +y needs a yaw of ±90°
    with pytest.raises(OutsideWorkspaceError, match="joint limits"):
        narrow.inverse((0.0, 0.2, -0.15))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"stroke": -1.0}, "stroke"),
        ({"link_lengths": (0.2, 0.0)}, "link_lengths"),
        ({"limits": [(0.0, 1.0)]}, "limits"),
        ({"limits": [(1.0, 0.0), (0, 1), (0, 1)]}, "lower < upper"),
        ({"link_masses": (0.1, -1.0)}, "link_masses"),
        ({"yaw_axis": (0.0, 0.0, 0.0)}, "non-zero"),
    ],
)
def test_bad_arm_raises(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        ArmKinematics(shoulder=(0, 0, 0), **kwargs)


def test_bad_joint_vector_raises():
    with pytest.raises(InvalidInputError, match=r"shape \(3,\)"):
        FIXED.forward([0.0, 0.0])
