"""The geometric probe's slide along a wall (:meth:`GeometricProbe.move_slide`).

Tolerances: the slide is exact geometry (no noise but on a touch); the press is 5 mm, so a map
a few millimetres off must not read as an opening, and an opening wider than the press must.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import generic, junction
from tactile_opt.errors import InvalidInputError
from tactile_opt.exploration.motions import Line, Slide, can_slide, execute
from tactile_opt.probing.probe import GeometricProbe

STEP = 0.005  # [m] between commanded points


def _helix(radius: float, z0: float, z1: float, pitch: float, phase: float = 0.0):
    """Points and outward normals of a helix on the cylinder of ``radius`` about the z axis."""
    turns = abs(z1 - z0) / pitch
    n = max(2, math.ceil(2 * math.pi * radius * math.hypot(turns, 1.0) / STEP))
    th = phase + np.linspace(0.0, 2 * math.pi * turns, n)
    z = np.linspace(z0, z1, n)
    normals = np.column_stack([np.cos(th), np.sin(th), np.zeros(n)])
    return np.column_stack([radius * normals[:, :2], z]), normals


def _probe(env, points, normals, standoff: float = 0.02) -> GeometricProbe:
    probe = GeometricProbe(env, rng=np.random.default_rng(0), noise=0.001)
    probe.reset(points[0] - standoff * normals[0])
    return probe


@settings(max_examples=25, deadline=None)
@given(error=st.floats(-0.004, 0.004), phase=st.floats(0.0, 2 * math.pi))
def test_a_slide_on_a_closed_bore_follows_it_whatever_a_few_mm_map_error(
    error: float, phase: float
) -> None:
    """The junction's main bore above the lateral's mouth is closed all round: a helix on a
    predicted wall up to 4 mm off (inside the 5 mm press) is followed to its end."""
    env = junction()
    pts, nrm = _helix(0.115 + error, -0.05, -0.25, 0.1, phase)
    probe = _probe(env, pts, nrm)
    (r,) = execute(probe, [Slide(pts, nrm)])
    assert r.status == "slid"
    assert r.touch is None and r.departure is None
    assert len(r.held) == len(pts)
    # held on the true wall (radius 0.115), whatever the map's error: the readings carry the
    # 1 mm noise (within 5 sigma each; their median within 0.5 mm)
    radial = np.linalg.norm(r.held[:, :2], axis=1)
    assert np.all(np.abs(radial - 0.115) < 0.005)
    assert abs(float(np.median(radial)) - 0.115) < 0.0005
    assert r.length == pytest.approx(float(np.sum(np.linalg.norm(np.diff(r.path, axis=0), axis=1))))
    assert env.eroded(0.0).contains(r.end[None, :])[0]


def test_a_slide_falls_into_the_lateral_bores_mouth() -> None:
    """Down the junction's main bore the lateral opens on the +x side: the slide gives way
    there, and the departure lies in the lateral bore's free space, beyond the main bore."""
    env = junction()
    pts, nrm = _helix(0.115, -0.3, -2.0, 0.115)
    probe = _probe(env, pts, nrm)
    (r,) = execute(probe, [Slide(pts, nrm)])
    assert r.status == "departed"
    assert r.touch is None
    d = r.departure
    lateral = env.ground_truth["lateral_bore"]
    assert float(np.linalg.norm(d[:2])) > 0.115  # beyond the main bore's wall
    assert float(lateral.signed_distance(d[None, :])[0]) < 0.0  # inside the lateral
    assert 0 < len(r.held) < len(pts)
    assert env.eroded(0.0).contains(r.end[None, :])[0]


def test_a_wall_across_the_slide_stops_it_with_a_touch() -> None:
    """The generic shape's body cylinder is closed at its top by a plate: a slide up the
    cylinder's wall meets it and ends with a touch labelled with the plate."""
    env = generic()
    truth = env.ground_truth
    body = next(p for p in truth.values() if p.kind == "cylinder")
    plate = next(label for label, p in truth.items() if p.kind == "plane")
    axis = np.asarray(body.axis, dtype=float)
    assert abs(axis[2]) == pytest.approx(1.0)
    # a straight slide up the wall, along the axis, from the start's height
    z0 = float(env.start[2])
    zs = np.arange(z0, z0 + 3.0, STEP)
    pts = np.column_stack([np.full_like(zs, body.radius), np.zeros_like(zs), zs])
    pts[:, :2] += np.asarray(body.point, dtype=float)[:2]
    nrm = np.tile([1.0, 0.0, 0.0], (len(zs), 1))
    probe = _probe(env, pts, nrm)
    results = execute(probe, [Slide(pts, nrm)])
    r = results[-1]
    assert r.status == "contact"
    assert r.touch is not None and r.touch.label == plate
    assert env.eroded(0.0).contains(r.end[None, :])[0]


def test_no_wall_where_the_slide_begins_is_a_departure() -> None:
    """A slide commanded onto a wall that is not there (inside the main bore, 5 cm short of
    its wall) gives way on the approach."""
    env = junction()
    pts, nrm = _helix(0.06, -0.1, -0.2, 0.1)
    probe = _probe(env, pts, nrm)
    (r,) = execute(probe, [Slide(pts, nrm, reach=0.03)])
    assert r.status == "departed"
    assert r.departure is not None and len(r.held) == 0


@pytest.mark.parametrize(
    ("points", "normals", "message"),
    [
        ([[0.1, 0, 0]], [[1.0, 0, 0]], "at least 2 points"),
        ([[0.1, 0, 0], [0.1, 0.005, 0]], [[2.0, 0, 0], [1.0, 0, 0]], "unit"),
        ([[0.1, 0, 0], [0.1, 0.1, 0]], [[1.0, 0, 0], [1.0, 0, 0]], "apart"),
        ([[0.1, 0, np.nan], [0.1, 0.005, 0]], [[1.0, 0, 0], [1.0, 0, 0]], "finite"),
    ],
)
def test_a_bad_slide_is_a_typed_error(points, normals, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        Slide(points, normals)


def test_a_prober_that_cannot_slide_gets_a_typed_error() -> None:
    class NoSlide:
        position = np.zeros(3)

        def move_line(self, direction, *, max_travel=None):  # pragma: no cover - not reached
            raise AssertionError

    pts, nrm = _helix(0.115, -0.1, -0.12, 0.1)
    assert not can_slide(NoSlide())
    assert can_slide(GeometricProbe(junction(), rng=np.random.default_rng(0)))
    with pytest.raises(InvalidInputError, match="cannot slide"):
        execute(NoSlide(), [Line([1.0, 0, 0], max_travel=0.01), Slide(pts, nrm)][1:])


@settings(max_examples=25, deadline=None)
@given(shift=st.floats(0.0, 0.008), angle=st.floats(0.0, 2 * math.pi))
def test_a_slide_follows_the_wall_round_a_map_whose_axis_is_off_by_mm(
    shift: float, angle: float
) -> None:
    """Far from its touches a fitted bore's axis can be millimetres off: the predicted wall
    is then in front of the true one on one side and behind it on the other, by up to the
    shift (8 mm here, more than the 5 mm press). The slide follows the wall it is on, so a
    full turn round a closed stretch of the junction's main bore neither gives way nor
    stops on the wall."""
    env = junction()
    pts, nrm = _helix(0.115, -0.05, -0.25, 0.1)
    pts = pts + shift * np.array([math.cos(angle), math.sin(angle), 0.0])
    # start on the side where the predicted wall is nearest the true one
    probe = _probe(env, pts, nrm, standoff=0.03)
    (r,) = execute(probe, [Slide(pts, nrm, reach=0.05)])
    assert r.status == "slid", (r.status, len(r.held), len(pts))
    radial = np.linalg.norm(r.held[:, :2], axis=1)
    assert abs(float(np.median(radial)) - 0.115) < 0.0005  # read on the wall, 1 mm noise
