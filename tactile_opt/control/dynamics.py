"""Rigid-body dynamics of the 3-DOF arm in JAX, built from the same numbers as the MJCF.

MJX (MuJoCo in JAX) is not used: its newest release (``mujoco-mjx`` 3.17) is tied to MuJoCo 3.x,
and the toolkit pins MuJoCo 4. The arm is small enough to write out. Bodies (as in
:func:`~tactile_opt.sim.mjcf.arm_mjcf`): the yaw housing (mass at the shoulder), the upper arm
(point mass ``m1`` at ``L1/2``), the forearm (``m2`` at ``L2/2``) and the tip (``m3`` at the tip
centre), each with the MJCF's small isotropic rotational inertia. With ``p_b(q)`` the body
positions, ``ω_b = J_ω,b(q) q̇`` their angular velocities and ``I_a`` the motor armature,

.. math::
    M(q) = \\sum_b m_b J_{v,b}^T J_{v,b} + i_b J_{ω,b}^T J_{ω,b} + \\operatorname{diag}(I_a),
    \\qquad
    c(q, \\dot q) = \\dot M \\dot q - \\frac{∂}{∂q} \\tfrac12 \\dot q^T M \\dot q
                   - \\sum_b m_b J_{v,b}^T g,

and one physics step is MuJoCo's ``implicitfast`` Euler step with joint damping ``D`` taken
implicitly:

.. math::
    \\dot q^+ = \\dot q + h (M + h D)^{-1} (τ - c - D \\dot q), \\qquad q^+ = q + h \\dot q^+ .

Joint limits are not modelled (the rollouts stay well inside them). All functions are pure and
``jax.jit``-able; :func:`simulate_free` is the numpy boundary.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from numpy.typing import ArrayLike

from tactile_opt.control._jax import enable_x64
from tactile_opt.errors import InvalidInputError
from tactile_opt.sim.arm import GRAVITY, ArmKinematics
from tactile_opt.sim.mjcf import ModelOptions

__all__ = [
    "ArmModel",
    "arm_model",
    "bias_forces",
    "body_positions",
    "gravity_torque",
    "mass_matrix",
    "physics_step",
    "simulate_free",
    "solve3",
    "tip_jacobian",
    "tip_position",
]

#: Isotropic rotational inertias of the MJCF bodies (yaw housing, upper, fore, tip) [kg·m²].
_BODY_INERTIA = (1e-5, 1e-6, 1e-6, 1e-7)
#: Mass of the yaw housing [kg] (MJCF ``yaw_link``).
_YAW_MASS = 0.01


class ArmModel(NamedTuple):
    """The arm's dynamic parameters as a pytree of JAX arrays.

    Attributes
    ----------
    shoulder : (3,) array — shoulder position [m].
    rotation : (3, 3) array — base frame, columns ``e_x, e_y, e_z = yaw axis``.
    lengths : (2,) array — ``(L1, L2)`` [m].
    masses : (4,) array — yaw housing, upper arm, forearm, tip [kg].
    inertias : (4,) array — isotropic rotational inertias of the same bodies [kg·m²].
    armature : (3,) array — reflected rotor inertia per joint [kg·m²].
    damping : (3,) array — joint viscous friction [N·m·s/rad].
    gravity : (3,) array — world gravity [m/s²].
    timestep : () array — physics step [s].
    """

    shoulder: jax.Array
    rotation: jax.Array
    lengths: jax.Array
    masses: jax.Array
    inertias: jax.Array
    armature: jax.Array
    damping: jax.Array
    gravity: jax.Array
    timestep: jax.Array


def arm_model(arm: ArmKinematics, options: ModelOptions | None = None) -> ArmModel:
    """The JAX model of the revolute part of ``arm`` with the physics of ``options``.

    A 4-DOF arm is modelled with its prismatic link locked at ``s = 0``.

    Parameters
    ----------
    arm : ArmKinematics
    options : ModelOptions, optional
        Timestep, armature and joint damping (defaults as in the simulator).
    """
    enable_x64()
    if not isinstance(arm, ArmKinematics):
        raise InvalidInputError(f"arm must be an ArmKinematics, got {type(arm).__name__}")
    opt = options or ModelOptions()
    m1, m2 = arm.link_masses
    return ArmModel(
        shoulder=jnp.asarray(arm.shoulder, dtype=jnp.float64),
        rotation=jnp.asarray(arm.base_rotation, dtype=jnp.float64),
        lengths=jnp.asarray(arm.link_lengths, dtype=jnp.float64),
        masses=jnp.asarray([_YAW_MASS, m1, m2, arm.tip_mass], dtype=jnp.float64),
        inertias=jnp.asarray(_BODY_INERTIA, dtype=jnp.float64),
        armature=jnp.full(3, opt.armature, dtype=jnp.float64),
        damping=jnp.full(3, opt.joint_damping, dtype=jnp.float64),
        gravity=jnp.asarray(GRAVITY, dtype=jnp.float64),
        timestep=jnp.asarray(opt.timestep, dtype=jnp.float64),
    )


def _point(model: ArmModel, q: jax.Array, a1: jax.Array, a2: jax.Array) -> jax.Array:
    """World position of the point ``a1`` along the upper arm then ``a2`` along the forearm."""
    c1, s1 = jnp.cos(q[0]), jnp.sin(q[0])
    a = a1 * jnp.sin(q[1]) + a2 * jnp.sin(q[1] + q[2])
    z = -(a1 * jnp.cos(q[1]) + a2 * jnp.cos(q[1] + q[2]))
    return model.shoulder + model.rotation @ jnp.stack([c1 * a, s1 * a, z])


def _point_jacobian(model: ArmModel, q: jax.Array, a1: jax.Array, a2: jax.Array) -> jax.Array:
    """``∂/∂q`` of :func:`_point`, (3, 3), in closed form (the same as
    :meth:`ArmKinematics.state`)."""
    c1, s1 = jnp.cos(q[0]), jnp.sin(q[0])
    s2, c2 = jnp.sin(q[1]), jnp.cos(q[1])
    s23, c23 = jnp.sin(q[1] + q[2]), jnp.cos(q[1] + q[2])
    a = a1 * s2 + a2 * s23
    da2 = a1 * c2 + a2 * c23
    da3 = a2 * c23
    zero = jnp.zeros_like(a)
    jac = jnp.stack(
        [
            jnp.stack([-s1 * a, c1 * da2, c1 * da3]),
            jnp.stack([c1 * a, s1 * da2, s1 * da3]),
            jnp.stack([zero, a, a2 * s23]),
        ]
    )
    return model.rotation @ jac


def _body_offsets(model: ArmModel) -> tuple[tuple[jax.Array, jax.Array], ...]:
    l1, l2 = model.lengths[0], model.lengths[1]
    zero = jnp.zeros_like(l1)
    return ((zero, zero), (0.5 * l1, zero), (l1, 0.5 * l2), (l1, l2))


def body_positions(model: ArmModel, q: jax.Array) -> jax.Array:
    """Centres of mass of the four bodies, (4, 3) [m], for joints ``q = (yaw, pitch, elbow)``."""
    return jnp.stack([_point(model, q, a1, a2) for a1, a2 in _body_offsets(model)])


def tip_position(model: ArmModel, q: jax.Array) -> jax.Array:
    """Tip-centre position, (3,) [m]."""
    return _point(model, q, model.lengths[0], model.lengths[1])


def tip_jacobian(model: ArmModel, q: jax.Array) -> jax.Array:
    """Tip Jacobian ``∂x/∂q``, (3, 3) [m/rad]."""
    return _point_jacobian(model, q, model.lengths[0], model.lengths[1])


def _angular_jacobians(model: ArmModel, q: jax.Array) -> jax.Array:
    """``J_ω`` of the four bodies, (4, 3, 3)."""
    c1, s1 = jnp.cos(q[0]), jnp.sin(q[0])
    a1 = model.rotation[:, 2]
    a2 = model.rotation @ jnp.stack([s1, -c1, jnp.zeros_like(c1)])  # -e_y turned by the yaw
    z = jnp.zeros(3)
    return jnp.stack(
        [
            jnp.column_stack([a1, z, z]),
            jnp.column_stack([a1, a2, z]),
            jnp.column_stack([a1, a2, a2]),
            jnp.column_stack([a1, a2, a2]),
        ]
    )


def mass_matrix(model: ArmModel, q: jax.Array) -> jax.Array:
    """Joint-space inertia ``M(q)`` including the armature, (3, 3) [kg·m²]."""
    jv = jnp.stack([_point_jacobian(model, q, a1, a2) for a1, a2 in _body_offsets(model)])
    jw = _angular_jacobians(model, q)
    m = jnp.einsum("b,bki,bkj->ij", model.masses, jv, jv)
    m = m + jnp.einsum("b,bki,bkj->ij", model.inertias, jw, jw)
    return m + jnp.diag(model.armature)


def gravity_torque(model: ArmModel, q: jax.Array) -> jax.Array:
    """Torque that holds the arm against gravity, ``-Σ m_b J_v,bᵀ g``, (3,) [N·m].

    The mass-weighted sum of the body Jacobians is the Jacobian of one point at
    ``L1 (m1/2 + m2 + m3)``, ``L2 (m2/2 + m3)`` (the yaw housing sits on the yaw axis).
    """
    _, m1, m2, m3 = model.masses[0], model.masses[1], model.masses[2], model.masses[3]
    l1, l2 = model.lengths[0], model.lengths[1]
    jac = _point_jacobian(model, q, l1 * (0.5 * m1 + m2 + m3), l2 * (0.5 * m2 + m3))
    return -(jac.T @ model.gravity)


def bias_forces(model: ArmModel, q: jax.Array, qd: jax.Array) -> jax.Array:
    """Coriolis, centrifugal and gravity forces ``c(q, q̇)``, (3,) [N·m] (MuJoCo's
    ``qfrc_bias``)."""
    dm = jax.jacfwd(mass_matrix, argnums=1)(model, q)  # (3, 3, 3): ∂M_ij/∂q_k
    mdot_qd = jnp.einsum("ijk,j,k->i", dm, qd, qd)
    dt_dq = 0.5 * jnp.einsum("jki,j,k->i", dm, qd, qd)
    return mdot_qd - dt_dq + gravity_torque(model, q)


def solve3(a: jax.Array, b: jax.Array) -> jax.Array:
    """``a⁻¹ b`` for a 3×3 ``a`` by the adjugate (cheaper to differentiate and compile than an
    LU solve; the matrices here are symmetric positive definite and well conditioned)."""
    c0 = jnp.cross(a[1], a[2])
    c1 = jnp.cross(a[2], a[0])
    c2 = jnp.cross(a[0], a[1])
    det = a[0] @ c0
    return jnp.stack([c0, c1, c2], axis=1) @ b / det


def physics_step(
    model: ArmModel, q: jax.Array, qd: jax.Array, tau: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """One ``implicitfast`` Euler step under joint torques ``tau`` (3,) [N·m]; returns
    ``(q⁺, q̇⁺)``."""
    h = model.timestep
    m = mass_matrix(model, q) + h * jnp.diag(model.damping)
    force = tau - bias_forces(model, q, qd) - model.damping * qd
    qd_new = qd + h * solve3(m, force)
    return q + h * qd_new, qd_new


def simulate_free(
    model: ArmModel, q0: ArrayLike, qd0: ArrayLike, torques: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Free motion (no contact) under a torque sequence.

    Parameters
    ----------
    model : ArmModel
    q0, qd0 : (3,) array_like
        Initial joint positions [rad] and speeds [rad/s].
    torques : (T, 3) array_like
        Joint torques held over each physics step [N·m].

    Returns
    -------
    q, qd : (T, 3) ndarray
        Joint positions and speeds after each step.
    """
    enable_x64()
    q0 = np.asarray(q0, dtype=float)
    qd0 = np.asarray(qd0, dtype=float)
    tau = np.asarray(torques, dtype=float)
    if q0.shape != (3,) or qd0.shape != (3,) or tau.ndim != 2 or tau.shape[1] != 3:
        raise InvalidInputError(
            f"simulate_free needs q0, qd0 of shape (3,) and torques (T, 3), got "
            f"{q0.shape}, {qd0.shape}, {tau.shape}"
        )
    q, qd = _simulate_free(model, jnp.asarray(q0), jnp.asarray(qd0), jnp.asarray(tau))
    return np.asarray(q), np.asarray(qd)


@jax.jit
def _simulate_free(
    model: ArmModel, q0: jax.Array, qd0: jax.Array, tau: jax.Array
) -> tuple[jax.Array, jax.Array]:
    def body(carry, t):
        q, qd = physics_step(model, carry[0], carry[1], t)
        return (q, qd), (q, qd)

    _, (q, qd) = jax.lax.scan(body, (q0, qd0), tau)
    return q, qd
