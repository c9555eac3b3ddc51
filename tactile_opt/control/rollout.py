"""A differentiable rollout of one approach-and-touch motion under impedance control (JAX).

The loop is :class:`~tactile_opt.sim.prober.MujocoProber`'s (the tick of
:mod:`tactile_opt.sim.impedance`, whose law and torque map both use): every control
period the encoders are read (true angles plus quantisation-sized noise from an explicit PRNG
key), the joint speeds low-pass filtered, the commanded tip force
``f = K_x (x_d - x̂) + D_x (v_d - \\dot{\\hat x})`` mapped to torques
``τ = Jᵀ f + τ_g + K_p e_yaw - D_p \\dot{\\hat q}`` and held over the physics substeps. The set
point follows a trapezoidal speed profile along ``direction`` from the start position. The
encoder-only detector is replaced by a smooth surrogate with the same thresholds: the hard
``stalled`` test becomes a product of sigmoids ``s_k``, the streak counter
``n_k = (n_{k-1} + 1) s_k`` and the declaration ``p_k = σ((n_k - n_hold + ½)/w)`` (exact when
the sigmoids saturate); ``p_k`` is the hazard of declaring the touch at tick ``k``.

Everything is a pure function of ``(model, gains, scenario, key)``; the loop is a
``lax.scan`` (an unrolled Python loop does not compile in reasonable time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import jax
import jax.numpy as jnp

from tactile_opt.control.dynamics import (
    ArmModel,
    bias_forces,
    gravity_torque,
    mass_matrix,
    solve3,
    tip_jacobian,
    tip_position,
)
from tactile_opt.control.wall_contact import ContactModel, WallPatch, contact_force, wall_gap
from tactile_opt.errors import InvalidInputError
from tactile_opt.sim.contact import ContactDetector, EncoderModel
from tactile_opt.sim.controller import ImpedanceGains
from tactile_opt.sim.impedance import (
    filter_gain,
    filter_velocity,
    impedance_force,
    joint_torque,
)

__all__ = [
    "Gains",
    "RolloutConfig",
    "Scenario",
    "Trajectory",
    "gains_from_impedance",
    "impedance_from_gains",
    "rollout",
]


class Gains(NamedTuple):
    """The tuned impedance gains (a pytree of scalars).

    Attributes
    ----------
    stiffness : Cartesian stiffness ``K_x`` [N/m].
    damping : Cartesian damping ``D_x`` [N·s/m].
    posture_stiffness : yaw posture stiffness ``K_p`` [N·m/rad].
    posture_damping : joint damping ``D_p`` [N·m·s/rad].
    """

    stiffness: jax.Array
    damping: jax.Array
    posture_stiffness: jax.Array
    posture_damping: jax.Array


def gains_from_impedance(gains: ImpedanceGains) -> Gains:
    """The revolute-joint gains of the simulator's :class:`ImpedanceGains` (float64 scalars)."""
    if not isinstance(gains, ImpedanceGains):
        raise InvalidInputError(f"gains must be ImpedanceGains, got {type(gains).__name__}")
    return Gains(
        *(
            jnp.asarray(getattr(gains, f), dtype=jnp.float64)
            for f in ("stiffness", "damping", "posture_stiffness", "posture_damping")
        )
    )


def impedance_from_gains(gains: Gains, base: ImpedanceGains | None = None) -> ImpedanceGains:
    """The simulator's :class:`ImpedanceGains` with the revolute gains of ``gains`` (the stroke
    gains from ``base``, default the simulator's defaults)."""
    import dataclasses

    return dataclasses.replace(
        base or ImpedanceGains(), **{k: float(v) for k, v in gains._asdict().items()}
    )


class Scenario(NamedTuple):
    """One approach (a pytree; a batch stacks every field along a leading axis).

    Attributes
    ----------
    q0 : (3,) array — joints at rest at the start [rad].
    direction : (3,) array — unit approach direction.
    speed : () array — cruise speed of the set point [m/s].
    accel : () array — its acceleration [m/s²].
    wall : WallPatch — the wall ahead.
    """

    q0: jax.Array
    direction: jax.Array
    speed: jax.Array
    accel: jax.Array
    wall: WallPatch


@dataclass(frozen=True)
class RolloutConfig:
    """Static settings of a rollout (hashable; changing them recompiles).

    Parameters
    ----------
    n_ticks : int
        Control ticks simulated.
    timestep : float
        Physics step [s] (the MJCF's; :attr:`ArmModel.timestep` is used only by
        :func:`~tactile_opt.control.dynamics.simulate_free`).
    substeps : int
        Physics steps per control tick (the prober's 4 ms / 2 ms).
    velocity_filter : float
        Time constant of the joint-speed filter [s] (the prober's 8 ms).
    encoder_noise : float
        Standard deviation of the encoder error [rad] (quantisation: resolution/√12).
    detector : ContactDetector
        Thresholds of the encoder-only detector.
    force_width, speed_width : float
        Widths of the detector's sigmoids [N], [m/s].
    streak_width : float
        Width of the streak sigmoid [ticks].
    contact : ContactModel
    """

    n_ticks: int = 60
    timestep: float = 0.002  # [s]
    substeps: int = 2
    velocity_filter: float = 0.008  # [s]
    encoder_noise: float = EncoderModel().resolution / math.sqrt(12.0)  # [rad]
    detector: ContactDetector = field(default_factory=ContactDetector)
    force_width: float = 0.05  # [N]
    speed_width: float = 0.002  # [m/s]
    streak_width: float = 0.15  # [ticks]
    contact: ContactModel = field(default_factory=ContactModel)

    def __post_init__(self) -> None:
        if not isinstance(self.n_ticks, int) or self.n_ticks < 1:
            raise InvalidInputError(f"n_ticks must be a positive int, got {self.n_ticks!r}")
        if not isinstance(self.substeps, int) or self.substeps < 1:
            raise InvalidInputError(f"substeps must be a positive int, got {self.substeps!r}")
        for name in ("timestep", "velocity_filter", "force_width", "speed_width", "streak_width"):
            if not float(getattr(self, name)) > 0:
                raise InvalidInputError(f"RolloutConfig {name} must be > 0")
        if not float(self.encoder_noise) >= 0:
            raise InvalidInputError("RolloutConfig encoder_noise must be >= 0")

    @property
    def control_period(self) -> float:
        """Control period [s]."""
        return self.substeps * self.timestep

    @property
    def hold_ticks(self) -> int:
        """Ticks the stall must last (as in the prober: ``ceil(hold / period)``)."""
        return max(1, math.ceil(self.detector.hold / self.control_period - 1e-9))


class Trajectory(NamedTuple):
    """Per-tick record of a rollout (leading axis: ``n_ticks``).

    Attributes
    ----------
    t : (T,) — time after the tick [s].
    x : (T, 3) — true tip centre [m].
    x_hat : (T, 3) — encoder-only tip centre [m].
    gap : (T,) — true gap to the tip-centre surface [m].
    gap_hat : (T,) — gap of the encoder-only estimate [m].
    force : (T,) — largest normal contact force within the tick [N].
    hazard : (T,) — surrogate probability of declaring the touch at this tick.
    f_command : (T, 3) — commanded tip force [N].
    """

    t: jax.Array
    x: jax.Array
    x_hat: jax.Array
    gap: jax.Array
    gap_hat: jax.Array
    force: jax.Array
    hazard: jax.Array
    f_command: jax.Array


def _safe_norm(v: jax.Array, eps: float) -> jax.Array:
    return jnp.sqrt(v @ v + eps * eps)


def _set_point(t: jax.Array, speed: jax.Array, accel: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Arc length and speed of an endless trapezoidal profile at ``t``."""
    t_ramp = speed / accel
    ramping = t < t_ramp
    s = jnp.where(ramping, 0.5 * accel * t * t, speed * t - 0.5 * speed * t_ramp)
    v = jnp.where(ramping, accel * t, speed)
    return s, v


def _yaw_torque(model: ArmModel, q_hat: jax.Array, x_d: jax.Array, kp: jax.Array) -> jax.Array:
    """The prober's weak yaw posture torque ``K_p e_yaw``."""
    p_b = model.rotation.T @ (x_d - model.shoulder)
    rho2 = p_b[0] ** 2 + p_b[1] ** 2
    ok = rho2 > 1e-8
    px, py = jnp.where(ok, p_b[0], 1.0), jnp.where(ok, p_b[1], 0.0)
    l1, l2 = model.lengths[0], model.lengths[1]
    back = l1 * jnp.sin(q_hat[1]) + l2 * jnp.sin(q_hat[1] + q_hat[2]) < 0
    err = jnp.arctan2(py, px) - q_hat[0] + jnp.where(back, jnp.pi, 0.0)
    err = jnp.arctan2(jnp.sin(err), jnp.cos(err))
    return jnp.where(ok, kp * err, 0.0)


def _physics(
    model: ArmModel,
    wall: WallPatch,
    config: RolloutConfig,
    q: jax.Array,
    qd: jax.Array,
    tau: jax.Array,
    fmax: jax.Array,
) -> tuple[jax.Array, jax.Array, jax.Array]:
    """One semi-implicit physics step of ``config.timestep`` under the torques ``tau``; the
    contact's stiffness and damping enter the step's matrix. Returns ``(q, qd, max F_n)``."""
    h, cm = config.timestep, config.contact
    jac = tip_jacobian(model, q)
    x = tip_position(model, q)
    f_c, fn, k_c, c_c = contact_force(wall, x, jac @ qd, cm)
    m = mass_matrix(model, q) + h * jnp.diag(model.damping) + jac.T @ (h * c_c + h * h * k_c) @ jac
    force = tau + jac.T @ f_c - bias_forces(model, q, qd) - model.damping * qd
    qd_new = qd + h * solve3(m, force)
    return q + h * qd_new, qd_new, jnp.maximum(fmax, fn)


def _detector_hazard(
    config: RolloutConfig,
    f: jax.Array,
    d: jax.Array,
    xdot_hat: jax.Array,
    v: jax.Array,
    streak: jax.Array,
) -> tuple[jax.Array, jax.Array]:
    """The detector's test, smoothed: the new streak and the hazard of declaring the touch
    (:meth:`~tactile_opt.sim.contact.ContactDetector.stalled` with sigmoids)."""
    det = config.detector
    f_along = f @ d
    f_across = _safe_norm(f - f_along * d, 1e-6)
    progress = d @ xdot_hat
    pushing = jax.nn.sigmoid((f_along - det.force_threshold) / config.force_width)
    stalled = jax.nn.sigmoid((det.stall_fraction * v - progress) / config.speed_width)
    stalled = jnp.where(v < det.min_speed, 1.0, stalled)
    sideways = jax.nn.sigmoid((f_across - det.force_threshold) / config.force_width)
    s_k = 1.0 - (1.0 - pushing * stalled) * (1.0 - sideways)
    streak = (streak + 1.0) * s_k
    return streak, jax.nn.sigmoid((streak - config.hold_ticks + 0.5) / config.streak_width)


def rollout(
    model: ArmModel,
    gains: Gains,
    scenario: Scenario,
    key: jax.Array,
    *,
    config: RolloutConfig,
) -> Trajectory:
    """Simulate one approach of ``config.n_ticks`` control ticks.

    Pure and ``jax.jit``-able with ``config`` static (``functools.partial`` or
    ``static_argnames``); differentiable in ``gains`` and ``scenario``.

    Parameters
    ----------
    model : ArmModel
    gains : Gains
    scenario : Scenario
        One (un-batched) approach; ``jax.vmap`` for a batch.
    key : jax.Array
        PRNG key of the encoder noise.
    config : RolloutConfig

    Returns
    -------
    Trajectory
    """
    dt = config.control_period
    alpha = filter_gain(dt, config.velocity_filter)
    d = scenario.direction
    wall = scenario.wall
    x0 = tip_position(model, scenario.q0)

    def tick(carry, inputs):
        q, qd, q_hat, qd_hat, streak = carry
        k, noise = inputs
        t = k * dt
        x = tip_position(model, q_hat)
        jac = tip_jacobian(model, q_hat)
        s, v = _set_point(t, scenario.speed, scenario.accel)
        # the law and the torques of the prober (sim.impedance), with its weak yaw posture
        f = impedance_force(x, jac @ qd_hat, x0 + s * d, v * d, gains)
        tau = joint_torque(jac, f, gravity_torque(model, q_hat)) - gains.posture_damping * qd_hat
        tau = tau.at[0].add(_yaw_torque(model, q_hat, x0 + s * d, gains.posture_stiffness))
        fmax = jnp.zeros(())
        for _ in range(config.substeps):  # a few steps: unrolled (compiles faster than a scan)
            q, qd, fmax = _physics(model, wall, config, q, qd, tau, fmax)
        q_hat_new = q + noise
        qd_hat = filter_velocity(qd_hat, q_hat_new, q_hat, alpha, dt)
        streak, hazard = _detector_hazard(config, f, d, jac @ qd_hat, v, streak)
        x_true = tip_position(model, q)
        x_hat = tip_position(model, q_hat_new)
        cm = config.contact
        out = (
            t + dt,
            x_true,
            x_hat,
            wall_gap(wall, x_true, cm.tip_radius),
            wall_gap(wall, x_hat, cm.tip_radius),
            fmax,
            hazard,
            f,
        )
        return (q, qd, q_hat_new, qd_hat, streak), out

    noise = config.encoder_noise * jax.random.normal(key, (config.n_ticks + 1, 3))
    q0 = scenario.q0
    carry0 = (q0, jnp.zeros(3), q0 + noise[0], jnp.zeros(3), jnp.zeros(()))
    ticks = jnp.arange(config.n_ticks, dtype=q0.dtype)
    _, out = jax.lax.scan(jax.checkpoint(tick), carry0, (ticks, noise[1:]))
    return Trajectory(*out)
