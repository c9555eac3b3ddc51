"""Finite sections of walls: a cylinder or cone between two planes, a torus over an angle range.

Cylinders, cones and tori are infinite (or closed) surfaces. A *section* keeps the part of the
primitive's solid between cut planes; the cuts are construction surfaces (they never bound the
free space when the sections are joined correctly, and the loader checks that they do not):

* :class:`AxialSection` — the solid of a cylinder, an elliptic cylinder or a cone between the
  planes ``h = start`` and ``h = end`` perpendicular to its axis, ``h = (x - origin)·axis`` [m]
  (``origin`` is the wall's ``point``, or the cone's ``apex``, when the section is made);
  either end may be open (``None``);
* :class:`AngularSection` — the solid of a torus between the half-planes through its axis at
  the angles ``start`` and ``end`` [rad] about it, measured right-handedly from
  ``reference`` (a unit vector perpendicular to the axis).

Both are stored in world coordinates, so eroding the primitive by a tip radius (which moves a
cone's apex) keeps the cuts where they are. The cuts are named ``<label>__start`` and
``<label>__end`` in the solid (and in the touches' labels, if a probe ever touches one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_unit_vector3, as_vector3
from tactile_opt.errors import ConfigError
from tactile_opt.geometry import Cone, Cylinder, EllipticCylinder, Plane, Primitive, Torus

__all__ = ["AngularSection", "AxialSection", "Section", "cap_label", "section_keys"]

#: Axis directions closer than this [rad] count as parallel (a section's axis and its wall's).
_PARALLEL = 1e-9
#: The kinds an axial section applies to.
_AXIAL = (Cylinder, EllipticCylinder, Cone)


def _axial_origin(primitive: Primitive) -> FloatArray:
    """Where ``h = 0`` on a wall's axis: its ``point``, or a cone's ``apex``."""
    if not isinstance(primitive, _AXIAL):
        raise ConfigError(
            f"axial sections are for cylinders, elliptic cylinders and cones, not a "
            f"{primitive.kind}"
        )
    return primitive.apex if isinstance(primitive, Cone) else primitive.point


def cap_label(label: str, end: str) -> str:
    """Label of a section's cut plane (``end`` is ``"start"`` or ``"end"``)."""
    return f"{label}__{end}"


def _optional(value: float | None, name: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ConfigError(f"section {name} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(f"section {name} must be finite, got {x}")
    return x


@dataclass(frozen=True)
class AxialSection:
    """The part of a cylinder or cone between two planes perpendicular to its axis.

    Parameters
    ----------
    origin : (3,) array_like
        Point on the axis where ``h = 0`` [m].
    axis : (3,) array_like
        The wall's axis (normalised); ``h`` grows along it.
    start, end : float or None
        Axial limits [m] (``None``: open on that side); ``start < end``.
    """

    origin: FloatArray  # (3,) [m]
    axis: FloatArray  # (3,) unit
    start: float | None = None  # [m]
    end: float | None = None  # [m]

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", as_vector3(self.origin, "section origin"))
        object.__setattr__(self, "axis", as_unit_vector3(self.axis, "section axis"))
        start, end = _optional(self.start, "start"), _optional(self.end, "end")
        if start is None and end is None:
            raise ConfigError("an axial section needs start, end or both")
        if start is not None and end is not None and not start < end:
            raise ConfigError(f"section start {start} must be < end {end}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)

    @classmethod
    def of(
        cls,
        primitive: Primitive,
        start: float | None = None,
        end: float | None = None,
        length: float | None = None,
    ) -> AxialSection:
        """The section of a cylinder or an elliptic cylinder (from its ``point``) or a cone
        (from its ``apex``); ``length`` alone means ``start = 0, end = length``, with
        ``start`` it means ``end = start + length``."""
        origin = _axial_origin(primitive)
        if length is not None:
            if end is not None:
                raise ConfigError("give end or length, not both")
            span = _optional(length, "length")
            if span is None or span <= 0:
                raise ConfigError(f"section length must be > 0, got {length}")
            start = 0.0 if start is None else start
            end = _optional(start, "start") + span  # type: ignore[operator]
        return cls(origin, primitive.axis, start, end)

    def check(self, primitive: Primitive) -> None:
        """Raise :class:`ConfigError` unless this section fits ``primitive``'s axis."""
        _axial_origin(primitive)
        if abs(float(self.axis @ primitive.axis)) < 1.0 - _PARALLEL:
            raise ConfigError("the section's axis is not the wall's axis")

    def caps(self) -> tuple[tuple[str, Plane], ...]:
        """The cut planes, ``(("start", plane), ("end", plane))`` for the closed ends."""
        out = []
        if self.start is not None:
            out.append(("start", Plane(self.origin + self.start * self.axis, -self.axis)))
        if self.end is not None:
            out.append(("end", Plane(self.origin + self.end * self.axis, self.axis)))
        return tuple(out)

    @property
    def joins_caps(self) -> str:
        """How the cut half-spaces combine: ``"intersection"``."""
        return "intersection"

    def keys(self, primitive: Primitive) -> dict[str, float]:
        """The TOML keys of this section relative to ``primitive``'s point or apex."""
        ref = _axial_origin(primitive)
        sign = float(np.sign(self.axis @ primitive.axis))
        shift = float((self.origin - ref) @ primitive.axis)
        lims = [None if v is None else sign * v + shift for v in (self.start, self.end)]
        if sign < 0:
            lims.reverse()
        return {k: v for k, v in zip(("start", "end"), lims, strict=True) if v is not None}


@dataclass(frozen=True)
class AngularSection:
    """The part of a torus between two half-planes through its axis.

    Parameters
    ----------
    center, axis : (3,) array_like
        The torus centre [m] and axis (normalised).
    reference : (3,) array_like
        Direction of angle 0, perpendicular to the axis (normalised).
    start, end : float
        Angle range [rad] about the axis, ``0 < end - start < 2π``.
    """

    center: FloatArray  # (3,) [m]
    axis: FloatArray  # (3,) unit
    reference: FloatArray  # (3,) unit, perpendicular to axis
    start: float  # [rad]
    end: float  # [rad]

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_vector3(self.center, "section center"))
        object.__setattr__(self, "axis", as_unit_vector3(self.axis, "section axis"))
        ref = as_unit_vector3(self.reference, "section reference")
        if abs(float(ref @ self.axis)) > 1e-9:
            raise ConfigError(
                f"section reference {ref.tolist()} must be perpendicular to the torus axis"
            )
        object.__setattr__(self, "reference", ref)
        start, end = _optional(self.start, "start angle"), _optional(self.end, "end angle")
        if start is None or end is None or not 0.0 < end - start < 2.0 * math.pi:
            raise ConfigError(
                f"angle range [{self.start}, {self.end}] must satisfy 0 < end - start < 2 pi"
            )
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)

    @classmethod
    def of(
        cls, primitive: Primitive, angle_range: ArrayLike, reference: ArrayLike
    ) -> AngularSection:
        """The section of a torus over ``angle_range = [start, end]`` [rad]."""
        if not isinstance(primitive, Torus):
            raise ConfigError(f"angle ranges are for tori, not a {primitive.kind}")
        lims = list(np.asarray(angle_range, dtype=float).ravel())
        if len(lims) != 2:
            raise ConfigError(f"angle_range must be [start, end], got {angle_range!r}")
        return cls(primitive.center, primitive.axis, reference, lims[0], lims[1])

    def check(self, primitive: Primitive) -> None:
        """Raise :class:`ConfigError` unless this section fits ``primitive``'s axis."""
        if not isinstance(primitive, Torus):
            raise ConfigError(f"angle ranges are for tori, not a {primitive.kind}")
        if abs(float(self.axis @ primitive.axis)) < 1.0 - _PARALLEL:
            raise ConfigError("the section's axis is not the torus axis")

    def direction(self, angle: float) -> FloatArray:
        """Unit vector from the centre at ``angle`` [rad] (right-handed about the axis)."""
        side = np.cross(self.axis, self.reference)
        return math.cos(angle) * self.reference + math.sin(angle) * side

    def caps(self) -> tuple[tuple[str, Plane], ...]:
        """The two cut planes through the axis, normals pointing out of the section."""
        out_start = -np.cross(self.axis, self.direction(self.start))
        out_end = np.cross(self.axis, self.direction(self.end))
        return (("start", Plane(self.center, out_start)), ("end", Plane(self.center, out_end)))

    @property
    def joins_caps(self) -> str:
        """``"intersection"`` for a range up to π (a convex wedge), ``"union"`` beyond."""
        return "intersection" if self.end - self.start <= math.pi else "union"

    def keys(self, primitive: Primitive) -> dict[str, object]:
        """The TOML keys of this section."""
        return {"angle_range": [self.start, self.end], "reference": self.reference.tolist()}


Section = AxialSection | AngularSection


def section_keys() -> frozenset[str]:
    """Every TOML key a section may use on a ``[[surface]]`` table."""
    return frozenset({"start", "end", "length", "angle_range", "reference"})
