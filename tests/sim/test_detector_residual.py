"""The detector's residual test: the external tip force from the joint torques."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import InvalidInputError
from tactile_opt.sim import ArmKinematics
from tactile_opt.sim.contact import ContactDetector, external_tip_force

ARM = ArmKinematics(shoulder=(0.0, 0.0, 0.0))
angles = st.floats(-2.5, 2.5)


@settings(max_examples=60, deadline=None)
@given(angles, st.floats(0.3, 2.5), st.floats(0.5, 2.5), st.floats(-3, 3), st.floats(-3, 3),
       st.floats(-3, 3))  # fmt: skip
def test_external_force_is_recovered_from_the_joint_torques(q1, q2, q3, fx, fy, fz):
    """τ = Jᵀ F gives back F where J is well conditioned (the damping λ² only shrinks
    directions whose singular value is comparable to λ = 0.02 m)."""
    q = np.array([q1, q2, q3])
    jac = ARM.jacobian(q)
    sv = np.linalg.svd(jac, compute_uv=False)
    f = np.array([fx, fy, fz])
    est = external_tip_force(jac, jac.T @ f)
    # the damped solution scales each singular direction by σ²/(σ² + λ²)
    tol = (0.02**2 / (sv[-1] ** 2 + 0.02**2)) * np.linalg.norm(f) + 1e-12
    assert np.linalg.norm(est - f) <= tol * 1.0001


def test_a_force_along_a_singular_direction_is_underestimated_not_amplified():
    q = np.array([0.3, 1.0, 0.0])  # stretched arm: the radial direction moves no joint
    jac = ARM.jacobian(q)
    radial = ARM.forward(q) / np.linalg.norm(ARM.forward(q))
    est = external_tip_force(jac, jac.T @ radial + 1e-4)  # 0.1 mN·m of torque noise
    assert abs(est @ radial) <= 1.0 + 1e-9
    assert np.linalg.norm(est) < 1.0


@pytest.mark.parametrize("value", [-0.1, float("nan")])
def test_bad_external_force_threshold_raises(value):
    with pytest.raises(InvalidInputError, match="external_force"):
        ContactDetector(external_force=value)
