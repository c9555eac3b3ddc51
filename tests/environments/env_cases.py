"""Environments shared by the environment tests: the built-ins as they were written before
finite sections (explicit cut planes), the two coincident-cut examples of issue 21, and random
probe paths (those of ``tactile-opt probe``)."""

from __future__ import annotations

import math

import numpy as np

from tactile_opt.environments import Environment, SurfaceSpec, loads
from tactile_opt.geometry import Cylinder, Plane, Sphere
from tactile_opt.probing import GeometricProbe


def legacy(env: Environment) -> Environment:
    """The same built-in written the old way: every section replaced by explicit cut planes
    (``junction``/``lab_tank``: the plane z = 0 keeping z < 0 for the lateral bore;
    ``generic``: the plane z = 0 keeping z > 0 for the body)."""
    if env.name in ("junction", "lab_tank"):
        main, lateral = (env.surface_spec(k).primitive for k in ("main_bore", "lateral_bore"))
        surfaces = (
            SurfaceSpec("main_bore", main),
            SurfaceSpec("lateral_bore", Cylinder(lateral.point, lateral.axis, lateral.radius)),
            SurfaceSpec("lateral_cut", Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), wall=False),
        )
        free = "main_bore | (lateral_bore & lateral_cut)"
    else:
        body, cap, top = (env.surface_spec(k).primitive for k in ("body", "cap", "top"))
        surfaces = (
            SurfaceSpec("body", body),
            SurfaceSpec("cap", Sphere(cap.center, cap.radius)),
            SurfaceSpec("top", top),
            SurfaceSpec("equator", Plane([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]), wall=False),
        )
        free = "(body & equator & top) | cap"
    return Environment(env.name, surfaces, free, env.workspace, env.start, env.description)


_WORKSPACE = """
[workspace]
shoulder = {shoulder}
stroke_axis = [0.0, 0.0, -1.0]
stroke = {stroke}
"""

_CYL = """
[[surface]]
label = "{label}"
kind = "cylinder"
point = {point}
axis = {axis}
radius = {radius}
"""

_PLANE = """
[[surface]]
label = "{label}"
kind = "plane"
point = {point}
normal = {normal}
wall = false
"""

_HALF = math.radians(15.0)

#: Issue 21, example 1: a reducer written with hand-made cut planes on the shared face z = 0,
#: ``(big_pipe & big_cut) | (cone & cone_cut) | small_pipe`` (big_cut keeps z > 0, cone_cut
#: keeps z < 0); the cone (15 deg) narrows from 0.115 m at z = 0 to the small pipe's 0.08 m.
ISSUE_REDUCER = (
    'name = "issue_reducer"\n'
    'free_space = "(big_pipe & big_cut) | (cone & cone_cut) | small_pipe"\n'
    "start = [0.0, 0.0, 0.1]\n"
    + _WORKSPACE.format(shoulder=[0.0, 0.0, 0.25], stroke=0.5)
    + _CYL.format(label="big_pipe", point=[0.0, 0.0, 0.0], axis=[0.0, 0.0, 1.0], radius=0.115)
    + _PLANE.format(label="big_cut", point=[0.0, 0.0, 0.0], normal=[0.0, 0.0, -1.0])
    + '\n[[surface]]\nlabel = "cone"\nkind = "cone"\n'
    + f"apex = [0.0, 0.0, {-0.115 / math.tan(_HALF)!r}]\naxis = [0.0, 0.0, 1.0]\n"
    + f"half_angle = {_HALF!r}\n"
    + _PLANE.format(label="cone_cut", point=[0.0, 0.0, 0.0], normal=[0.0, 0.0, 1.0])
    + _CYL.format(label="small_pipe", point=[0.0, 0.0, 0.0], axis=[0.0, 0.0, 1.0], radius=0.08)
)

_R, _BEND = 0.1, 0.25
#: Issue 21, example 2: a 90 deg elbow, a quarter torus between two legs, cut by hand on the
#: shared planes z = 0 (leg_in | quarter) and x = R (quarter | leg_out), each plane written
#: from another of its points than its twin; the shoulder sits at the middle of the bend.
ISSUE_ELBOW = (
    'name = "issue_elbow"\n'
    'free_space = "(leg_in & in_cut) | (bend & bend_in & bend_out) | (leg_out & out_cut)"\n'
    f"start = [{_BEND * (1 - math.cos(math.pi / 4)) + 0.08!r}, 0.0, "
    f"{-_BEND * math.sin(math.pi / 4)!r}]\n"
    + _WORKSPACE.format(
        shoulder=[_BEND * (1 - math.cos(math.pi / 4)), 0.0, -_BEND * math.sin(math.pi / 4)],
        stroke=0.0,
    )
    + _CYL.format(label="leg_in", point=[0.0, 0.0, 0.0], axis=[0.0, 0.0, 1.0], radius=_R)
    + _PLANE.format(label="in_cut", point=[0.0, 0.0, 0.0], normal=[0.0, 0.0, -1.0])
    + '\n[[surface]]\nlabel = "bend"\nkind = "torus"\n'
    + f"center = [{_BEND!r}, 0.0, 0.0]\naxis = [0.0, 1.0, 0.0]\n"
    + f"major_radius = {_BEND!r}\nminor_radius = {_R!r}\n"
    + _PLANE.format(label="bend_in", point=[0.3, 0.2, 0.0], normal=[0.0, 0.0, 1.0])
    + _PLANE.format(label="bend_out", point=[_BEND, -0.1, 0.3], normal=[1.0, 0.0, 0.0])
    + _CYL.format(label="leg_out", point=[0.0, 0.0, -_BEND], axis=[1.0, 0.0, 0.0], radius=_R)
    + _PLANE.format(label="out_cut", point=[_BEND, 0.0, -0.2], normal=[-1.0, 0.0, 0.0])
)


def issue_example(name: str) -> Environment:
    """One of the two examples (``"reducer"`` or ``"elbow"``), loaded from its TOML text."""
    return loads({"reducer": ISSUE_REDUCER, "elbow": ISSUE_ELBOW}[name], source=name)


def probe_touch_labels(
    env: Environment, n_paths: int, seed: int, *, restart_every: int | None = None
) -> list[str]:
    """Labels of the touches of ``n_paths`` random straight probe paths, drawn as
    ``tactile-opt probe`` draws them (after a touch, directions facing away from the wall).

    With ``restart_every = k`` the tip is put back at a random point of the free space in the
    workspace every ``k`` paths (a random walk from one start diffuses slowly along a long
    stroke)."""
    rng = np.random.default_rng(seed)
    probe = GeometricProbe(env, rng=rng, noise=0.0)
    labels, away = [], None
    for i in range(n_paths):
        if restart_every and i % restart_every == 0:
            probe.reset(env.workspace.sample(rng, 1, within=env.contains)[0])
            away = None
        d = rng.normal(size=3)
        if away is not None and d @ away < 0:
            d = -d
        r = probe.move_line(d / np.linalg.norm(d))
        away = None if r.touch is None else -r.touch.approach
        if r.touch is not None:
            labels.append(r.touch.label)
    return labels
