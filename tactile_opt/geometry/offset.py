"""Offset surfaces of primitives (numpy only).

Used to model a probe tip of finite radius: the tip *centre* touches the wall exactly when it
reaches the wall's offset by the tip radius, so casting the tip centre against the free space
eroded by the radius gives exact tip-centre contacts.
"""

from __future__ import annotations

import numpy as np

from tactile_opt.errors import DegenerateError, InvalidInputError
from tactile_opt.geometry.cone import Cone
from tactile_opt.geometry.cylinder import Cylinder
from tactile_opt.geometry.elliptic_cylinder import EllipticCylinder
from tactile_opt.geometry.plane import Plane
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.geometry.sphere import Sphere
from tactile_opt.geometry.torus import Torus

__all__ = ["offset_primitive"]


def offset_primitive(primitive: Primitive, delta: float) -> Primitive:
    """The primitive whose solid is grown by ``delta`` [m] (shrunk when ``delta < 0``).

    Exact for planes, spheres, cylinders, tori and for the nappe of a cone away from its apex
    (the apex moves by ``delta / sin α`` along the axis); for an elliptic cylinder the offset
    curve of an ellipse is not an ellipse, and both semi-axes are grown by ``delta`` (error of
    order ``delta · e²``; the probe's tip radius is a few millimetres).

    Raises
    ------
    DegenerateError
        If shrinking would make a radius non-positive.
    """
    delta = float(delta)
    if not np.isfinite(delta):
        raise InvalidInputError(f"offset must be finite, got {delta}")
    try:
        if isinstance(primitive, Plane):
            return Plane(primitive.point + delta * primitive.normal, primitive.normal)
        if isinstance(primitive, Sphere):
            return Sphere(primitive.center, primitive.radius + delta)
        if isinstance(primitive, Cylinder):
            return Cylinder(primitive.point, primitive.axis, primitive.radius + delta)
        if isinstance(primitive, Cone):
            shift = delta / np.sin(primitive.half_angle)
            apex = primitive.apex - shift * primitive.axis
            return Cone(apex, primitive.axis, primitive.half_angle)
        if isinstance(primitive, Torus):
            return Torus(
                primitive.center,
                primitive.axis,
                primitive.major_radius,
                primitive.minor_radius + delta,
            )
        if isinstance(primitive, EllipticCylinder):
            return EllipticCylinder(
                primitive.point,
                primitive.axis,
                primitive.major_direction,
                primitive.semi_major + delta,
                primitive.semi_minor + delta,
            )
    except InvalidInputError as exc:
        raise DegenerateError(f"cannot offset {primitive.kind} by {delta} m: {exc}") from exc
    raise InvalidInputError(f"no offset rule for {type(primitive).__name__}")
