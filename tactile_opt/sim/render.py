"""Pictures of the simulated arm in its environment: offscreen MuJoCo rendering, and the wall
and link geometry for a matplotlib drawing where no GL backend is available.

The wall is drawn with the same thin tiles the simulator collides with (:func:`corridor_tiles`,
coarser), covering the bore around the arm; the tiles on the camera's side are cut away so the
arm is visible. Offscreen rendering needs a headless GL backend chosen *before* ``mujoco`` is
first imported (``MUJOCO_GL=egl`` or ``osmesa`` in the environment; the caller sets it, e.g.
``studies/arm_picture.py``); without one :func:`render_arm` raises
:class:`RenderingUnavailableError`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._validation import FloatArray, as_positive, as_vector3
from tactile_opt.errors import SimulationError
from tactile_opt.sim.mjcf import TILE_GROUP, arm_mjcf
from tactile_opt.sim.walls import corridor_tiles, quaternion_from_matrix

if TYPE_CHECKING:
    from tactile_opt.sim.prober import MujocoProber

__all__ = [
    "ArmView",
    "RenderingUnavailableError",
    "arm_drawing_data",
    "arm_scene_tiles",
    "render_arm",
]

#: Colours (RGBA) of the wall tiles, by wall in order, and of the arm's parts.
_WALL_RGBA = ((0.55, 0.62, 0.75, 1.0), (0.80, 0.66, 0.45, 1.0), (0.55, 0.75, 0.55, 1.0))
_ARM_RGBA = {"upper": (0.85, 0.3, 0.2, 1), "fore": (0.9, 0.55, 0.2, 1),
             "stylus": (0.3, 0.3, 0.3, 1), "tip": (0.1, 0.1, 0.1, 1)}  # fmt: skip


#: A light gradient background (MuJoCo's is black without a skybox).
_SKY = (
    '<asset><texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2="0.82 0.86 0.92" '
    'width="64" height="64"/></asset>'
)


class RenderingUnavailableError(SimulationError):
    """No offscreen GL backend could create a rendering context (set ``MUJOCO_GL=egl`` or
    ``osmesa`` before importing mujoco, or draw with matplotlib instead)."""


@dataclass(frozen=True)
class ArmView:
    """A camera looking at ``lookat``: MuJoCo's free camera.

    Parameters
    ----------
    lookat : (3,) array_like
        Point looked at [m].
    distance : float
        Distance of the camera from ``lookat`` [m].
    azimuth, elevation : float
        Viewing direction [deg] (MuJoCo's convention: the camera looks along
        ``(cos e cos a, cos e sin a, sin e)``; negative elevation looks down).
    """

    lookat: tuple[float, float, float]
    distance: float = 0.9
    azimuth: float = 90.0
    elevation: float = -15.0

    def __post_init__(self) -> None:
        look = tuple(float(v) for v in as_vector3(self.lookat, "lookat"))
        object.__setattr__(self, "lookat", look)
        object.__setattr__(self, "distance", as_positive(self.distance, "distance"))

    @property
    def forward(self) -> FloatArray:
        """Unit viewing direction, shape (3,)."""
        a, e = math.radians(self.azimuth), math.radians(self.elevation)
        return np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])


def arm_scene_tiles(
    prober: MujocoProber, view: ArmView, *, reach: float = 0.15, spacing: float = 0.008
) -> tuple[FloatArray, FloatArray, list[str]]:
    """Wall tiles around the arm's present pose, cut away towards the camera.

    Returns
    -------
    centers : (N, 3) ndarray
        Tile centres [m].
    rotations : (N, 3, 3) ndarray
        Tile frames (third column: the wall normal).
    labels : list of str
        Wall of each tile.
    """
    q = prober.data.qpos.copy()
    sh, el, tip = prober.arm.points(q)
    line = np.vstack([np.linspace(a, b, 8) for a, b in ((sh, el), (el, tip))])
    walls = tuple(s.label for s in prober.env.walls)
    tiles = corridor_tiles(prober.env.solid, walls, line, reach=reach, spacing=spacing,
                           half_thickness=0.5 * spacing)  # fmt: skip
    centers = np.asarray(tiles.centers)
    keep = (centers - np.asarray(view.lookat)) @ view.forward > -0.01  # the far side
    idx = np.flatnonzero(keep)
    return centers[idx], np.asarray(tiles.rotations)[idx], [tiles.labels[i] for i in idx]


def render_arm(
    prober: MujocoProber,
    view: ArmView | None = None,
    *,
    width: int = 900,
    height: int = 700,
    reach: float = 0.15,
    spacing: float = 0.008,
) -> np.ndarray:
    """Render the arm at its present (true) pose in its walls, offscreen.

    Parameters
    ----------
    prober : MujocoProber
        The simulated arm (its joint positions are copied; it is not changed).
    view : ArmView, optional
        Default: looking at the elbow from 0.9 m.
    width, height : int
        Image size [px].
    reach, spacing : float
        Walls within ``reach`` of the links are drawn, as tiles ``spacing`` apart [m].

    Returns
    -------
    (height, width, 3) ndarray of uint8

    Raises
    ------
    RenderingUnavailableError
        If no offscreen GL context can be made.
    """
    import mujoco

    q = prober.data.qpos.copy()
    if view is None:
        view = ArmView(tuple(prober.arm.points(q)[1]))
    model = _scene_model(prober, view, width, height, reach, spacing)
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    try:
        renderer = mujoco.Renderer(model, height=int(height), width=int(width))
    except Exception as exc:  # mujoco raises plain errors for missing GL contexts
        raise RenderingUnavailableError(f"offscreen rendering unavailable: {exc}") from exc
    try:
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = view.lookat
        cam.distance, cam.azimuth, cam.elevation = view.distance, view.azimuth, view.elevation
        scene = mujoco.MjvOption()
        scene.geomgroup[TILE_GROUP] = 1  # the wall tiles' group is hidden by default
        renderer.update_scene(data, camera=cam, scene_option=scene)
        return renderer.render().copy()
    finally:
        renderer.close()


def arm_drawing_data(prober: MujocoProber) -> FloatArray:
    """The arm's joint points at its true pose for a line drawing, shape (K, 3) [m]: for the
    4-DOF arm a point 0.1 m up the carriage (its direction), then shoulder, elbow, tip."""
    q = prober.data.qpos.copy()
    pts = list(prober.arm.points(q))
    if prober.arm.prismatic:
        pts.insert(0, pts[0] - 0.1 * np.asarray(prober.arm.stroke_axis, dtype=float))
    return np.vstack(pts)


def _scene_model(
    prober: MujocoProber, view: ArmView, width: int, height: int, reach: float, spacing: float
) -> Any:
    """A MuJoCo model of the arm with the walls near the links as coloured tiles, lit and
    clipped for a 1 m scene."""
    import mujoco

    centers, rots, labels = arm_scene_tiles(prober, view, reach=reach, spacing=spacing)
    n = max(len(centers), 1)
    opt = dataclasses.replace(prober.options, n_tiles=n, tile_half_size=0.5 * spacing,
                              tile_half_thickness=0.25 * spacing)  # fmt: skip
    xml = arm_mjcf(prober.arm, opt).replace(
        "<worldbody>", f"{_SKY}\n  <worldbody>", 1
    )
    model = mujoco.MjModel.from_xml_string(xml)
    ids = np.array([model.geom(f"tile{i}").id for i in range(n)])
    model.geom_sameframe[ids] = 0
    if len(centers):
        model.geom_pos[ids] = centers
        model.geom_quat[ids] = quaternion_from_matrix(rots)
        order = {lab: k for k, lab in enumerate(dict.fromkeys(s.label for s in prober.env.walls))}
        model.geom_rgba[ids] = [_WALL_RGBA[order[lab] % len(_WALL_RGBA)] for lab in labels]
    for name, rgba in _ARM_RGBA.items():
        model.geom_rgba[model.geom(name).id] = rgba
    model.vis.global_.offwidth = max(int(width), model.vis.global_.offwidth)
    model.vis.global_.offheight = max(int(height), model.vis.global_.offheight)
    # the parked tile pool of the template lies ~1 km away, which would set the model's extent
    # and so push the clipping planes past the arm: clip relative to a 1 m scene instead
    model.stat.extent = 1.0
    model.stat.center[:] = view.lookat
    model.vis.map.znear = 0.005
    model.vis.map.zfar = 20.0
    model.vis.headlight.ambient[:] = 0.35
    model.vis.headlight.diffuse[:] = 0.6
    return model
