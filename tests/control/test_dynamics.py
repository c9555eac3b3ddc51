"""The JAX arm against MuJoCo: mass matrix, bias forces and a free trajectory under torques."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tactile_opt.control import arm_model, bias_forces, mass_matrix, simulate_free, tip_position
from tactile_opt.errors import InvalidInputError
from tactile_opt.sim import ModelOptions, arm_mjcf

pytestmark = pytest.mark.sim

#: Both sides integrate the same equations in float64 with the same implicit Euler step, so
#: they agree to round-off: measured 2e-16 rad after 200 steps; 1e-10 leaves room for
#: another BLAS while catching any modelling difference (a 1 % inertia error gives ~1e-4 rad).
TRAJ_TOL = 1e-10


@pytest.fixture(scope="module")
def mj(arm):
    mujoco = pytest.importorskip("mujoco")
    opt = ModelOptions(n_tiles=1)
    model = mujoco.MjModel.from_xml_string(arm_mjcf(arm, opt))
    return mujoco, model, mujoco.MjData(model), opt


def test_mass_matrix_and_bias_match_mujoco(mj, arm):
    mujoco, m, d, opt = mj
    model = arm_model(arm, opt)
    mass = jax.jit(mass_matrix)
    bias = jax.jit(bias_forces)
    for q, qd in (([0.3, 0.6, 0.9], [0.5, -0.3, 0.8]), ([-2.0, 1.4, -0.7], [-1.0, 0.2, 2.0])):
        d.qpos[:], d.qvel[:] = q, qd
        mujoco.mj_forward(m, d)
        full = np.zeros((3, 3))
        mujoco.mj_fullM(m, d, full)
        np.testing.assert_allclose(mass(model, jnp.asarray(q)), full, atol=1e-14)
        np.testing.assert_allclose(
            bias(model, jnp.asarray(q), jnp.asarray(qd)), d.qfrc_bias, atol=1e-13
        )
        np.testing.assert_allclose(
            jax.jit(tip_position)(model, jnp.asarray(q)), arm.forward(q), atol=1e-15
        )


def test_free_trajectory_matches_mujoco(mj, arm):
    """Contact off: 200 steps (0.4 s) under gravity compensation plus sinusoidal torques."""
    mujoco, m, d, opt = mj
    q0 = np.array([0.3, 0.6, 0.9])
    mujoco.mj_resetData(m, d)
    d.qpos[:] = q0
    t = np.arange(200) * opt.timestep
    tau = arm.gravity_torque(q0) + 0.05 * np.column_stack(
        [np.sin(7 * t), np.cos(5 * t), np.sin(11 * t)]
    )
    q_mj, qd_mj = [], []
    for k in range(t.size):
        d.ctrl[:] = tau[k] / opt.gear
        mujoco.mj_step(m, d)
        q_mj.append(d.qpos.copy())
        qd_mj.append(d.qvel.copy())
    q, qd = simulate_free(arm_model(arm, opt), q0, np.zeros(3), tau)
    assert np.max(np.abs(np.array(q_mj) - q0)) > 0.1  # the arm really moved
    np.testing.assert_allclose(q, q_mj, atol=TRAJ_TOL)
    np.testing.assert_allclose(qd, qd_mj, atol=100 * TRAJ_TOL)


@pytest.mark.parametrize(
    ("q0", "qd0", "tau", "message"),
    [
        (np.zeros(4), np.zeros(3), np.zeros((2, 3)), r"q0, qd0 of shape \(3,\)"),
        (np.zeros(3), np.zeros(3), np.zeros(3), r"torques \(T, 3\)"),
    ],
)
def test_simulate_free_rejects_bad_shapes(arm, q0, qd0, tau, message):
    with pytest.raises(InvalidInputError, match=message):
        simulate_free(arm_model(arm), q0, qd0, tau)
