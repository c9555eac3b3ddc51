"""A smooth contact model of the ball tip on an irregular wall patch (JAX).

The wall is a plane through ``point`` with unit normal ``normal`` (pointing into the free
space) carrying a sum of sinusoidal bumps. The gap of the tip *centre* to the tip-centre
surface is

.. math:: g(x) = n \\cdot (x - p) - r - \\sum_i a_i \\sin(k_i \\cdot x + φ_i),

negative when the ball penetrates. The normal force is a softplus-smoothed penalty with a
penetration-gated damper, the tangential force a smoothed Coulomb friction:

.. math::
    F_n = k\\,ε\\,\\mathrm{softplus}(-g/ε) - c\\,\\dot g\\,σ(-g/ε), \\qquad
    F_t = -μ F_n \\frac{v_t}{\\sqrt{|v_t|^2 + v_ε^2}} .

Both are taken semi-implicitly in :func:`~tactile_opt.control.rollout.rollout` (their
stiffness and damping enter the step's matrix like MuJoCo's joint damping), so the stiff
contact stays stable at the 2 ms physics step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp

from tactile_opt.errors import InvalidInputError

__all__ = ["ContactModel", "WallPatch", "contact_force", "wall_gap"]


class WallPatch(NamedTuple):
    """An irregular wall patch (a pytree; batch it by stacking).

    Attributes
    ----------
    point : (3,) array — a point of the mean plane [m].
    normal : (3,) array — unit normal of the mean plane, into the free space.
    amplitude : (K,) array — bump amplitudes [m].
    wavevector : (K, 3) array — bump wave vectors, perpendicular to ``normal`` [rad/m].
    phase : (K,) array — bump phases [rad].
    """

    point: jax.Array
    normal: jax.Array
    amplitude: jax.Array
    wavevector: jax.Array
    phase: jax.Array


@dataclass(frozen=True)
class ContactModel:
    """Parameters of the smooth contact (static: hashable, not differentiated).

    Parameters
    ----------
    stiffness : float
        Penalty stiffness ``k`` [N/m] (MuJoCo's default contact at solref 5 ms settles about
        0.02-0.05 mm deep at 0.5-1 N: of the order of 2·10⁴ N/m).
    damping : float
        Penalty damping ``c`` [N·s/m].
    friction : float
        Coulomb coefficient ``μ`` (the MJCF's 0.3).
    smoothing : float
        Softplus length ``ε`` [m].
    slip_speed : float
        Friction regularisation ``v_ε`` [m/s].
    tip_radius : float
        Ball radius ``r`` [m].
    """

    stiffness: float = 2.0e4  # [N/m]
    damping: float = 40.0  # [N·s/m]
    friction: float = 0.3
    smoothing: float = 2.0e-5  # [m]
    slip_speed: float = 0.005  # [m/s]
    tip_radius: float = 0.005  # [m]

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping", "smoothing", "slip_speed", "tip_radius"):
            v = float(getattr(self, name))
            if not v > 0:
                raise InvalidInputError(f"ContactModel {name} must be > 0, got {v}")
        if not float(self.friction) >= 0:
            raise InvalidInputError(f"ContactModel friction must be >= 0, got {self.friction}")


def wall_gap(wall: WallPatch, x: jax.Array, tip_radius: float) -> jax.Array:
    """Gap ``g(x)`` of the tip centre ``x`` (3,) to the tip-centre surface [m]; < 0 inside."""
    bumps = jnp.sum(wall.amplitude * jnp.sin(wall.wavevector @ x + wall.phase))
    return wall.normal @ (x - wall.point) - tip_radius - bumps


def _surface_normal(wall: WallPatch, x: jax.Array) -> jax.Array:
    grad = wall.normal - wall.wavevector.T @ (
        wall.amplitude * jnp.cos(wall.wavevector @ x + wall.phase)
    )
    return grad / jnp.sqrt(grad @ grad)


def contact_force(
    wall: WallPatch, x: jax.Array, xdot: jax.Array, contact: ContactModel
) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array]:
    """Contact force on the tip and its linearisation.

    Parameters
    ----------
    wall : WallPatch
    x, xdot : (3,) array
        Tip-centre position [m] and velocity [m/s].
    contact : ContactModel

    Returns
    -------
    force : (3,) array
        Normal plus friction force on the tip [N].
    normal_force : () array
        ``F_n`` [N] (≥ 0).
    stiffness, damping : (3, 3) array
        ``-∂F/∂x`` and ``-∂F/∂ẋ`` for the semi-implicit step (normal stiffness and damping,
        and the friction's tangential damping) [N/m, N·s/m].
    """
    eps = contact.smoothing
    g = wall_gap(wall, x, contact.tip_radius)
    n = _surface_normal(wall, x)
    gate = jax.nn.sigmoid(-g / eps)
    gdot = n @ xdot
    fn_raw = contact.stiffness * eps * jax.nn.softplus(-g / eps) - contact.damping * gdot * gate
    # F_n ≥ 0, smoothed over 10 µN (7 µN of it remain far from the wall)
    fn = 1e-5 * jax.nn.softplus(fn_raw / 1e-5)
    v_t = xdot - gdot * n
    slip = jnp.sqrt(v_t @ v_t + contact.slip_speed**2)
    f_t = -contact.friction * fn * v_t / slip
    nn = jnp.outer(n, n)
    tangential = jnp.eye(3) - nn
    k = contact.stiffness * gate * nn
    c = contact.damping * gate * nn + contact.friction * fn / slip * tangential
    return fn * n + f_t, fn, k, c
