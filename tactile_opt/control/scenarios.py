"""Batches of approach scenarios: start poses, directions, wall angles, speeds, irregular patches.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from tactile_opt.control._jax import enable_x64
from tactile_opt.control.rollout import Scenario
from tactile_opt.control.wall_contact import WallPatch
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.sim.arm import ArmKinematics

__all__ = ["sample_scenarios", "stack_scenarios"]


def stack_scenarios(scenarios: list[Scenario]) -> Scenario:
    """Stack un-batched scenarios along a new leading axis."""
    if not scenarios:
        raise InvalidInputError("stack_scenarios needs at least one scenario")
    return jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *scenarios)


def sample_scenarios(
    arm: ArmKinematics,
    n: int,
    *,
    rng: np.random.Generator,
    gap: tuple[float, float] = (0.0015, 0.004),
    wall_angle: tuple[float, float] = (0.0, math.radians(60.0)),
    speed: tuple[float, float] = (0.025, 0.04),
    accel: float = 0.3,
    bump_amplitude: float = 1.5e-4,
    n_bumps: int = 3,
    tip_radius: float = 0.005,
) -> Scenario:
    """``n`` random approaches of the revolute arm of ``arm`` (its prismatic link locked).

    Each starts at rest from a pose with the tip at least 8 cm off the yaw axis, moves along a
    random direction (mostly across the yaw axis, as in the junction benchmark) and meets a wall
    whose tip-centre surface the straight path crosses after ``gap`` [m]; the wall's normal is
    ``wall_angle`` [rad] off the reversed direction and carries ``n_bumps`` sinusoidal bumps of
    amplitude up to ``bump_amplitude`` [m] and wavelengths 1-5 cm.

    Returns
    -------
    Scenario
        Every field with a leading axis of length ``n``.
    """
    enable_x64()
    if not isinstance(n, int) or n < 1:
        raise InvalidInputError(f"n must be a positive int, got {n!r}")
    if not isinstance(rng, np.random.Generator):
        raise InvalidInputError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if not 0 < gap[0] <= gap[1]:
        raise InvalidInputError(f"gap must be 0 < low <= high, got {gap}")
    off = 1 if arm.prismatic else 0
    out = []
    while len(out) < n:
        q = np.array([rng.uniform(-math.pi, math.pi), rng.uniform(0.4, 1.2),
                      rng.uniform(0.5, 1.8)])  # fmt: skip
        qq = np.concatenate([np.zeros(off), q])
        x0 = arm.forward(qq)
        radial = x0 - arm.shoulder
        radial = radial - (radial @ arm.yaw_axis) * arm.yaw_axis
        if np.linalg.norm(radial) < 0.08:
            continue
        d = rng.normal(size=3)
        d -= 0.7 * (d @ arm.yaw_axis) * arm.yaw_axis
        d /= np.linalg.norm(d)
        g0 = rng.uniform(*gap)
        theta = rng.uniform(*wall_angle)
        u, v = orthonormal_frame(d)
        phi = rng.uniform(0, 2 * math.pi)
        axis_perp = math.cos(phi) * u + math.sin(phi) * v
        normal = -math.cos(theta) * d + math.sin(theta) * axis_perp
        amps = rng.uniform(0.0, bump_amplitude, n_bumps)
        if np.sum(amps) > 0.5 * g0 * math.cos(theta):  # keep the start free
            amps *= 0.5 * g0 * math.cos(theta) / np.sum(amps)
        nu, nv = orthonormal_frame(normal)
        ang = rng.uniform(0, 2 * math.pi, n_bumps)
        k = (2 * math.pi / rng.uniform(0.01, 0.05, n_bumps))[:, None] * (
            np.cos(ang)[:, None] * nu + np.sin(ang)[:, None] * nv
        )
        phase = rng.uniform(0, 2 * math.pi, n_bumps)
        # the bump at the nominal hit shifts the plane so that the path still meets the
        # bumpy surface near ``gap``
        hit = x0 + g0 * d
        point = hit - tip_radius * normal - float(np.sum(amps * np.sin(k @ hit + phase))) * normal
        wall = WallPatch(*(jnp.asarray(a) for a in (point, normal, amps, k, phase)))
        v = jnp.asarray(rng.uniform(*speed))
        out.append(Scenario(jnp.asarray(q), jnp.asarray(d), v, jnp.asarray(float(accel)), wall))
    return stack_scenarios(out)
