"""The tuning loss: touch metrics of a rollout, a stability margin and their weighted sum.

With ``p_k`` the detection hazard of tick ``k`` and ``S_k = Π_{j≤k} (1 - p_j)`` the probability
that no touch has been declared yet, a rollout of ``N`` ticks gives

* the expected detection time ``T = Σ_k S_{k-1} p_k t_k + S_N t_N`` [s];
* the expected error of the encoder-only estimate, its distance from the tip-centre surface,
  ``E = Σ_k S_{k-1} p_k |ĝ_k| / (1 - S_N)`` [m] (what a map fitted to the touches sees: a
  false early touch stands off the wall, a late one is pressed into it);
* the peak contact force before the declaration, ``F = smax_k S_{k-1} F_k`` [N];
* the bounce, the largest gap re-opened after the first contact, ``B = smax_k S_{k-1} C_{k-1}
  g_k^+`` [m] (``C_k`` the soft probability that the wall was touched by tick ``k``);
* the stability margin of the sampled loop, ``1 - \\max(K T_c^2 / m, D T_c / m)`` for the
  smallest tip inertia ``m`` (the prober's own admissibility test, :class:`MujocoProber`).

The loss of a scenario is

.. math::
    \\ell = \\frac{T}{T_0} + \\left(\\frac{E}{E_0}\\right)^2
    + \\left(\\frac{[F - F_{max}]^+}{F_0}\\right)^2 + \\left(\\frac{[B - B_{max}]^+}{B_0}\\right)^2
    + w_m \\left(\\frac{[μ_{min} - μ]^+}{0.1}\\right)^2 + w_{miss} S_N,

with smooth hinges ``[z]^+ = s·softplus(z/s)``; a batch averages ``ℓ`` over its scenarios.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from tactile_opt.control.dynamics import ArmModel, mass_matrix, tip_jacobian
from tactile_opt.control.rollout import Gains, RolloutConfig, Scenario, Trajectory, rollout

__all__ = [
    "LossWeights",
    "TouchMetrics",
    "batch_loss",
    "gains_from_log",
    "log_from_gains",
    "min_tip_inertia",
    "scenario_loss",
    "stability_margin",
    "touch_metrics",
]

#: Poses (pitch, elbow) at which the prober checks the tip inertia [rad].
_CHECK_POSES = ((0.3, 0.5), (1.2, 1.0), (0.6, 2.0))


class LossWeights(NamedTuple):
    """Scales, limits and weights of the loss (module docstring); a pytree of floats.

    Attributes
    ----------
    time_scale : ``T_0`` [s].
    error_scale : ``E_0`` [m].
    force_limit, force_scale : ``F_max``, ``F_0`` [N].
    bounce_limit, bounce_scale : ``B_max``, ``B_0`` [m].
    margin_min, margin_weight : ``μ_min`` and ``w_m``.
    miss_weight : ``w_miss`` (a touch never declared in the horizon).
    """

    time_scale: float = 0.05  # [s]
    error_scale: float = 1e-4  # [m]
    force_limit: float = 3.0  # [N]
    force_scale: float = 0.5  # [N]
    bounce_limit: float = 2e-5  # [m]
    bounce_scale: float = 2e-5  # [m]
    margin_min: float = 0.3
    margin_weight: float = 10.0
    miss_weight: float = 20.0


class TouchMetrics(NamedTuple):
    """Smooth touch metrics of one rollout (module docstring).

    Attributes
    ----------
    detect_time : expected time of the declaration from the motion's start [s].
    error : expected distance of the estimate from the tip-centre surface [m].
    peak_force : smooth peak contact force before the declaration [N].
    bounce : smooth largest re-opened gap [m].
    missed : probability that no touch is declared within the horizon.
    """

    detect_time: jax.Array
    error: jax.Array
    peak_force: jax.Array
    bounce: jax.Array
    missed: jax.Array


def _smooth_max(v: jax.Array, scale: float) -> jax.Array:
    return scale * jax.scipy.special.logsumexp(v / scale)


def _hinge(z: jax.Array, scale: float) -> jax.Array:
    return scale * jax.nn.softplus(z / scale)


def touch_metrics(traj: Trajectory) -> TouchMetrics:
    """The smooth metrics of a trajectory (un-batched)."""
    survive = jnp.cumprod(1.0 - traj.hazard)
    before = jnp.concatenate([jnp.ones(1), survive[:-1]])  # S_{k-1}
    density = before * traj.hazard
    missed = survive[-1]
    detect_time = density @ traj.t + missed * traj.t[-1]
    err = jnp.sqrt(traj.gap_hat**2 + 1e-12)
    error = density @ err / (1.0 - missed + 1e-9)
    peak = _smooth_max(before * traj.force, 0.02)
    eps = 2e-6
    touched = 1.0 - jnp.cumprod(1.0 - jax.nn.sigmoid(-traj.gap / eps))
    touched_before = jnp.concatenate([jnp.zeros(1), touched[:-1]])
    reopened = touched_before * before * _hinge(traj.gap, eps)
    bounce = _smooth_max(reopened, 2e-6)
    return TouchMetrics(detect_time, error, peak, bounce, missed)


def min_tip_inertia(model: ArmModel, q0: jax.Array | None = None) -> jax.Array:
    """Smallest eigenvalue of the tip inertia ``Λ = J^{-T} M J^{-1}`` [kg] over the prober's
    check poses (and ``q0`` (3,) if given)."""
    poses = [jnp.array([0.0, a, b]) for a, b in _CHECK_POSES]
    if q0 is not None:
        poses.append(q0)

    def smallest(q: jax.Array) -> jax.Array:
        jac = tip_jacobian(model, q)
        lam = jnp.linalg.inv(jac @ jnp.linalg.solve(mass_matrix(model, q), jac.T))
        return jnp.linalg.eigvalsh(0.5 * (lam + lam.T))[0]

    return jnp.min(jnp.stack([smallest(q) for q in poses]))


def stability_margin(gains: Gains, tip_inertia: jax.Array, *, period: float) -> jax.Array:
    """``1 - max(K T² / m, D T / m)`` for the tip inertia ``m`` [kg] and control period ``T``
    [s] (negative: the prober rejects the gains)."""
    k_ratio = gains.stiffness * period**2 / tip_inertia
    d_ratio = gains.damping * period / tip_inertia
    return 1.0 - jnp.maximum(k_ratio, d_ratio)


def scenario_loss(
    gains: Gains, traj: Trajectory, margin: jax.Array, weights: LossWeights
) -> tuple[jax.Array, TouchMetrics]:
    """``ℓ`` of one rollout (module docstring) and its metrics."""
    del gains
    m = touch_metrics(traj)
    w = weights
    loss = (
        m.detect_time / w.time_scale
        + (m.error / w.error_scale) ** 2
        + (_hinge(m.peak_force - w.force_limit, 0.1 * w.force_scale) / w.force_scale) ** 2
        + (_hinge(m.bounce - w.bounce_limit, 0.1 * w.bounce_scale) / w.bounce_scale) ** 2
        + w.margin_weight * (_hinge(w.margin_min - margin, 0.01) / 0.1) ** 2
        + w.miss_weight * m.missed
    )
    return loss, m


def gains_from_log(log_gains: jax.Array) -> Gains:
    """``Gains`` from their natural logarithms (4,)."""
    e = jnp.exp(log_gains)
    return Gains(e[0], e[1], e[2], e[3])


def log_from_gains(gains: Gains) -> jax.Array:
    """Natural logarithms of ``gains``, (4,)."""
    return jnp.log(jnp.stack([jnp.asarray(g, dtype=jnp.float64) for g in gains]))


def batch_loss(
    log_gains: jax.Array,
    model: ArmModel,
    scenarios: Scenario,
    keys: jax.Array,
    tip_inertia: jax.Array,
    *,
    config: RolloutConfig,
    weights: LossWeights,
) -> tuple[jax.Array, TouchMetrics]:
    """Mean loss over a batch of scenarios (leading axis ``B`` on every field of
    ``scenarios`` and on ``keys``) as a function of the log gains (4,); also the per-scenario
    metrics ``(B,)``. Pure; ``jax.jit`` it with ``config`` and ``weights`` static, and
    ``jax.value_and_grad(..., has_aux=True)`` for gradients."""
    gains = gains_from_log(log_gains)
    margin = stability_margin(gains, tip_inertia, period=config.control_period)

    def one(scenario: Scenario, key: jax.Array) -> tuple[jax.Array, TouchMetrics]:
        traj = rollout(model, gains, scenario, key, config=config)
        return scenario_loss(gains, traj, margin, weights)

    losses, metrics = jax.vmap(one)(scenarios, keys)
    return jnp.mean(losses), metrics
