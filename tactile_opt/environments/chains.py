"""Pipes as chains of sections: cylinder → cone → cylinder, cylinder → torus → cylinder, ...

A chain starts at a point of its axis with a direction and a bore radius; each piece starts where
the previous one ends, with its end direction and radius, so coaxiality (straight pieces and
tapers) and tangency (bends) are implied rather than written:

* :class:`Straight` — a cylinder section of the current radius, ``length`` [m] long;
* :class:`Taper` — a cone section from the current radius to ``end_radius`` over ``length``
  (a concentric reducer or expander);
* :class:`Bend` — a torus section of centreline radius ``bend_radius`` over ``angle`` [rad],
  turning towards ``toward`` (tangent to the pieces before and after).

Pieces join on shared planes; the cuts are construction surfaces, and the casting merges the
coincident crossings there (:mod:`tactile_opt.geometry._events`), so the joints are never
touched. The chain's ends may stay *open* (the first and last straight pieces then extend to
infinity: the pipe goes on beyond the arm's reach) or be cut.

>>> from tactile_opt.environments.chains import Bend, Straight, chain_surfaces
>>> specs = chain_surfaces([0, 0, 0.5], [0, 0, -1], 0.1,
...                        [Straight("leg", 0.5), Bend("bend", 0.3, 1.5708, [1, 0, 0]),
...                         Straight("out", 0.4)])
>>> [s.primitive.kind for s in specs]
['cylinder', 'torus', 'cylinder']
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_unit_vector3, as_vector3
from tactile_opt.environments.environment import IrregularWall, SurfaceSpec
from tactile_opt.environments.sections import AngularSection, AxialSection
from tactile_opt.errors import ConfigError
from tactile_opt.geometry import Cone, Cylinder, Torus

__all__ = ["Bend", "Piece", "Straight", "Taper", "chain_surfaces"]


def _positive(value: float | None, what: str) -> float:
    if value is None or isinstance(value, bool):
        raise ConfigError(f"{what} must be a number > 0, got {value!r}")
    x = float(value)
    if not (math.isfinite(x) and x > 0):
        raise ConfigError(f"{what} must be finite and > 0, got {value!r}")
    return x


@dataclass(frozen=True)
class Straight:
    """A cylinder section of the chain's current radius.

    ``length`` [m] may be ``None`` only for the last piece of a chain with an open end. A
    ``radius`` [m], if given, must equal the current one (a change of bore needs a taper).
    """

    label: str
    length: float | None = None  # [m]
    radius: float | None = None  # [m]
    wall: bool = True
    irregular: IrregularWall | None = None


@dataclass(frozen=True)
class Taper:
    """A cone section from the current radius to ``end_radius`` [m] over ``length`` [m]."""

    label: str
    length: float  # [m]
    end_radius: float  # [m]
    wall: bool = True
    irregular: IrregularWall | None = None


@dataclass(frozen=True)
class Bend:
    """A torus section: centreline radius ``bend_radius`` [m], ``angle`` [rad] in (0, π],
    turning towards ``toward`` (any vector not parallel to the current direction)."""

    label: str
    bend_radius: float  # [m]
    angle: float  # [rad]
    toward: FloatArray  # (3,)
    wall: bool = True
    irregular: IrregularWall | None = None


Piece = Straight | Taper | Bend


def _straight(
    p: Straight, at: FloatArray, d: FloatArray, r: float, open_start: bool, open_end: bool
) -> tuple[SurfaceSpec, FloatArray, FloatArray, float]:
    if p.radius is not None and not math.isclose(float(p.radius), r, rel_tol=1e-12):
        raise ConfigError(
            f"piece {p.label!r}: radius {p.radius} differs from the bore's {r:g} m before it; "
            "join different bores with a cone (a taper)"
        )
    if p.length is None and not open_end:
        raise ConfigError(f"piece {p.label!r}: a cylinder needs a length (or an open chain end)")
    length = None if p.length is None else _positive(p.length, f"piece {p.label!r} length")
    lims = (None if open_start else 0.0, None if open_end else length)
    section = None if lims == (None, None) else AxialSection(at, d, *lims)
    cyl = Cylinder(at, d, r)
    spec = SurfaceSpec(p.label, cyl, wall=p.wall, irregular=p.irregular, section=section)
    return spec, at + (length or 0.0) * d, d, r


def _taper(p: Taper, at: FloatArray, d: FloatArray, r: float) -> tuple:
    length = _positive(p.length, f"piece {p.label!r} length")
    r1 = _positive(p.end_radius, f"piece {p.label!r} end_radius")
    if math.isclose(r1, r, rel_tol=1e-9):
        raise ConfigError(
            f"piece {p.label!r}: end_radius equals the bore's {r:g} m; use a cylinder"
        )
    alpha = math.atan(abs(r - r1) / length)
    far = at + length * d
    if r1 < r:  # narrowing along d: the cone opens back towards the start
        apex, axis, h0, h1 = far + (r1 / math.tan(alpha)) * d, -d, r1, r
    else:
        apex, axis, h0, h1 = at - (r / math.tan(alpha)) * d, d, r, r1
    cone = Cone(apex, axis, alpha)
    section = AxialSection(apex, axis, h0 / math.tan(alpha), h1 / math.tan(alpha))
    spec = SurfaceSpec(p.label, cone, wall=p.wall, irregular=p.irregular, section=section)
    return spec, far, d, r1


def _bend(p: Bend, at: FloatArray, d: FloatArray, r: float) -> tuple:
    big = _positive(p.bend_radius, f"piece {p.label!r} bend_radius")
    if not big > r:
        raise ConfigError(
            f"piece {p.label!r}: bend_radius {big:g} m must exceed the bore radius {r:g} m"
        )
    angle = _positive(p.angle, f"piece {p.label!r} angle")
    if angle > math.pi:
        raise ConfigError(f"piece {p.label!r}: bend angle must be at most pi, got {angle}")
    t = as_vector3(p.toward, f"piece {p.label!r} toward")
    t = t - float(t @ d) * d
    if float(np.linalg.norm(t)) < 1e-9:
        raise ConfigError(f"piece {p.label!r}: toward must not be parallel to the pipe axis")
    t = t / np.linalg.norm(t)
    center = at + big * t
    axis = np.cross(d, t)
    torus = Torus(center, axis, big, r)
    section = AngularSection(center, axis, -t, 0.0, angle)
    spec = SurfaceSpec(p.label, torus, wall=p.wall, irregular=p.irregular, section=section)
    end = center + big * section.direction(angle)
    new_d = math.sin(angle) * t + math.cos(angle) * d
    return spec, end, new_d / np.linalg.norm(new_d), r


def chain_surfaces(
    start: ArrayLike,
    direction: ArrayLike,
    radius: float,
    pieces: Sequence[Piece],
    *,
    open_start: bool = True,
    open_end: bool = True,
) -> tuple[SurfaceSpec, ...]:
    """The sections of a chain of pipe pieces.

    Parameters
    ----------
    start : (3,) array_like
        Point of the axis where the chain begins [m].
    direction : (3,) array_like
        Axis direction at the start (normalised).
    radius : float
        Bore radius at the start [m].
    pieces : sequence of Straight, Taper, Bend
        The pieces in order along the chain.
    open_start, open_end : bool
        Whether the first / last piece (then a :class:`Straight`) extends to infinity.

    Returns
    -------
    tuple of SurfaceSpec
        One section per piece; the free space of the chain is their union.
    """
    at = as_vector3(start, "chain start")
    d = as_unit_vector3(direction, "chain direction")
    r = _positive(radius, "chain radius")
    if not pieces:
        raise ConfigError("a chain needs at least one piece")
    for name, flag, piece in (("start", open_start, pieces[0]), ("end", open_end, pieces[-1])):
        if flag and not isinstance(piece, Straight):
            raise ConfigError(
                f"an open chain {name} must be a cylinder, got {type(piece).__name__} "
                f"{piece.label!r}; add a straight piece or close the {name}"
            )
    specs = []
    last = len(pieces) - 1
    for i, p in enumerate(pieces):
        if isinstance(p, Straight):
            spec, at, d, r = _straight(p, at, d, r, open_start and i == 0, open_end and i == last)
        elif isinstance(p, Taper):
            spec, at, d, r = _taper(p, at, d, r)
        elif isinstance(p, Bend):
            spec, at, d, r = _bend(p, at, d, r)
        else:
            raise ConfigError(f"chain piece {i} must be a Straight, Taper or Bend, got {p!r}")
        specs.append(spec)
    return tuple(specs)
