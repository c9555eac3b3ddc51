"""Cartesian impedance control of the arm tip along lines and arcs (numpy only).

The revolute joints get

.. math:: τ = J^T \\left(K_x (x_d - x) + D_x (v_d - J \\dot q)\\right)
          + K_p (q^*(x_d) - q) - D_p \\dot q + τ_g(q),

a spring-damper on the tip error plus gravity compensation; the weak posture term (``K_p``,
tip stiffness about ``K_p / L²`` ≈ 1 % of ``K_x``) only steers the yaw where ``J`` loses rank
(tip on the yaw axis). The prismatic link of the 4-DOF arm is a stiff joint PD that keeps the
shoulder ``reach_offset`` behind the target along the stroke axis. ``f = K_x (x_d - x) + D_x
(v_d - \\dot x)`` is the *commanded* tip force: in steady free motion it is near zero, against a
wall it balances the contact force — the residual the encoder-only detector watches.

Paths are parameterised by arc length and followed with a trapezoidal speed profile. The law
itself and the tick it runs in are written once, in :mod:`tactile_opt.sim.impedance`, for this
loop and the JAX rollout alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray, as_positive, as_unit_vector3, as_vector3
from tactile_opt.errors import DegenerateError, InvalidInputError
from tactile_opt.sim.impedance import impedance_force

__all__ = [
    "ArcPath",
    "ImpedanceGains",
    "LinePath",
    "SpeedProfile",
    "impedance_force",
]


@dataclass(frozen=True)
class ImpedanceGains:
    """Gains of the controller.

    Parameters
    ----------
    stiffness : float
        Cartesian stiffness ``K_x`` [N/m].
    damping : float
        Cartesian damping ``D_x`` [N·s/m].
    posture_stiffness : float
        Joint-space posture stiffness ``K_p`` [N·m/rad].
    posture_damping : float
        Joint damping ``D_p`` [N·m·s/rad].
    stroke_stiffness : float
        Prismatic PD stiffness [N/m].
    stroke_damping : float
        Prismatic PD damping [N·s/m].
    axis_yaw_stiffness, axis_yaw_damping : float
        Extra yaw stiffness [N·m/rad] and damping [N·m·s/rad] towards the planned yaw when the
        tip is near the yaw axis, fading linearly to 0 at ``axis_radius``: there ``J`` loses
        the yaw direction, so the yaw is held in joint space (the Cartesian spring cannot turn
        it), stiffly enough to follow a fast turn of the plan; the equivalent tip stiffness
        ``K / ρ²`` matters only near the axis, where no wall is.
    axis_radius : float
        Distance from the yaw axis within which the extra yaw gains act [m].
    """

    stiffness: float = 300.0  # [N/m]
    damping: float = 15.0  # [N·s/m]
    posture_stiffness: float = 0.3  # [N·m/rad]
    posture_damping: float = 0.05  # [N·m·s/rad]
    stroke_stiffness: float = 3000.0  # [N/m]
    stroke_damping: float = 150.0  # [N·s/m]
    axis_yaw_stiffness: float = 3.0  # [N·m/rad]
    axis_yaw_damping: float = 0.3  # [N·m·s/rad]
    axis_radius: float = 0.03  # [m]

    def __post_init__(self) -> None:
        for name in (
            "stiffness", "damping", "posture_stiffness", "posture_damping",
            "stroke_stiffness", "stroke_damping", "axis_yaw_stiffness", "axis_yaw_damping",
            "axis_radius",
        ):  # fmt: skip
            v = float(getattr(self, name))
            if not math.isfinite(v) or v < 0 or (name in ("stiffness", "damping") and v == 0):
                raise InvalidInputError(
                    f"ImpedanceGains {name} must be finite and "
                    f"{'> 0' if name in ('stiffness', 'damping') else '>= 0'}, got {v}"
                )
            object.__setattr__(self, name, v)


@dataclass(frozen=True)
class SpeedProfile:
    """Trapezoidal speed profile over a path of ``length`` [m].

    Parameters
    ----------
    length : float
        Path length [m] (>= 0).
    speed : float
        Cruise speed [m/s].
    accel : float
        Acceleration and deceleration [m/s²].
    """

    length: float  # [m]
    speed: float  # [m/s]
    accel: float  # [m/s²]

    def __post_init__(self) -> None:
        length = float(self.length)
        if not math.isfinite(length) or length < 0:
            raise InvalidInputError(f"SpeedProfile length must be finite and >= 0, got {length}")
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "speed", as_positive(self.speed, "speed"))
        object.__setattr__(self, "accel", as_positive(self.accel, "accel"))

    @property
    def _ramp(self) -> tuple[float, float]:
        """Ramp time [s] and peak speed [m/s]."""
        v = min(self.speed, math.sqrt(self.accel * self.length))
        return v / self.accel, v

    @property
    def duration(self) -> float:
        """Total time [s]."""
        t_ramp, v = self._ramp
        if v == 0.0:
            return 0.0
        return 2 * t_ramp + (self.length - v * t_ramp) / v

    def at(self, t: float) -> tuple[float, float]:
        """Arc length [m] and speed [m/s] at time ``t`` [s] (clamped to the ends)."""
        t_ramp, v = self._ramp
        total = self.duration
        if t <= 0.0 or v == 0.0:
            return 0.0, 0.0
        if t >= total:
            return self.length, 0.0
        if t < t_ramp:
            return 0.5 * self.accel * t * t, self.accel * t
        if t > total - t_ramp:
            r = total - t
            return self.length - 0.5 * self.accel * r * r, self.accel * r
        return 0.5 * v * t_ramp + v * (t - t_ramp), v


@dataclass(frozen=True, eq=False)
class LinePath:
    """The segment ``start + s·direction``, ``s ∈ [0, length]`` [m]."""

    start: FloatArray  # (3,) [m]
    direction: FloatArray  # (3,) unit
    length: float  # [m]

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", as_vector3(self.start, "LinePath start"))
        object.__setattr__(
            self, "direction", as_unit_vector3(self.direction, "LinePath direction")
        )
        length = float(self.length)
        if not math.isfinite(length) or length < 0:
            raise InvalidInputError(f"LinePath length must be finite and >= 0, got {length}")
        object.__setattr__(self, "length", length)

    def point(self, s: float) -> FloatArray:
        """Position at arc length ``s`` [m]."""
        return self.start + s * self.direction

    def tangent(self, s: float) -> FloatArray:
        """Unit tangent at ``s``."""
        return self.direction

    def polyline(self, step: float = 0.005) -> FloatArray:
        """Points along the path, at most ``step`` apart, shape (K, 3) [m]."""
        n = max(1, math.ceil(self.length / step))
        return self.start + np.linspace(0.0, self.length, n + 1)[:, None] * self.direction


@dataclass(frozen=True, eq=False)
class ArcPath:
    """A right-handed arc of ``angle`` [rad] of ``start`` about the line (``center``, ``axis``).

    Raises
    ------
    DegenerateError
        If ``start`` lies on the axis.
    """

    start: FloatArray  # (3,) [m]
    center: FloatArray  # (3,) [m]
    axis: FloatArray  # (3,) unit
    angle: float  # [rad]

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", as_vector3(self.start, "ArcPath start"))
        object.__setattr__(self, "center", as_vector3(self.center, "ArcPath center"))
        object.__setattr__(self, "axis", as_unit_vector3(self.axis, "ArcPath axis"))
        angle = float(self.angle)
        if not math.isfinite(angle) or angle < 0:
            raise InvalidInputError(f"ArcPath angle must be finite and >= 0, got {angle}")
        object.__setattr__(self, "angle", angle)
        q = self.start - self.center
        h = float(q @ self.axis)
        radial = q - h * self.axis
        rho = float(np.linalg.norm(radial))
        if rho < 1e-9:
            raise DegenerateError("the tip lies on the arc's rotation axis: the arc has no radius")
        object.__setattr__(self, "_foot", self.center + h * self.axis)
        object.__setattr__(self, "_e1", radial / rho)
        object.__setattr__(self, "_e2", np.cross(self.axis, radial / rho))
        object.__setattr__(self, "radius", rho)

    @property
    def length(self) -> float:
        """Arc length [m]."""
        return self.angle * self.radius  # type: ignore[attr-defined]

    def point(self, s: float) -> FloatArray:
        """Position at arc length ``s`` [m]."""
        th = s / self.radius  # type: ignore[attr-defined]
        return self._foot + self.radius * (  # type: ignore[attr-defined]
            math.cos(th) * self._e1 + math.sin(th) * self._e2  # type: ignore[attr-defined]
        )

    def tangent(self, s: float) -> FloatArray:
        """Unit tangent at ``s``."""
        th = s / self.radius  # type: ignore[attr-defined]
        return -math.sin(th) * self._e1 + math.cos(th) * self._e2  # type: ignore[attr-defined]

    def polyline(self, step: float = 0.005) -> FloatArray:
        """Points along the arc, at most ``step`` apart (chord), shape (K, 3) [m]."""
        n = max(1, math.ceil(self.length / step))
        return np.array([self.point(s) for s in np.linspace(0.0, self.length, n + 1)])

