"""The one impedance law: numpy and JAX agree on it, and both closed loops use it."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tactile_opt.sim import impedance
from tactile_opt.sim.controller import ImpedanceGains

jax = pytest.importorskip("jax")
jnp = jax.numpy

_vec = arrays(np.float64, 3, elements=st.floats(-1.0, 1.0))
_gain = st.floats(1.0, 2000.0)


@given(x=_vec, xdot=_vec, x_d=_vec, v_d=_vec, k=_gain, c=_gain)
@settings(max_examples=20, deadline=None)
def test_the_law_is_the_same_in_numpy_and_under_jit(x, xdot, x_d, v_d, k, c) -> None:
    from tactile_opt.control import Gains
    from tactile_opt.control._jax import enable_x64

    enable_x64()
    gains = ImpedanceGains(stiffness=k, damping=c)
    f_np = impedance.impedance_force(x, xdot, x_d, v_d, gains)
    np.testing.assert_array_equal(f_np, k * (x_d - x) + c * (v_d - xdot))
    jg = Gains(*(jnp.asarray(v) for v in (k, c, 0.0, 0.0)))
    f_jax = jax.jit(impedance.impedance_force)(x, xdot, x_d, v_d, jg)
    np.testing.assert_allclose(np.asarray(f_jax), f_np, rtol=1e-12, atol=1e-9)
    jac = np.outer(x, v_d) + np.eye(3)
    tau_np = impedance.joint_torque(jac, f_np, xdot)
    np.testing.assert_allclose(tau_np, jac.T @ f_np + xdot, rtol=1e-12, atol=1e-12)
    tau_jax = jax.jit(impedance.joint_torque)(jac, f_np, xdot)
    np.testing.assert_allclose(np.asarray(tau_jax), tau_np, rtol=1e-12, atol=1e-9)
    a = impedance.filter_gain(0.004, 0.008)
    qd = impedance.filter_velocity(xdot, x_d, x, a, 0.004)
    qd_jax = jax.jit(impedance.filter_velocity, static_argnums=(3, 4))(xdot, x_d, x, a, 0.004)
    np.testing.assert_allclose(np.asarray(qd_jax), qd, rtol=1e-12, atol=1e-9)


class _Spy:
    """Wraps the shared law and counts the calls."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, *args):
        self.calls += 1
        return impedance.impedance_force(*args)


@pytest.mark.sim
def test_the_mujoco_loop_uses_the_shared_law(monkeypatch, floor_env) -> None:
    pytest.importorskip("mujoco")
    from tactile_opt.sim import MujocoProber, closed_loop

    spy = _Spy()
    monkeypatch.setattr(closed_loop, "impedance_force", spy)
    pr = MujocoProber(floor_env, rng=np.random.default_rng(0))
    r = pr.move_line([0.0, 0.0, -1.0], max_travel=0.06)
    assert r.status == "contact"
    assert spy.calls > 10  # once per control tick


def test_the_jax_rollout_uses_the_shared_law(monkeypatch) -> None:
    from tactile_opt.control import (
        RolloutConfig,
        arm_model,
        gains_from_impedance,
        rollout,
        sample_scenarios,
    )
    from tactile_opt.control._jax import enable_x64
    from tactile_opt.sim import ArmKinematics

    enable_x64()
    module = __import__("tactile_opt.control.rollout", fromlist=["rollout"])
    assert module.impedance_force is impedance.impedance_force
    assert module.joint_torque is impedance.joint_torque
    spy = _Spy()
    monkeypatch.setattr(module, "impedance_force", spy)
    arm = ArmKinematics(shoulder=(0.0, 0.0, 0.0))
    sc = sample_scenarios(arm, 1, rng=np.random.default_rng(1))
    one = jax.tree_util.tree_map(lambda a: a[0], sc)
    cfg = RolloutConfig(n_ticks=3)
    traj = functools.partial(rollout, config=cfg)(
        arm_model(arm), gains_from_impedance(ImpedanceGains()), one, jax.random.key(0)
    )
    assert spy.calls >= 1  # traced once by the scan
    assert traj.f_command.shape == (3, 3)
