"""``first_exits`` with holes (missed predictions) and unions (bores that meet)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from tactile_opt.exploration.information import first_exits
from tactile_opt.geometry import Cylinder, Plane

ALPHA = np.deg2rad(5.0)
MAIN = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.115)
LATERAL = Cylinder([0.0, 0.0, 0.0], [np.sin(ALPHA), 0.0, -np.cos(ALPHA)], 0.09)
PRIMS = [MAIN, LATERAL]
SIDES = [-1.0, -1.0]  # both bores: free inside
#: At z = -1 m the lateral's axis is at x = tan 5° and its wall spans x ≈ [-0.003, 0.178].
ORIGIN = np.array([-0.05, 0.0, -1.0])  # in the main bore, outside the lateral's cylinder
PLUS_X = np.array([[1.0, 0.0, 0.0]])
ROOM = np.array([1.0])


def _lateral_exit_x() -> float:
    """x where the ray from ``ORIGIN`` along +x leaves the lateral's cylinder (closed form)."""
    c = np.tan(ALPHA)  # axis at z = -1
    return c + LATERAL.radius / np.cos(ALPHA)


def test_a_ray_in_the_main_bore_stops_on_its_wall_without_a_union() -> None:
    t, which = first_exits(PRIMS, SIDES, ORIGIN, PLUS_X, ROOM)
    assert which[0] == 0
    np.testing.assert_allclose(ORIGIN[0] + t[0], MAIN.radius, atol=1e-9)


def test_with_the_union_the_ray_crosses_into_the_lateral_and_stops_on_its_wall() -> None:
    t, which = first_exits(PRIMS, SIDES, ORIGIN, PLUS_X, ROOM, unions=[[1], [0]])
    assert which[0] == 1
    np.testing.assert_allclose(ORIGIN[0] + t[0], _lateral_exit_x(), atol=1e-9)
    x = ORIGIN + t[0] * PLUS_X[0]
    assert abs(float(LATERAL.signed_distance(x[None])[0])) < 1e-9
    # the main wall's crossing is 6 cm deep in the lateral's free side: a margin deeper than
    # that keeps it
    t, which = first_exits(
        PRIMS, SIDES, ORIGIN, PLUS_X, ROOM, unions=[[1], [0]], union_margin=0.07
    )
    assert which[0] == 0


def test_a_hole_at_the_predicted_contact_removes_it() -> None:
    t0, _ = first_exits(PRIMS, SIDES, ORIGIN, PLUS_X, ROOM)
    hit = ORIGIN + t0[0] * PLUS_X[0]
    # a miss recorded 1 cm from the predicted contact, radius 2 cm: the main wall is open there
    holes = [cKDTree((hit + np.array([0.0, 0.01, 0.0]))[None]), None]
    t, which = first_exits(PRIMS, SIDES, ORIGIN, PLUS_X, ROOM, holes=holes, hole_radius=0.02)
    assert which[0] == 1
    np.testing.assert_allclose(ORIGIN[0] + t[0], _lateral_exit_x(), atol=1e-9)
    # the same hole with a radius that does not reach the crossing changes nothing
    t, which = first_exits(PRIMS, SIDES, ORIGIN, PLUS_X, ROOM, holes=holes, hole_radius=0.005)
    assert which[0] == 0 and t[0] == t0[0]
    # a hole of the lateral's at its contact, with the union: nothing left to hit
    x1 = ORIGIN + (_lateral_exit_x() - ORIGIN[0]) * PLUS_X[0]
    t, which = first_exits(
        PRIMS, SIDES, ORIGIN, PLUS_X, ROOM,
        holes=[None, cKDTree(x1[None])], hole_radius=0.01, unions=[[1], [0]],
    )
    assert which[0] == -1 and np.isinf(t[0])


def test_a_union_only_removes_crossings_inside_the_joined_free_side() -> None:
    # a ray down the main bore's axis side (x = -0.1, outside the lateral) towards -x: the main
    # wall at x = -0.115 is not in the lateral's free side, the union keeps it
    o = np.array([-0.1, 0.0, -1.0])
    d = np.array([[-1.0, 0.0, 0.0]])
    for unions in (None, [[1], [0]]):
        t, which = first_exits(PRIMS, SIDES, o, d, ROOM, unions=unions)
        assert which[0] == 0
        np.testing.assert_allclose(o[0] + t[0] * d[0, 0], -MAIN.radius, atol=1e-9)


_coord = st.floats(-0.3, 0.3, allow_nan=False)


@given(
    origin=st.tuples(_coord, _coord, st.floats(-1.5, 0.5)),
    dirs=st.lists(st.tuples(_coord, _coord, _coord), min_size=1, max_size=8),
    room=st.floats(0.05, 2.0),
    sides=st.tuples(st.sampled_from([-1.0, 1.0]), st.sampled_from([-1.0, 1.0]),
                    st.sampled_from([-1.0, 1.0])),
)
def test_no_holes_and_no_unions_is_the_plain_call(origin, dirs, room, sides) -> None:
    d = np.asarray(dirs, dtype=float)
    norm = np.linalg.norm(d, axis=1)
    d = d[norm > 1e-3] / norm[norm > 1e-3, None]
    if not len(d):
        d = PLUS_X
    prims = [MAIN, LATERAL, Plane([0.0, 0.0, -0.5], [0.0, 0.0, 1.0])]
    o = np.asarray(origin, dtype=float)
    r = np.full(len(d), room)
    t, which = first_exits(prims, list(sides), o, d, r)
    for kw in (
        {"holes": None, "unions": None},
        {"holes": None, "hole_radius": 0.05, "unions": None, "union_margin": 0.0},
        {"holes": [None, None, None], "hole_radius": 0.05, "unions": [[], [], []]},
    ):
        t2, which2 = first_exits(prims, list(sides), o, d, r, **kw)
        np.testing.assert_array_equal(t2, t)
        np.testing.assert_array_equal(which2, which)
    # a hole at every predicted contact: none of them is predicted again
    hit = which >= 0
    if np.any(hit):
        x = o + np.where(hit, t, 0.0)[:, None] * d
        holes = [cKDTree(x[hit & (which == k)]) if np.any(hit & (which == k)) else None
                 for k in range(3)]
        t3, _ = first_exits(prims, list(sides), o, d, r, holes=holes, hole_radius=1e-6)
        assert np.all(t3[hit] > t[hit])
