"""The rollout: jit against eager execution, gradients against finite differences, contact."""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tactile_opt.control import (
    ContactModel,
    RolloutConfig,
    WallPatch,
    contact_force,
    default_log_gains,
    gains_from_impedance,
    rollout,
)
from tactile_opt.control._jax import enable_x64
from tactile_opt.errors import InvalidInputError
from tactile_opt.sim import ImpedanceGains


def _one(problem, i=0):
    return jax.tree_util.tree_map(lambda a: a[i], problem.scenarios)


def test_jit_matches_eager(problem):
    """2 ticks with and without jit: the same float64 operations, so equal to round-off."""
    config = RolloutConfig(n_ticks=2)
    gains = gains_from_impedance(ImpedanceGains())
    args = (problem.model, gains, _one(problem), jax.random.key(3))
    jitted = jax.jit(functools.partial(rollout, config=config))(*args)
    with jax.disable_jit():
        eager = rollout(*args, config=config)
    for a, b in zip(jitted, eager, strict=True):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-9, atol=1e-13)
    assert float(jnp.max(jnp.abs(jitted.f_command))) > 1e-3  # the controller acted


def test_gradient_matches_finite_differences(problem):
    """Central differences in log space, step 1e-4: truncation ~1e-8 relative for a smooth
    loss, round-off ~1e-12 / 1e-4; agreement to 1e-4 relative of the largest component."""
    x0 = default_log_gains()
    val, grad = problem.value_and_grad(x0)
    assert np.isfinite(val) and np.all(np.isfinite(grad))
    h = 1e-4
    fd = np.array(
        [
            (problem.value(x0 + h * e) - problem.value(x0 - h * e)) / (2 * h)
            for e in np.eye(4)
        ]
    )
    np.testing.assert_allclose(grad, fd, rtol=1e-4, atol=1e-4 * np.max(np.abs(fd)))
    assert np.max(np.abs(grad)) > 1e-3  # a gradient that says something


def test_every_scenario_touches_and_declares(problem):
    m = problem.per_scenario(default_log_gains())
    assert np.all(m["missed"] < 0.05)
    assert np.all(m["peak_force"] > 0.3)  # the wall was hit
    assert np.all(m["error"] < 5e-4)  # declared on the wall, not off it


def test_contact_force_is_smooth_penalty():
    enable_x64()
    wall = WallPatch(
        jnp.zeros(3), jnp.array([0.0, 0.0, 1.0]), jnp.zeros(1), jnp.zeros((1, 3)), jnp.zeros(1)
    )
    cm = ContactModel()
    f = jax.jit(functools.partial(contact_force, contact=cm))
    _, fn_far, _, _ = f(wall, jnp.array([0.0, 0.0, cm.tip_radius + 1e-3]), jnp.zeros(3))
    assert float(fn_far) < 1e-4
    pen = 1e-4
    force, fn, k, _ = f(wall, jnp.array([0.0, 0.0, cm.tip_radius - pen]), jnp.zeros(3))
    # softplus smoothing adds ε·log(1 + e^(-pen/ε)) = 1.3e-7 m to the 1e-4 m penetration
    assert float(fn) == pytest.approx(cm.stiffness * pen, rel=2e-3)
    np.testing.assert_allclose(force, [0.0, 0.0, float(fn)], atol=1e-12)
    gate = 1.0 / (1.0 + np.exp(-pen / cm.smoothing))
    assert float(k[2, 2]) == pytest.approx(cm.stiffness * gate, rel=1e-9)
    # friction opposes sliding
    force, fn, _, _ = f(wall, jnp.array([0.0, 0.0, cm.tip_radius - pen]), jnp.array([0.1, 0, 0]))
    assert float(force[0]) == pytest.approx(-cm.friction * float(fn), rel=1e-2)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_ticks": 0}, "n_ticks must be a positive int"),
        ({"substeps": 1.5}, "substeps must be a positive int"),
        ({"velocity_filter": 0.0}, "velocity_filter must be > 0"),
        ({"encoder_noise": -1.0}, "encoder_noise must be >= 0"),
    ],
)
def test_rollout_config_rejects(kwargs, message):
    with pytest.raises(InvalidInputError, match=message):
        RolloutConfig(**kwargs)
