"""The built-in environments of the paper: the oil-well junction, the generic shape and the
laboratory tank (numpy only).

Dimensions are in metres. The choices not fixed by the paper are documented on each function;
``sims/*.toml`` holds the same definitions as TOML (regenerate with
``tactile-opt env export NAME``; a test checks they agree).
"""

from __future__ import annotations

import math

import numpy as np

from tactile_opt._validation import MAX_COORDINATE, Range, as_length
from tactile_opt.environments.environment import Environment, SurfaceSpec
from tactile_opt.environments.sections import AxialSection
from tactile_opt.environments.workspace import LINK_LENGTHS, Workspace
from tactile_opt.geometry import Cylinder, Plane, Sphere

__all__ = ["generic", "junction", "junction_length", "lab_tank"]

#: Divergence of the lateral bore from the main one [deg]: strictly between 0 and 90.
_DIVERGENCE = Range(0.0, 90.0, lo_open=True, hi_open=True)
#: Stroke of the prismatic link [m] (0: a fixed shoulder).
_STROKE = Range(0.0, MAX_COORDINATE)
#: Heights of a fixed shoulder along the axis [m].
_HEIGHT = Range(-MAX_COORDINATE, MAX_COORDINATE)


def junction_length(main_radius: float, lateral_radius: float, divergence: float) -> float:
    """Axial length [m] over which the lateral bore leaves the main bore.

    With the axes intersecting at ``divergence`` [rad], the lateral wall starts to leave the
    main bore where the axis offset reaches ``R - r`` and is fully separated at ``R + r``, so
    the junction is ``2 r / tan(divergence)`` long: 2.06 m for the paper's 23 cm and 18 cm bores
    at 5° (the paper: "approximately 203 cm long").
    """
    return 2.0 * lateral_radius / math.tan(divergence)


def _two_bores(
    name: str,
    *,
    main_diameter: float,
    lateral_diameter: float,
    divergence_deg: float,
    workspace: Workspace,
    start: tuple[float, float, float],
    description: str,
) -> Environment:
    big = as_length(main_diameter, f"{name} main_diameter") / 2.0
    small = as_length(lateral_diameter, f"{name} lateral_diameter") / 2.0
    alpha = math.radians(_DIVERGENCE.check(divergence_deg, f"{name} divergence_deg"))
    lateral_axis = np.array([math.sin(alpha), 0.0, -math.cos(alpha)])
    lateral = Cylinder([0.0, 0.0, 0.0], lateral_axis, small)
    surfaces = (
        SurfaceSpec("main_bore", Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], big)),
        # the lateral exists only below the kick-off point, where its axis meets the main one:
        # a section starting there, whose cut lies inside the main bore
        SurfaceSpec("lateral_bore", lateral, section=AxialSection.of(lateral, start=0.0)),
    )
    return Environment(
        name=name,
        surfaces=surfaces,
        free_space="main_bore | lateral_bore",
        workspace=workspace,
        start=start,
        description=description,
    )


def junction(
    *,
    main_diameter: float = 0.23,
    lateral_diameter: float = 0.18,
    divergence_deg: float = 5.0,
    stroke: float = 2.6,
) -> Environment:
    """The oil-well junction of the paper's simulations (field dimensions).

    Main bore 0.23 m and lateral bore 0.18 m in diameter, axes intersecting at 5° at the
    origin (the kick-off point); the main axis is ``z`` and the lateral leaves downwards
    towards ``+x``. The lateral emerges from the main bore 0.29 m below the kick-off and is
    fully separated 2.34 m below it: a junction 2.06 m long (the paper: about 203 cm).

    The robot is the 4-DOF field system: the 3-DOF arm (links 0.2032 m and 0.1524 m) on a
    prismatic link along the main axis, shoulder from ``z = 0`` down to ``z = -stroke``
    (default 2.6 m, covering the whole junction and 0.26 m past it). The tip starts on the
    axis 0.2 m below the shoulder's upper end.
    """
    ws = Workspace(
        shoulder=(0.0, 0.0, 0.0),
        link_lengths=LINK_LENGTHS,
        stroke_axis=(0.0, 0.0, -1.0),
        stroke=_STROKE.check(stroke, "junction stroke [m]"),
        yaw_axis=(0.0, 0.0, 1.0),
    )
    return _two_bores(
        "junction",
        main_diameter=main_diameter,
        lateral_diameter=lateral_diameter,
        divergence_deg=divergence_deg,
        workspace=ws,
        start=(0.0, 0.0, -0.2),
        description=(
            "Oil-well junction (field dimensions): main bore 0.23 m, lateral 0.18 m diameter, "
            "axes intersecting at 5 deg; junction 2.06 m long; 4-DOF arm with a 2.6 m stroke "
            "along the main bore."
        ),
    )


def lab_tank(
    *,
    main_diameter: float = 0.23,
    lateral_diameter: float = 0.18,
    divergence_deg: float = 20.0,
    shoulder_height: float = -0.1,
) -> Environment:
    """The laboratory junction of the hardware experiment (Table I).

    The paper's laboratory arm is the 3-DOF arm *without* the prismatic link, on a mounting
    ring fixed at one height, in a tank that is "a scaled version of an oil well junction";
    the tank's dimensions are not given. We keep the field bore diameters (0.23 m and 0.18 m:
    the arm's links were sized for them) and scale the junction's *length* instead, by a
    divergence of 20° instead of 5°: the junction is then 0.49 m long (0.07 m to 0.56 m below the
    kick-off) instead of 2.06 m, so that a fixed arm with a 0.356 m reach touches both bores.
    The shoulder sits on the main axis 0.1 m below the kick-off point; the tip starts 0.15 m
    below the shoulder.
    """
    shoulder_height = _HEIGHT.check(shoulder_height, "lab_tank shoulder_height [m]")
    ws = Workspace(
        shoulder=(0.0, 0.0, shoulder_height),
        link_lengths=LINK_LENGTHS,
        stroke=0.0,
        yaw_axis=(0.0, 0.0, 1.0),
    )
    return _two_bores(
        "lab_tank",
        main_diameter=main_diameter,
        lateral_diameter=lateral_diameter,
        divergence_deg=divergence_deg,
        workspace=ws,
        start=(0.0, 0.0, shoulder_height - 0.15),
        description=(
            "Laboratory tank: the field bores (0.23 m, 0.18 m) with a 20 deg divergence so the "
            "junction (0.49 m) fits the reach of the fixed 3-DOF arm (no prismatic link)."
        ),
    )


def generic(
    *, radius: float = 0.115, length: float = 0.35, shoulder_height: float = 0.15
) -> Environment:
    """The paper's generic shape: a sphere, a cylinder and a plane.

    A closed pipe of the main bore's radius (0.115 m, so sizes are comparable to the junction):
    the cylinder ``body`` along ``z`` ends below in the hemisphere ``cap`` (a sphere of the same
    radius centred on the axis: tangent to the cylinder, which needs constrained fitting) and
    above in the flat plate ``top`` at ``z = length`` (a sharp 90° edge with the cylinder).
    The fixed 3-DOF arm has its shoulder on the axis at ``z = shoulder_height`` (0.15 m): every
    wall point is within its reach (the farthest, the bottom of the cap, is 0.265 m away). The tip
    starts on the axis 0.1 m below the shoulder.
    """
    radius = as_length(radius, "generic radius")
    length = as_length(length, "generic length")
    shoulder_height = _HEIGHT.check(shoulder_height, "generic shoulder_height [m]")
    body = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], radius)
    surfaces = (
        # the cylinder starts at the sphere's equator, where the sphere takes over
        SurfaceSpec("body", body, section=AxialSection.of(body, start=0.0)),
        SurfaceSpec("cap", Sphere([0.0, 0.0, 0.0], radius)),
        SurfaceSpec("top", Plane([0.0, 0.0, length], [0.0, 0.0, 1.0])),
    )
    ws = Workspace(
        shoulder=(0.0, 0.0, shoulder_height), link_lengths=LINK_LENGTHS, yaw_axis=(0.0, 0.0, 1.0)
    )
    return Environment(
        name="generic",
        surfaces=surfaces,
        free_space="(body & top) | cap",
        workspace=ws,
        start=(0.0, 0.0, shoulder_height - 0.1),
        description=(
            "Generic shape: cylinder (r 0.115 m) closed by a tangent hemisphere below and a "
            "plane 0.35 m above the sphere centre (sharp edge); fixed 3-DOF arm on the axis."
        ),
    )
