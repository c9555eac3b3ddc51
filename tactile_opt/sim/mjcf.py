"""MJCF generation: the arm (motors, gears, joint limits) and a pool of wall tiles (pure Python).

The model is built once per arm; the wall tiles are a fixed pool of thin boxes in the world
body that the simulator moves onto the wall near each planned motion (``model.geom_pos`` and
``geom_quat``; unused tiles are parked far away on a sparse grid so that the broad phase never
pairs them). The mid-phase is disabled: it keeps a bounding-volume tree of each body's geoms
built at compile time, which would miss moved tiles (measured: no contact at all). Tiles on
1500 mocap bodies work too but step 20× slower (0.44 ms against 19 µs a step).
Only the probe tip collides with tiles (``contype``/``conaffinity`` bits); the
links never collide. The encoder sits on the motor side of a gear of ratio ``gear``; backlash is
a measurement effect modelled in :mod:`tactile_opt.sim.contact`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tactile_opt.errors import InvalidInputError
from tactile_opt.sim.arm import ArmKinematics
from tactile_opt.sim.medium import MEDIA, Medium
from tactile_opt.sim.walls import quaternion_from_matrix

__all__ = ["ModelOptions", "arm_mjcf", "parked_positions"]

#: Far-away position of unused tiles [m] (a grid with this pitch, well beyond any workspace).
PARK_ORIGIN = (1000.0, 1000.0, 1000.0)
PARK_PITCH = 0.1
#: Orientation of parked tiles: not the identity, so that the compiler does not mark the tiles
#: as sharing the world frame (``geom_sameframe``), which would ignore a later ``geom_quat``.
_PARK_QUAT = "0 1 0 0"
#: Geom group of the wall tiles (for ray queries against the wall only).
TILE_GROUP = 3


@dataclass(frozen=True)
class ModelOptions:
    """Physical options of the generated model.

    Parameters
    ----------
    timestep : float
        Physics step [s].
    gear : float
        Gear ratio of every motor.
    max_torque : float
        Joint-side torque limit of the revolute motors [N·m] (force limit of the prismatic [N]).
    armature : float
        Reflected rotor inertia at each joint [kg·m²].
    joint_damping : float
        Viscous friction at each joint [N·m·s/rad].
    tip_radius : float
        Radius of the ball tip [m].
    friction : float
        Sliding friction coefficient of the tip on the wall.
    solref_timeconst : float
        Contact stiffness time constant [s] (>= 2 timesteps).
    n_tiles : int
        Size of the tile pool.
    tile_half_size : float
        Half-width of the square tiles [m].
    tile_half_thickness : float
        Half-thickness of the tiles [m].
    medium : Medium
        The fluid around the arm (see :mod:`tactile_opt.sim.medium`): sets MuJoCo's
        ``density`` and ``viscosity`` and, when active, the ellipsoid fluid model on the link,
        stylus and tip geoms.
    link_radius : float
        Radius of the link tubes [m] (their drag and buoyancy; links never collide).
    stylus_length : float
        Length of the thin stylus (radius ``0.3 tip_radius``) between the forearm tube and
        the tip ball [m], so that the tube never reaches the wall before the tip.
    """

    timestep: float = 0.002  # [s]
    gear: float = 100.0
    max_torque: float = 8.0  # [N·m]
    armature: float = 0.005  # [kg·m²]
    joint_damping: float = 0.02  # [N·m·s/rad]
    tip_radius: float = 0.005  # [m]
    friction: float = 0.3
    solref_timeconst: float = 0.005  # [s]
    n_tiles: int = 2000
    tile_half_size: float = 0.0025  # [m]
    tile_half_thickness: float = 0.002  # [m]
    medium: Medium = MEDIA["vacuum"]
    link_radius: float = 0.01  # [m]
    stylus_length: float = 0.04  # [m]

    def __post_init__(self) -> None:
        for name in (
            "timestep", "gear", "max_torque", "armature", "tip_radius", "friction",
            "solref_timeconst", "tile_half_size", "tile_half_thickness", "link_radius",
            "stylus_length",
        ):  # fmt: skip
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise InvalidInputError(f"ModelOptions {name} must be finite and > 0, got {v}")
            object.__setattr__(self, name, v)
        if not (math.isfinite(self.joint_damping) and self.joint_damping >= 0):
            raise InvalidInputError(f"joint_damping must be >= 0, got {self.joint_damping}")
        if self.solref_timeconst < 2 * self.timestep:
            raise InvalidInputError(
                f"solref_timeconst {self.solref_timeconst} s must be >= 2 timesteps "
                f"({2 * self.timestep} s) for a stable contact"
            )
        if not isinstance(self.n_tiles, int) or self.n_tiles < 1:
            raise InvalidInputError(f"n_tiles must be a positive int, got {self.n_tiles!r}")
        if not isinstance(self.medium, Medium):
            raise InvalidInputError(
                f"medium must be a Medium (see tactile_opt.sim.medium.MEDIA), got {self.medium!r}"
            )
        if self.stylus_length <= self.tip_radius:
            raise InvalidInputError(
                f"stylus_length {self.stylus_length} m must exceed the tip radius "
                f"{self.tip_radius} m"
            )


def parked_positions(n: int) -> np.ndarray:
    """Positions of ``n`` unused tiles, shape (n, 3) [m]: a sparse far-away grid."""
    side = max(1, math.ceil(n ** (1 / 3)))
    i = np.arange(n)
    grid = np.column_stack([i % side, (i // side) % side, i // (side * side)])
    return np.asarray(PARK_ORIGIN) + PARK_PITCH * grid


def _fmt(v: object) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(v))


def arm_mjcf(arm: ArmKinematics, options: ModelOptions | None = None) -> str:
    """The MJCF text of the arm and its tile pool.

    Named elements: joints ``stroke`` (4-DOF only), ``yaw``, ``pitch``, ``elbow`` with motors of
    the same names; the tip geom ``tip`` and site ``tip``; tiles ``tile0`` ... (all parked).
    Masses are the point masses of :class:`ArmKinematics` (small inertias added for MuJoCo; the
    yaw housing's 0.01 kg counts in ``carriage_mass``).
    """
    if not isinstance(arm, ArmKinematics):
        raise InvalidInputError(f"arm must be an ArmKinematics, got {type(arm).__name__}")
    opt = options or ModelOptions()
    body = _base_xml(arm, opt, _links_xml(arm, opt))
    return f"""<mujoco model="tactile_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{opt.timestep:.9g}" integrator="implicitfast" gravity="0 0 -9.81"
          density="{opt.medium.density:.9g}" viscosity="{opt.medium.viscosity:.9g}">
    <flag warmstart="enable" midphase="disable"/>
  </option>
  <default>
    <geom solref="{opt.solref_timeconst:.9g} 1" solimp="0.95 0.99 0.001"/>
  </default>
  <worldbody>{body}
{_tiles_xml(opt)}
  </worldbody>
  <actuator>
    {chr(10).join("    " + m for m in _motors_xml(arm, opt)).strip()}
  </actuator>
</mujoco>
"""


def _joint_xml(arm: ArmKinematics, opt: ModelOptions, name: str, kind: str, axis: str,
               k: int) -> str:  # fmt: skip
    return (
        f'<joint name="{name}" type="{kind}" axis="{axis}" limited="true" '
        f'range="{_fmt(arm.limits[k])}" armature="{opt.armature:.9g}" '
        f'damping="{opt.joint_damping:.9g}"/>'
    )


def _links_xml(arm: ArmKinematics, opt: ModelOptions) -> str:
    """The yaw link, the upper arm, the forearm with its stylus and the tip ball."""
    l1, l2 = arm.link_lengths
    m1, m2 = arm.link_masses
    off = 1 if arm.prismatic else 0
    tip_r = opt.tip_radius
    stylus_r = 0.3 * tip_r
    link_r = opt.link_radius
    stylus = min(opt.stylus_length, 0.5 * l2)
    fluid = ' fluidshape="ellipsoid"' if opt.medium.active else ""

    def joint(name: str, kind: str, axis: str, k: int) -> str:
        return _joint_xml(arm, opt, name, kind, axis, k)

    return f"""
        <body name="yaw_link">
          <inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1e-5"/>
          {joint("yaw", "hinge", "0 0 1", off)}
          <body name="upper">
            {joint("pitch", "hinge", "0 -1 0", off + 1)}
            <inertial pos="0 0 {-l1 / 2:.9g}" mass="{m1:.9g}" diaginertia="1e-6 1e-6 1e-6"/>
            <geom name="upper" type="capsule" fromto="0 0 0 0 0 {-l1:.9g}" size="{link_r:.9g}"
                  contype="0" conaffinity="0" mass="0"{fluid}/>
            <body name="fore" pos="0 0 {-l1:.9g}">
              {joint("elbow", "hinge", "0 -1 0", off + 2)}
              <inertial pos="0 0 {-l2 / 2:.9g}" mass="{m2:.9g}" diaginertia="1e-6 1e-6 1e-6"/>
              <geom name="fore" type="capsule" fromto="0 0 0 0 0 {-(l2 - stylus):.9g}"
                    size="{link_r:.9g}" contype="0" conaffinity="0" mass="0"{fluid}/>
              <geom name="stylus" type="capsule"
                    fromto="0 0 {-(l2 - stylus):.9g} 0 0 {-(l2 - tip_r):.9g}"
                    size="{stylus_r:.9g}" contype="0" conaffinity="0" mass="0"{fluid}/>
              <body name="tip" pos="0 0 {-l2:.9g}">
                <inertial pos="0 0 0" mass="{arm.tip_mass:.9g}" diaginertia="1e-7 1e-7 1e-7"/>
                <geom name="tip" type="sphere" size="{tip_r:.9g}" contype="1" conaffinity="0"
                      condim="3" friction="{opt.friction:.9g} 0.005 0.0001" mass="0"{fluid}/>
                <site name="tip" pos="0 0 0" size="{0.5 * tip_r:.9g}"/>
              </body>
            </body>
          </body>
        </body>"""


def _base_xml(arm: ArmKinematics, opt: ModelOptions, inner: str) -> str:
    """The fixed base (3-DOF) or the carriage on its stroke (4-DOF) carrying ``inner``."""
    r = arm.base_rotation
    quat = quaternion_from_matrix(r[None])[0]
    if arm.prismatic:
        stroke = _joint_xml(arm, opt, "stroke", "slide", _fmt(r.T @ arm.stroke_axis), 0)
        return f"""
      <body name="carriage" pos="{_fmt(arm.shoulder)}" quat="{_fmt(quat)}">
        <inertial pos="0 0 0" mass="{arm.carriage_mass - 0.01:.9g}" diaginertia="1e-3 1e-3 1e-3"/>
        {stroke}{inner}
      </body>"""
    return f"""
      <body name="base" pos="{_fmt(arm.shoulder)}" quat="{_fmt(quat)}">{inner}
      </body>"""


def _motors_xml(arm: ArmKinematics, opt: ModelOptions) -> list[str]:
    names = (["stroke"] if arm.prismatic else []) + ["yaw", "pitch", "elbow"]
    motors = []
    for name in names:
        limit = opt.max_torque * (20.0 if name == "stroke" else 1.0)
        motors.append(
            f'<motor name="{name}" joint="{name}" gear="{opt.gear:.9g}" ctrllimited="true" '
            f'ctrlrange="{-limit / opt.gear:.9g} {limit / opt.gear:.9g}"/>'
        )
    return motors


def _tiles_xml(opt: ModelOptions) -> str:
    return "\n".join(
        f'      <geom name="tile{i}" type="box" pos="{_fmt(p)}" quat="{_PARK_QUAT}" '
        f'size="{opt.tile_half_size:.9g} {opt.tile_half_size:.9g} '
        f'{opt.tile_half_thickness:.9g}" contype="0" conaffinity="1" condim="3" '
        f'group="{TILE_GROUP}" '
        f'friction="{opt.friction:.9g} 0.005 0.0001" rgba="0.6 0.6 0.7 1"/>'
        for i, p in enumerate(parked_positions(opt.n_tiles))
    )
