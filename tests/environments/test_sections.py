"""Finite sections: membership by definition, cuts that join pieces without phantom walls."""

from __future__ import annotations

import collections
import math

import numpy as np
import pytest
from env_cases import issue_example, probe_touch_labels
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import (
    AngularSection,
    AxialSection,
    Environment,
    SurfaceSpec,
    dumps,
    loads,
)
from tactile_opt.errors import ConfigError
from tactile_opt.geometry import Cone, Cylinder, Plane, Sphere, Torus
from tactile_opt.probing import Workspace

WS = Workspace((0.0, 0.0, 0.0))


def _single(spec: SurfaceSpec, inside, along) -> Environment:
    """One section with a small fixed arm at ``inside`` and the tip 2 cm ``along`` it."""
    ws = Workspace(inside, link_lengths=(0.2, 0.19))  # reach from 0.01 m
    return Environment("one", (spec,), spec.label, ws, inside + 0.02 * np.asarray(along))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_axial_sections_keep_the_solid_between_the_cuts(seed: int) -> None:
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    start, length = rng.uniform(-0.2, 0.2), rng.uniform(0.1, 0.4)
    for prim in (
        Cylinder(rng.uniform(-0.1, 0.1, 3), axis, rng.uniform(0.05, 0.2)),
        Cone(rng.uniform(-0.1, 0.1, 3), axis, rng.uniform(0.1, 0.6)),
    ):
        origin = prim.point if isinstance(prim, Cylinder) else prim.apex
        sec = AxialSection.of(prim, start=abs(start) + 0.05, length=length)
        inside = origin + (abs(start) + 0.05 + 0.5 * length) * axis
        env = _single(SurfaceSpec("piece", prim, section=sec), inside, axis)
        pts = origin + rng.uniform(-0.6, 0.8, (400, 3))
        h = (pts - origin) @ axis
        expected = prim.contains(pts) & (h > sec.start) & (h < sec.end)
        np.testing.assert_array_equal(env.contains(pts), expected)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), span=st.floats(0.2, 6.0))
def test_angular_sections_keep_the_torus_between_the_angles(seed: int, span: float) -> None:
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    ref = np.cross(axis, rng.normal(size=3))
    ref /= np.linalg.norm(ref)
    torus = Torus(rng.uniform(-0.1, 0.1, 3), axis, 0.3, 0.1)
    a0 = rng.uniform(-np.pi, np.pi)
    sec = AngularSection.of(torus, [a0, a0 + span], ref)
    inside = torus.center + 0.3 * sec.direction(a0 + 0.5 * span)
    env = _single(
        SurfaceSpec("ring", torus, section=sec), inside, np.cross(axis, inside - torus.center) / 0.3
    )
    pts = torus.center + rng.uniform(-0.45, 0.45, (600, 3))
    q = pts - torus.center
    phi = np.arctan2(q @ np.cross(axis, ref), q @ ref)
    rel = np.mod(phi - a0, 2 * np.pi)
    expected = torus.contains(pts) & (rel > 0) & (rel < span)
    near_cut = (np.abs(rel) < 1e-9) | (np.abs(rel - span) < 1e-9)
    np.testing.assert_array_equal(env.contains(pts)[~near_cut], expected[~near_cut])


def test_section_keys_round_trip_even_after_erosion() -> None:
    cone = Cone([0.0, 0.0, -0.5], [0.0, 0.0, 1.0], 0.2)
    spec = SurfaceSpec("taper", cone, section=AxialSection.of(cone, start=0.3, end=0.5))
    env = Environment("c", (spec,), "taper", WS, [0.0, 0.0, -0.1])
    eroded = env.eroded(0.005)  # the apex moves along the axis, the cuts stay
    keys = eroded.surfaces[0].section.keys(eroded.surfaces[0].primitive)
    shift = 0.005 / math.sin(0.2)
    assert keys == pytest.approx({"start": 0.3 - shift, "end": 0.5 - shift})
    back = loads(dumps(eroded), check=False)
    rng = np.random.default_rng(0)
    d = rng.normal(size=(200, 3))
    o = np.repeat(eroded.start[None], 200, 0)
    np.testing.assert_allclose(back.cast_rays(o, d).t, eroded.cast_rays(o, d).t, atol=1e-12)


BAD_SECTIONS = [
    (lambda: AxialSection([0, 0, 0], [0, 0, 1]), r"an axial section needs start, end or both"),
    (lambda: AxialSection([0, 0, 0], [0, 0, 1], 0.5, 0.1), r"section start 0.5 must be < end"),
    (lambda: AxialSection([0, 0, 0], [0, 0, 1], "0", 1.0), r"section start must be a number"),
    (lambda: AxialSection([0, 0, 0], [0, 0, 1], 0.0, math.inf), r"section end must be finite"),
    (
        lambda: AxialSection.of(Sphere([0, 0, 0], 1.0), 0.0, 1.0),
        r"axial sections are for cylinders, elliptic cylinders and cones, not a sphere",
    ),
    (
        lambda: AxialSection.of(Cylinder([0, 0, 0], [0, 0, 1], 1.0), end=1.0, length=1.0),
        r"give end or length, not both",
    ),
    (
        lambda: AngularSection([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.0, 7.0),
        r"angle range \[0.0, 7.0\] must satisfy 0 < end - start < 2 pi",
    ),
    (
        lambda: AngularSection([0, 0, 0], [0, 0, 1], [0, 0, 1], 0.0, 1.0),
        r"section reference \[0.0, 0.0, 1.0\] must be perpendicular to the torus axis",
    ),
    (
        lambda: SurfaceSpec(
            "p",
            Cylinder([0, 0, 0], [1, 0, 0], 1.0),
            section=AxialSection([0, 0, 0], [0, 0, 1], 0.0, 1.0),
        ),
        r"surface 'p': the section's axis is not the wall's axis",
    ),
    (
        lambda: SurfaceSpec("p", Plane([0, 0, 0], [0, 0, 1]), section="z > 0"),
        r"surface 'p': section must be an AxialSection or an AngularSection, got str",
    ),
]


@pytest.mark.parametrize(("build", "message"), BAD_SECTIONS)
def test_bad_sections(build, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        build()


@pytest.mark.parametrize(
    "paths", [300, pytest.param(1000, marks=pytest.mark.slow)], ids=["300", "1000"]
)
@pytest.mark.parametrize("name", ["reducer", "elbow"])
def test_coincident_cuts_of_issue_21_are_never_touched(name: str, paths: int) -> None:
    # the issue's hand-cut reducer and elbow: before the casting merged coincident crossings,
    # 3.5-10 % of the touches landed on the shared faces, and in the elbow they sealed the
    # bend off from the legs; now random probe paths touch only walls, and every wall
    env = issue_example(name)
    counts = collections.Counter(probe_touch_labels(env, paths, seed=paths))
    assert set(counts) == {s.label for s in env.walls}, counts
    assert sum(counts.values()) > paths // 2


def test_a_start_on_a_shared_face_is_free() -> None:
    # membership on the face itself (a start, or an arc lying in it) although the two cut
    # planes of the elbow's joint x = R are written from different points and differ by
    # rounding
    env = issue_example("elbow")
    bend = env.surface_spec("bend").primitive.major_radius
    on_face = np.array([[bend, 0.0, -bend + 0.03], [bend, 0.02, -bend], [bend, 0.0, -bend]])
    assert env.contains(on_face).all()
    hits = env.cast_arcs(on_face[:1], [bend, 0.0, -bend], [1.0, 0.0, 0.0])
    assert not hits.hit[0]  # a full turn in the face, 0.03 m around the leg's axis
