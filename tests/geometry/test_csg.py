"""CSG solids: membership, composed distances, exact ray and arc casting."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_cases import (
    MAIN_RADIUS,
    SPLIT_SOLIDS,
    examples,
    generic_solid,
    junction_solid,
    points3,
    unit3,
)
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from tactile_opt.errors import DegenerateError, InvalidInputError, UnknownNameError
from tactile_opt.geometry import Cone, Cylinder, EllipticCylinder, Plane, Sphere, Torus
from tactile_opt.geometry.csg import (
    ArcHits,
    Complement,
    Difference,
    Intersection,
    Leaf,
    RayHits,
    Union,
    complement,
    difference,
    intersection,
    leaf,
    union,
)

#: A hit must lie on its wall to this accuracy [m] (the roots are closed form or polished).
WALL_TOL = 1e-9
#: Dense sampling step along paths [m]: fine enough to see any interval of the test solids
#: (smallest feature ~ 1 cm) while keeping each example cheap.
DENSE_STEP = 5e-4
#: Samples this close to a hit [m] are skipped: membership there is decided by rounding.
GUARD = 1e-7

JUNCTION = junction_solid()
GENERIC = generic_solid()
SHELL = difference(leaf(Sphere([0, 0, 0], 0.25), "outer"), leaf(Sphere([0.02, 0, 0], 0.1), "hole"))
ELLIPTIC = intersection(
    leaf(EllipticCylinder.from_eccentricity([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.115, 0.5), "bore"),
    complement(leaf(Torus([0, 0, 0.1], [0, 0, 1], 0.12, 0.04), "ring")),
    leaf(Plane([0, 0, 0.3], [0, 0, 1]), "top"),
    complement(leaf(Cone([0, 0, -0.2], [0, 0, 1], 0.3), "spike")),
)
SOLIDS = {"junction": JUNCTION, "generic": GENERIC, "shell": SHELL, "elliptic": ELLIPTIC}
solid_names = st.sampled_from(sorted(SOLIDS))


def _leaf_distance(solid, leaf_index, points):
    out = np.full(points.shape[0], np.nan)
    for k, lf in enumerate(solid.leaves):
        sel = leaf_index == k
        out[sel] = lf.surface.signed_distance(points[sel])
    return out


def _lies_in_a_wall(solid, points):
    """Whether the sampled path lies in some leaf's surface (within rounding): membership *on*
    a wall is decided by rounding, so such a path has no defined first crossing to check."""
    return any(np.max(np.abs(lf.surface.signed_distance(points))) < 1e-9 for lf in solid.leaves)


def _check_first_along(solid, path_points, s_hit, s_max, step_scale):
    """Membership is constant on (GUARD, s_hit - GUARD) and, if hit, differs just after."""
    s_end = s_hit if np.isfinite(s_hit) else s_max
    n = max(int(s_end * step_scale / DENSE_STEP), 2)
    guard = GUARD / step_scale
    s = np.linspace(guard, s_end - guard, n)
    if s_end <= 2 * guard:
        return
    inside = solid.contains(path_points(s))
    assert np.all(inside == inside[0]), "membership changes before the reported hit"
    if np.isfinite(s_hit):
        after = solid.contains(path_points(np.array([s_hit + guard])))[0]
        before = solid.contains(path_points(np.array([guard])))[0]
        # a hit is a change of membership unless another wall is crossed within the guard
        if after == before:
            nearby = solid.contains(path_points(np.array([s_hit + 1e3 * guard])))[0]
            assert nearby != before


@settings(max_examples=examples(60), deadline=None)
@given(name=solid_names, origin=points3, direction=unit3)
# found by --hypothesis-seed=38: a start on the seam of the sphere and the cylinder (5e-14 m
# outside both), the crossing at t = 5e-14 is merged with the start
@example(name="generic", origin=np.array([1e-07, 0.1, 0.0]), direction=np.array([0.0, -1.0, 0.0]))
# found by a default-profile run: down the spike's axis onto its apex, a double root that a
# rounded positive discriminant split by 2e-8 m
@example(name="elliptic", origin=np.array([0.0, 0.0, 0.125]), direction=np.array([0.0, 0.0, -1.0]))
def test_ray_hit_is_on_the_wall_and_first(name, origin, direction):
    solid = SOLIDS[name]
    assume(not _lies_in_a_wall(solid, origin + np.linspace(0, 3, 16)[:, None] * direction))
    hits = solid.cast_rays(origin, direction, max_distance=3.0)
    assert isinstance(hits, RayHits) and len(hits) == 1
    if hits.hit[0]:
        d = _leaf_distance(solid, hits.leaf_index, hits.points)
        assert abs(d[0]) < WALL_TOL
        assert hits.labels[0] == solid.labels[hits.leaf_index[0]]
        np.testing.assert_allclose(hits.points[0], origin + hits.t[0] * direction, atol=1e-12)
        assert 0.0 < hits.t[0] <= 3.0
        # outward normal of the solid: leaving (start inside) n·d >= 0, entering n·d <= 0
        n = hits.normals[0]
        assert abs(np.linalg.norm(n) - 1.0) < 1e-12
        start_inside = solid.contains(origin + GUARD * direction)[0]
        assert (n @ direction >= -1e-12) if start_inside else (n @ direction <= 1e-12)
    else:
        assert hits.t[0] == np.inf and hits.leaf_index[0] == -1 and hits.labels[0] is None
        assert np.all(np.isnan(hits.points[0])) and np.all(np.isnan(hits.normals[0]))
    _check_first_along(
        solid, lambda s: origin + s[:, None] * direction, hits.t[0], 3.0, step_scale=1.0
    )


@settings(max_examples=examples(40), deadline=None)
@given(name=solid_names, start=points3, center=points3, axis=unit3)
# found by --hypothesis-seed=107: starts on the generic shape's seam, the arc leaving them along
# (tangent to) the cylinder and the sphere: the near-double roots there are merged with the start
@example(
    name="generic",
    start=np.array([-0.1, 1e-09, 0.0]),
    center=np.array([0.2563901125969225, -0.09765625, 0.0]),
    axis=np.array([-0.36337005430631153, 0.9316448913794506, 0.0]),
)
@example(
    name="generic",
    start=np.array([-0.1, 0.0, 1e-09]),
    center=np.array([-0.125, -0.010350006933107503, 0.0]),
    axis=np.array([0.0, 1.0, 0.0]),
)
def test_arc_hit_is_on_the_wall_and_first(name, start, center, axis):
    solid = SOLIDS[name]
    q = start - center
    radial = q - (q @ axis) * axis
    radius = float(np.linalg.norm(radial))
    if radius < 1e-3:
        return
    hits = solid.cast_arcs(start, center, axis)
    assert isinstance(hits, ArcHits)
    assert hits.radius[0] == pytest.approx(radius, rel=1e-12)
    e1 = radial / radius
    e2 = np.cross(axis, e1)
    foot = start - radial

    def along(theta):
        return foot + radius * (np.cos(theta)[:, None] * e1 + np.sin(theta)[:, None] * e2)

    assume(not _lies_in_a_wall(solid, along(np.linspace(0, 2 * np.pi, 16))))

    if hits.hit[0]:
        d = _leaf_distance(solid, hits.leaf_index, hits.points)
        assert abs(d[0]) < WALL_TOL
        assert 0.0 < hits.angle[0] <= 2 * np.pi
        assert hits.arc_length[0] == pytest.approx(hits.angle[0] * radius, rel=1e-12)
        np.testing.assert_allclose(hits.points[0], along(hits.angle[:1])[0], atol=1e-12)
        tangent = np.cross(axis, hits.points[0] - foot)
        start_inside = solid.contains(along(np.array([GUARD / radius])))[0]
        n = hits.normals[0]
        assert (n @ tangent >= -1e-9) if start_inside else (n @ tangent <= 1e-9)
    else:
        assert hits.angle[0] == np.inf and hits.arc_length[0] == np.inf
    _check_first_along(solid, along, hits.angle[0], 2 * np.pi, step_scale=radius)


def test_right_handed_rotation_and_max_angle():
    bore = leaf(Cylinder([0, 0, 0], [0, 0, 1], 1.0), "bore")
    wall = intersection(bore, leaf(Plane([0, 0, 0], [0, 1, 0]), "wall"))  # y < 0 half
    # start at -y; rotating about +z moves it towards +x first, reaching y = 0 after π/2
    hits = wall.cast_arcs([0, -0.5, 0], [0, 0, 0], [0, 0, 1])
    assert hits.angle[0] == pytest.approx(np.pi / 2, abs=1e-12)
    np.testing.assert_allclose(hits.points[0], [0.5, 0, 0], atol=1e-12)
    assert hits.labels[0] == "wall"
    miss = wall.cast_arcs([0, -0.5, 0], [0, 0, 0], [0, 0, 1], max_angle=1.5)
    assert not miss.hit[0]


def test_batched_rays_match_single_rays():
    rng = np.random.default_rng(7)
    o = rng.uniform(-0.05, 0.05, (50, 3))
    d = rng.normal(size=(50, 3))
    batch = JUNCTION.cast_rays(o, d)
    for i in range(0, 50, 7):
        single = JUNCTION.cast_rays(o[i], d[i])
        assert single.t[0] == batch.t[i] and single.labels[0] == batch.labels[i]


def test_max_distance_per_ray():
    o = np.zeros((3, 3))
    d = np.tile([1.0, 0, 0], (3, 1))
    hits = JUNCTION.cast_rays(o, d, max_distance=[0.05, MAIN_RADIUS, 1.0])
    assert hits.hit.tolist() == [False, True, True]
    assert hits.t[1] == pytest.approx(MAIN_RADIUS, abs=1e-15)


def test_lateral_wall_inside_the_main_bore_is_skipped():
    # at z = 0.5 the lateral bore's section is an ellipse centred 0.5 tan 5° along +x with
    # semi-axis 0.09 / cos 5° along x: it pokes out of the main bore on +x only
    hits = JUNCTION.cast_rays([[0, 0, 0.5], [0, 0, 0.5]], [[1, 0, 0], [-1, 0, 0]])
    shift = 0.5 * np.tan(np.deg2rad(5.0))
    half = 0.09 / np.cos(np.deg2rad(5.0))
    assert hits.labels.tolist() == ["lateral", "main"]
    assert hits.t[0] == pytest.approx(shift + half, abs=1e-12)
    assert shift - half > -MAIN_RADIUS  # the lateral wall on -x lies inside the main bore
    assert hits.t[1] == pytest.approx(MAIN_RADIUS, abs=1e-12)


def test_difference_normals_point_out_of_the_shell():
    # from inside the shell towards the hole: exit through the hole's wall, normal into the hole
    hits = SHELL.cast_rays([[0.2, 0, 0]], [[-1, 0, 0]])
    assert hits.labels[0] == "hole"
    assert hits.t[0] == pytest.approx(0.08, abs=1e-12)
    np.testing.assert_allclose(hits.normals[0], [-1, 0, 0], atol=1e-12)
    # from inside the hole (outside the solid): enter the shell, normal against the ray
    inner = SHELL.cast_rays([[0.02, 0, 0]], [[1, 0, 0]])
    np.testing.assert_allclose(inner.normals[0], [-1, 0, 0], atol=1e-12)
    assert inner.labels[0] == "hole"


def test_tangent_touch_is_not_a_hit():
    ball = leaf(Sphere([0, 0, 0], 1.0), "ball")
    box = intersection(complement(ball), leaf(Plane([0, 0, 3], [0, 0, 1]), "lid"))
    hits = box.cast_rays([[-2.0, 0, 1.0]], [[1.0, 0, 0]], max_distance=4.0)
    assert not hits.hit[0]


@settings(max_examples=examples(80), deadline=None)
@given(name=solid_names, point=points3)
# found by random search: a subnormal offset from the elliptic bore's major axis (inside the
# ellipse) made the bore's distance NaN (the foot point divided 0 by 0), and NaN won the max
@example(name="elliptic", point=np.array([0.015625, 5e-324, 0.0]))
def test_signed_distance_agrees_with_membership_and_min_max(name, point):
    solid = SOLIDS[name]
    sd = solid.signed_distance(point)[0]
    per_leaf = np.array([lf.surface.signed_distance(point)[0] for lf in solid.leaves])
    if np.min(np.abs(per_leaf)) > 1e-12:
        assert (sd < 0) == solid.contains(point)[0]
    assert np.any(np.isclose(abs(sd), np.abs(per_leaf), rtol=0, atol=1e-15))


@pytest.mark.parametrize("offset", [5e-324, 1e-300, 1e-20, 1e-12, 1e-8])
def test_elliptic_bore_distance_is_continuous_at_its_major_axis(offset):
    # inside the ellipse near its major axis the foot point lies off the axis (up to the
    # evolute's cusp at x = (a² - b²) / a ≈ 0.031 m); a signed distance is 1-Lipschitz, so
    # moving `offset` off the axis changes it by at most `offset` (plus rounding)
    bore = ELLIPTIC.leaf("bore").surface
    on_axis = np.array([[x, 0.0, 0.0] for x in (0.0, 0.015625, 0.02, 0.03, -0.03)])
    expected = bore.signed_distance(on_axis)
    for side in (1.0, -1.0):
        d = bore.signed_distance(on_axis + np.array([0.0, side * offset, 0.0]))
        assert np.all(np.isfinite(d))
        np.testing.assert_array_less(np.abs(d - expected), offset + 1e-15)


@settings(max_examples=examples(80), deadline=None)
@given(point=points3, which=st.sampled_from(["union", "intersection", "difference"]))
def test_composed_distance_is_exact_away_from_edges(point, which):
    a = leaf(Sphere([-0.05, 0, 0], 0.12), "a")
    b = leaf(Sphere([0.06, 0.02, 0], 0.1), "b")
    solid = {
        "union": union(a, b),
        "intersection": intersection(a, b),
        "difference": difference(a, b),
    }[which]
    fa, fb = (lf.surface.signed_distance(point)[0] for lf in (a, b))
    expected = {"union": min(fa, fb), "intersection": max(fa, fb), "difference": max(fa, -fb)}
    sd = solid.signed_distance(point)[0]
    assert sd == expected[which]
    # away from edges the exact cast along the gradient reaches the wall at |sd|: the
    # active term's wall is the boundary inside the ball of radius |sd| when the other wall is
    # farther than |sd| (plus a margin covering rounding), so the composition is exact there
    terms = {"union": (fa, fb), "intersection": (fa, fb), "difference": (fa, -fb)}[which]
    active = int(terms[1] == sd and terms[0] != sd)
    other = abs((fa, fb)[1 - active])
    if other - abs(sd) < 1e-3 or abs(sd) < 1e-6:
        return
    gradient = (a, b)[active].surface.normal_at(point)[0]
    if which == "difference" and active == 1:
        gradient = -gradient
    hit = solid.cast_rays(point, -np.sign(sd) * gradient)
    assert hit.hit[0]
    assert hit.t[0] == pytest.approx(abs(sd), abs=1e-9)


def test_structure_and_labels():
    assert JUNCTION.labels == ("main", "lateral", "bottom", "top")
    assert [lf.label for lf in JUNCTION.leaves] == list(JUNCTION.labels)
    assert JUNCTION.leaf("lateral").surface.radius == 0.09
    assert isinstance(JUNCTION, Intersection) and isinstance(JUNCTION.children[0], Union)
    assert isinstance(SHELL, Difference)
    assert isinstance(complement(SHELL), Complement)
    assert complement(SHELL).labels == SHELL.labels
    single = leaf(Sphere([0, 0, 0], 1.0), "s")
    assert union(single) is single and intersection(single) is single
    with pytest.raises(UnknownNameError, match=r"unknown leaf label 'nope'; valid: .*lateral"):
        JUNCTION.leaf("nope")


def test_contains_is_exact_boolean():
    pts = np.array([[0, 0, 0], [0, 0, 1.5], [0.1, 0.0, 0.0], [0.2, 0, 0], [0.0, 0.1, 0]])
    np.testing.assert_array_equal(JUNCTION.contains(pts), [True, False, True, False, True])


S = leaf(Sphere([0, 0, 0], 1.0), "s")
T = leaf(Sphere([1, 0, 0], 1.0), "t")
BAD_BUILD = [
    (lambda: union(), DegenerateError, r"union\(\) needs at least one solid, got none"),
    (lambda: intersection(), DegenerateError, r"intersection\(\) needs at least one solid"),
    (lambda: union(S, S), InvalidInputError, r"duplicate leaf label 's' in CSG tree"),
    (lambda: difference(S, union(T, S)), InvalidInputError, r"duplicate leaf label 's'"),
    (lambda: leaf(Sphere([0, 0, 0], 1.0), ""), InvalidInputError, r"non-empty str, got ''"),
    (lambda: leaf("sphere", "x"), InvalidInputError, r"Primitive or PerturbedSurface, got str"),
    (lambda: union(S, 3), InvalidInputError, r"union argument 1 must be a Solid, got int"),
    (lambda: complement(S.surface), InvalidInputError, r"complement argument must be a Solid"),
]


@pytest.mark.parametrize(("build", "error", "message"), BAD_BUILD)
def test_bad_trees(build, error, message):
    with pytest.raises(error, match=message):
        build()


BAD_CAST = [
    ({"origins": [[np.nan, 0, 0]]}, InvalidInputError, r"origins must be finite; row 0"),
    ({"directions": [[0, 0, 0]]}, DegenerateError, r"directions row 0 has zero length"),
    ({"directions": [[np.inf, 0, 0]]}, InvalidInputError, r"directions must be finite"),
    (
        {"origins": np.zeros((2, 3)), "directions": np.ones((3, 3))},
        InvalidInputError,
        r"row counts must match \(or be 1\), got origins 2, directions 3",
    ),
    ({"origins": np.zeros((2, 2))}, InvalidInputError, r"origins must have shape \(N, 3\)"),
    ({"max_distance": 0.0}, InvalidInputError, r"max_distance must be > 0 \(inf allowed\)"),
    ({"max_distance": np.nan}, InvalidInputError, r"max_distance must be > 0"),
    ({"max_distance": [1.0, 2.0]}, InvalidInputError, r"max_distance must be a scalar or"),
]


@pytest.mark.parametrize(("override", "error", "message"), BAD_CAST)
def test_bad_rays(override, error, message):
    args = {"origins": [[0, 0, 0]], "directions": [[1, 0, 0]]} | override
    max_distance = args.pop("max_distance", np.inf)
    with pytest.raises(error, match=message):
        JUNCTION.cast_rays(args["origins"], args["directions"], max_distance=max_distance)


BAD_ARCS = [
    ({"starts": [0, 0, 0.2]}, DegenerateError, r"arc start row 0 lies on its rotation axis"),
    ({"axes": [0, 0, 0]}, DegenerateError, r"axes row 0 has zero length"),
    ({"centers": [np.nan, 0, 0]}, InvalidInputError, r"centers must be finite"),
    (
        {"starts": np.zeros((2, 3)) + 0.05, "centers": np.zeros((3, 3))},
        InvalidInputError,
        r"got starts 2, centers 3, axes 1",
    ),
    ({"max_angle": -1.0}, InvalidInputError, r"max_angle must be > 0 \(inf allowed\); row 0"),
]


@pytest.mark.parametrize(("override", "error", "message"), BAD_ARCS)
def test_bad_arcs(override, error, message):
    args = {"starts": [0.05, 0, 0], "centers": [0, 0, 0], "axes": [0, 0, 1]} | override
    max_angle = args.pop("max_angle", 2 * np.pi)
    with pytest.raises(error, match=message):
        JUNCTION.cast_arcs(args["starts"], args["centers"], args["axes"], max_angle=max_angle)


def test_results_are_read_only():
    hits = JUNCTION.cast_rays([[0, 0, 0]], [[1, 0, 0]])
    with pytest.raises(ValueError, match="read-only"):
        hits.t[0] = 1.0


def test_leaf_of_every_primitive_kind_casts():
    kinds = [
        Plane([0, 0, 0.1], [0, 0, 1]),
        Sphere([0, 0, 0], 0.2),
        Cylinder([0, 0, 0], [0, 1, 0], 0.2),
        Cone([0, 0, -0.5], [0, 0, 1], 0.5),
        Torus([0.15, 0, 0], [0, 1, 0], 0.15, 0.05),
        EllipticCylinder.from_eccentricity([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.2, 0.5),
    ]
    for k, prim in enumerate(kinds):
        solid = leaf(prim, f"k{k}")
        assert isinstance(solid, Leaf)
        hits = solid.cast_rays([[0, 0, 0]] * 2, [[1, 0, 0], [0, 0, 1]])
        arcs = solid.cast_arcs([[0.01, 0, 0]], [0, 0, 0], [0, 1, 0])
        for h in (hits, arcs):
            sel = h.hit
            assert np.all(np.abs(prim.signed_distance(h.points[sel])) < WALL_TOL)


@settings(max_examples=examples(30), deadline=None)
@given(family=st.sampled_from(sorted(SPLIT_SOLIDS)), seed=st.integers(0, 2**32 - 1))
def test_shared_faces_of_a_union_are_never_touched(family, seed):
    # pieces cut on shared planes (each plane written with a different point of it, so the
    # two pieces' crossings round differently): the free space continues across every cut
    rng = np.random.default_rng(seed)
    solid, cuts, inside = SPLIT_SOLIDS[family](rng)
    assert solid.contains(inside).all()
    d = rng.normal(size=inside.shape)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    for max_distance in (3.0, np.inf):
        hits = solid.cast_rays(inside, d, max_distance=max_distance)
        assert hits.hit.any()
        assert not set(hits.labels[hits.hit]) & cuts
        assert np.all(np.isfinite(hits.t[hits.hit]))
        # every hit is a genuine boundary: the solid on one side of it, not on the other
        p, n = hits.points[hits.hit], hits.normals[hits.hit]
        assert np.all(solid.contains(p - 1e-6 * n)) and not np.any(solid.contains(p + 1e-6 * n))
    # arcs about random axes through points inside
    centres = inside + 0.05 * rng.normal(size=inside.shape)
    axes = rng.normal(size=inside.shape)
    ok = np.linalg.norm(np.cross(inside - centres, axes), axis=1) > 1e-3
    arcs = solid.cast_arcs(inside[ok], centres[ok], axes[ok])
    assert not set(arcs.labels[arcs.hit]) & cuts
    # starts on a shared face, crossing it: inside, and never stopped there
    cut_leaf = next(lf for lf in solid.leaves if lf.label in cuts)
    plane = cut_leaf.surface
    on = inside - ((inside - plane.point) @ plane.normal)[:, None] * plane.normal
    keep = solid.contains(on + 1e-6 * plane.normal) & solid.contains(on - 1e-6 * plane.normal)
    across = solid.cast_rays(on[keep], plane.normal)
    assert not set(across.labels[across.hit]) & cuts


@pytest.mark.parametrize("combine", [union, intersection])
def test_coincident_boundaries_give_one_wall_where_the_solid_ends(combine):
    # two pieces whose boundaries coincide on the plane z = 0.1 (written from different points
    # of it): the solid ends there, so that is a wall, reported once, with the solid's normal
    rng = np.random.default_rng(3)
    a = leaf(Plane([0.3, -0.2, 0.1], [0, 0, 1]), "a")
    b = leaf(Plane([-0.7, 0.4, 0.1], [0, 0, 1]), "b")
    bore = leaf(Cylinder([0, 0, 0], [0, 0, 1], 0.5), "bore")
    solid = intersection(bore, combine(a, b))
    d = rng.normal(size=(500, 3))
    d[:, 2] = np.abs(d[:, 2]) + 0.05  # upwards
    o = rng.uniform(-0.2, 0.2, (500, 3)) * [1, 1, 0]
    hits = solid.cast_rays(o, d / np.linalg.norm(d, axis=1, keepdims=True))
    on_top = hits.labels != "bore"
    assert set(hits.labels[on_top]) <= {"a", "b"} and on_top.sum() > 100
    np.testing.assert_allclose(hits.points[on_top, 2], 0.1, atol=1e-12)
    np.testing.assert_allclose(hits.normals[on_top], np.tile([0, 0, 1.0], (on_top.sum(), 1)))
