"""Offset surfaces of primitives (numpy only).

Used to model a probe tip of finite radius: the tip *centre* touches the wall exactly when it
reaches the wall's offset by the tip radius, so casting the tip centre against the free space
eroded by the radius gives exact tip-centre contacts. Each value type owns its offset rule
(:meth:`~tactile_opt.geometry.Primitive.offset`); this function validates and reports.
"""

from __future__ import annotations

import numpy as np

from tactile_opt.errors import DegenerateError, InvalidInputError
from tactile_opt.geometry.primitive import Primitive

__all__ = ["offset_primitive"]


def offset_primitive(primitive: Primitive, delta: float) -> Primitive:
    """The primitive whose solid is grown by ``delta`` [m] (shrunk when ``delta < 0``).

    Exact for planes, spheres, cylinders, tori and for the nappe of a cone away from its apex
    (the apex moves by ``delta / sin α`` along the axis); for an elliptic cylinder the offset
    curve of an ellipse is not an ellipse, and both semi-axes are grown by ``delta`` (error of
    order ``delta · e²``; the probe's tip radius is a few millimetres).

    Raises
    ------
    InvalidInputError
        ``delta`` is not finite, or ``primitive`` is not a :class:`Primitive`.
    DegenerateError
        If shrinking would make a radius non-positive.
    """
    delta = float(delta)
    if not np.isfinite(delta):
        raise InvalidInputError(f"offset must be finite, got {delta}")
    if not isinstance(primitive, Primitive):
        raise InvalidInputError(f"no offset rule for {type(primitive).__name__}")
    try:
        return primitive.offset(delta)
    except InvalidInputError as exc:
        raise DegenerateError(f"cannot offset {primitive.kind} by {delta} m: {exc}") from exc
