"""Tests of tactile_opt.exploration.best_cone: oracle comparisons, degenerate cases, bad input."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tactile_opt.exploration as exploration
from tactile_opt.errors import DegenerateError, InvalidInputError, UnknownNameError
from tactile_opt.exploration import AllowedCone, BestConeSolver, ConeResult, best_cone
from tactile_opt.exploration.best_cone import HEMISPHERE_MARGIN

#: Agreement of two exact methods [rad]: both end on the same closed-form candidate, so they
#: differ by rounding of O(1) formulas (1e-12), with margin for the atan2 evaluation.
EXACT_TOL = 1e-9
#: SLSQP (ftol 1e-14) ends within ~1e-8 of a local optimum's value on these problems; its
#: refined value may exceed the exact one by that much without indicating a solver defect.
REFINE_TOL = 1e-7
#: Rounding allowed when comparing against an evaluated sample (both are O(1) dot products).
ROUND_TOL = 1e-12

KINDS = ("uniform", "hemisphere", "cluster", "clusters", "great_circle", "duplicates")


def _random_unit(rng: np.random.Generator, m: int) -> np.ndarray:
    x = rng.normal(size=(m, 3))
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def make_directions(kind: str, n: int, rng: np.random.Generator) -> np.ndarray:
    """Unit directions of a family of configurations (surrounding, hemispherical, ...)."""
    if kind == "uniform":  # surrounds the origin for n >~ 6
        return _random_unit(rng, n)
    if kind == "hemisphere":  # strictly inside the open hemisphere about a random pole
        pole = _random_unit(rng, 1)[0]
        u = _random_unit(rng, n)
        u *= np.sign(u @ pole)[:, None]
        u += rng.uniform(0.01, 0.5) * pole
        return u / np.linalg.norm(u, axis=1, keepdims=True)
    if kind == "cluster":  # one cluster of angular spread 0.01-1 rad
        c = _random_unit(rng, 1)[0]
        u = c + rng.uniform(0.01, 1.0) * rng.normal(size=(n, 3))
        return u / np.linalg.norm(u, axis=1, keepdims=True)
    if kind == "clusters":  # a few tight clusters (touches on a few walls)
        centres = _random_unit(rng, int(rng.integers(2, 6)))
        u = centres[rng.integers(0, len(centres), n)] + 0.05 * rng.normal(size=(n, 3))
        return u / np.linalg.norm(u, axis=1, keepdims=True)
    if kind == "great_circle":  # exactly on one great circle
        e = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        phi = rng.uniform(0, 2 * np.pi, n)
        return np.outer(np.cos(phi), e[:, 0]) + np.outer(np.sin(phi), e[:, 1])
    if kind == "duplicates":  # few distinct directions, each repeated
        base = _random_unit(rng, max(1, n // 3))
        return base[rng.integers(0, len(base), n)]
    raise AssertionError(kind)


def make_case(seed: int, kind: str, n: int):
    """Origin, points at random distances along the directions, and the directions."""
    rng = np.random.default_rng(seed)
    u = make_directions(kind, n, rng)
    origin = rng.uniform(-1, 1, 3)
    points = origin + rng.uniform(0.05, 2.0, (n, 1)) * u
    u = (points - origin) / np.linalg.norm(points - origin, axis=1, keepdims=True)
    return origin, points, u


def random_allowed(rng: np.random.Generator, min_half_angle: float) -> AllowedCone:
    return AllowedCone(_random_unit(rng, 1)[0], rng.uniform(min_half_angle, np.pi))


def min_angle(u: np.ndarray, n: np.ndarray) -> float:
    return float(np.arctan2(np.linalg.norm(np.cross(u, n), axis=1), u @ n).min())


def check_against_oracle(oracle, origin, points, u, allowed):
    res = best_cone(origin, points, allowed=allowed)
    axis = None if allowed is None else np.asarray(allowed.axis)
    beta = None if allowed is None else allowed.half_angle
    # honest: the reported half-angle is that of the reported direction, which is admissible
    assert np.linalg.norm(res.direction) == pytest.approx(1.0, abs=ROUND_TOL)
    assert res.half_angle == pytest.approx(min_angle(u, res.direction), abs=ROUND_TOL)
    if allowed is not None:
        assert allowed.contains(res.direction)[0]
    # never beaten by a sample, and within sampling resolution of the best one: any admissible
    # direction is within r of a sample (2r inside a cap: step r inward first), and the
    # objective is 1-Lipschitz in the direction
    sampled, _ = oracle.sampled(u, axis, beta)
    slack = oracle.covering_radius * (1 if allowed is None else 2)
    assert res.half_angle >= sampled - ROUND_TOL
    assert res.half_angle <= sampled + slack
    # never beaten by local refinement of the best samples
    assert res.half_angle >= oracle.refined(u, axis, beta) - REFINE_TOL
    return res


def test_covering_radius_matches_sampling_density(sphere_oracle):
    # area per sample 4π/M; a hexagonal cell of that area has circumradius 0.62 sqrt(4π/M)
    cell = np.sqrt(4 * np.pi / len(sphere_oracle.samples))
    assert 0.6 * cell < sphere_oracle.covering_radius < 1.0 * cell


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(KINDS),
    n=st.integers(1, 200),
)
def test_never_beaten_by_sampling(sphere_oracle, seed, kind, n):
    origin, points, u = make_case(seed, kind, n)
    check_against_oracle(sphere_oracle, origin, points, u, None)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(KINDS),
    n=st.integers(1, 200),
)
def test_never_beaten_by_sampling_with_allowed_cone(sphere_oracle, seed, kind, n):
    origin, points, u = make_case(seed, kind, n)
    allowed = random_allowed(np.random.default_rng(seed + 1), 4 * sphere_oracle.covering_radius)
    check_against_oracle(sphere_oracle, origin, points, u, allowed)


@pytest.mark.slow
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(KINDS),
    n=st.integers(1, 200),
    capped=st.booleans(),
)
def test_never_beaten_by_sampling_sweep(sphere_oracle, seed, kind, n, capped):
    origin, points, u = make_case(seed, kind, n)
    rng = np.random.default_rng(seed + 1)
    allowed = random_allowed(rng, 4 * sphere_oracle.covering_radius) if capped else None
    check_against_oracle(sphere_oracle, origin, points, u, allowed)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(("hemisphere", "cluster")),
    n=st.integers(1, 200),
    capped=st.booleans(),
)
def test_socp_and_global_agree_where_both_apply(seed, kind, n, capped):
    origin, points, _ = make_case(seed, kind, n)
    rng = np.random.default_rng(seed + 1)
    allowed = AllowedCone(_random_unit(rng, 1)[0], rng.uniform(0.05, np.pi)) if capped else None
    glob = best_cone(origin, points, allowed=allowed, method="global")
    try:
        socp = best_cone(origin, points, allowed=allowed, method="socp")
        reference = best_cone(origin, points, allowed=allowed, method="socp-cvxpy")
    except DegenerateError:
        # only the global method applies when the cap holds the optimum at <= 90° (t* >= 0),
        # or when a non-convex cap (> 90°) excludes the unconstrained optimum
        assert glob.half_angle <= np.pi / 2 + HEMISPHERE_MARGIN or allowed.half_angle > np.pi / 2
        return
    assert socp.method == reference.method == "socp"
    # the convex optimum (t* < 0) is unique, so the directions agree too; each SOCP answer is
    # polished onto the same closed-form candidate as the global one
    for res in (socp, reference):
        assert res.half_angle == pytest.approx(glob.half_angle, abs=EXACT_TOL)
        np.testing.assert_allclose(res.direction, glob.direction, atol=EXACT_TOL)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), kind=st.sampled_from(KINDS), n=st.integers(1, 60))
def test_invariant_under_rigid_motion_and_distances(seed, kind, n):
    origin, points, _ = make_case(seed, kind, n)
    rng = np.random.default_rng(seed + 2)
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    rot *= np.linalg.det(rot)  # proper rotation
    shift = rng.uniform(-5, 5, 3)
    base = best_cone(origin, points)
    moved = best_cone(rot @ origin + shift, points @ rot.T + shift)
    assert moved.half_angle == pytest.approx(base.half_angle, abs=EXACT_TOL)
    # the distances along the rays do not matter
    stretched = origin + rng.uniform(0.1, 10, (n, 1)) * (points - origin)
    assert best_cone(origin, stretched).half_angle == pytest.approx(base.half_angle, abs=1e-8)


# ---------------------------------------------------------------- degenerate cases


def test_no_points():
    res = best_cone([1, 2, 3], np.empty((0, 3)))
    assert res.method == "degenerate" and res.half_angle == np.pi
    np.testing.assert_array_equal(res.direction, [0, 0, 1])
    assert res.active.size == 0
    res = best_cone([0, 0, 0], [], allowed=AllowedCone([1, 0, 0], 0.2))
    np.testing.assert_array_equal(res.direction, [1, 0, 0])


def test_one_point_gives_the_antipode():
    res = best_cone([0, 0, 0], [[0, 2, 0]])
    np.testing.assert_allclose(res.direction, [0, -1, 0], atol=ROUND_TOL)
    assert res.half_angle == pytest.approx(np.pi)
    assert res.method == "degenerate" and res.active.tolist() == [0]


def test_one_point_with_the_antipode_excluded_gives_the_boundary():
    # allowed: within 30° of +x; the point at +y. Optimum: the boundary point tilted to -y.
    beta = np.radians(30)
    res = best_cone([0, 0, 0], [[0, 1, 0]], allowed=AllowedCone([1, 0, 0], beta))
    np.testing.assert_allclose(res.direction, [np.cos(beta), -np.sin(beta), 0], atol=1e-12)
    assert res.half_angle == pytest.approx(np.pi / 2 + beta)


def test_two_points_bisector():
    a = np.radians(50)
    res = best_cone([0, 0, 0], [[1, 0, 0], [np.cos(a), np.sin(a), 0]])
    np.testing.assert_allclose(res.direction, -np.array([np.cos(a / 2), np.sin(a / 2), 0]),
                               atol=1e-12)
    assert res.half_angle == pytest.approx(np.pi - a / 2)
    assert res.active.tolist() == [0, 1]


def test_two_antipodal_points():
    res = best_cone([0, 0, 0], [[0, 0, 1], [0, 0, -3]])
    assert res.half_angle == pytest.approx(np.pi / 2)
    assert abs(res.direction[2]) < 1e-12
    res = best_cone([0, 0, 0], [[0, 0, 1], [0, 0, -3]], allowed=AllowedCone([1, 0, 0.1], 0.2))
    assert res.half_angle == pytest.approx(np.pi / 2)
    assert AllowedCone([1, 0, 0.1], 0.2).contains(res.direction)[0]


@pytest.mark.parametrize("n", [3, 4, 7, 50])
def test_points_on_a_great_circle_surrounding(n):
    phi = 2 * np.pi * np.arange(n) / n
    pts = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(n)])
    res = best_cone([0, 0, 0], pts)
    assert res.half_angle == pytest.approx(np.pi / 2, abs=EXACT_TOL)
    np.testing.assert_allclose(np.abs(res.direction), [0, 0, 1], atol=1e-9)
    assert res.active.size == n


def test_three_points_on_a_small_circle():
    z = 0.3
    phi = np.radians([0, 100, 220])
    r = np.sqrt(1 - z * z)
    pts = np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(3, z)])
    res = best_cone([0, 0, 0], pts)
    np.testing.assert_allclose(res.direction, [0, 0, -1], atol=1e-9)
    assert res.half_angle == pytest.approx(np.arccos(-z))


def test_duplicates_do_not_change_the_answer_and_are_all_active():
    rng = np.random.default_rng(3)
    u = _random_unit(rng, 12)
    res = best_cone([0, 0, 0], u)
    dup = best_cone([0, 0, 0], np.concatenate([u, 2 * u]))
    assert dup.half_angle == pytest.approx(res.half_angle, abs=EXACT_TOL)
    assert set(dup.active.tolist()) == set(res.active.tolist()) | {
        i + 12 for i in res.active.tolist()
    }


def test_regular_polyhedra():
    tetra = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    res = best_cone([0, 0, 0], tetra)
    assert res.half_angle == pytest.approx(np.arccos(1 / 3))
    assert res.active.size == 3 and res.method == "global"
    octa = np.concatenate([np.eye(3), -np.eye(3)])
    res = best_cone([0, 0, 0], octa)
    assert res.half_angle == pytest.approx(np.arccos(1 / np.sqrt(3)))
    np.testing.assert_allclose(np.abs(res.direction), np.full(3, 1 / np.sqrt(3)), atol=1e-9)


def test_edge_optimum_is_found_not_just_voronoi_vertices():
    # two nearly antipodal directions set the optimum (-z); the other two are far from it
    pts = np.array([[1, 0, 0.05], [-1, 0, 0.05], [0, 0.3, 1], [0, -0.3, 1.0]])
    res = best_cone([0, 0, 0], pts, method="global")
    np.testing.assert_allclose(res.direction, [0, 0, -1], atol=1e-12)
    assert res.active.tolist() == [0, 1]
    # every Voronoi vertex (hull facet normal) is strictly worse
    from scipy.spatial import ConvexHull

    u = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    normals = ConvexHull(u).equations[:, :3]
    vertex_best = max(min_angle(u, n / np.linalg.norm(n)) for n in normals)
    assert vertex_best < res.half_angle - 0.01


def test_surrounding_answer_from_auto_is_global():
    res = best_cone([0, 0, 0], _random_unit(np.random.default_rng(0), 100))
    assert res.method == "global"


# ---------------------------------------------------------------- solver reuse and silence


def test_solver_reuses_its_compiled_problems():
    solver = BestConeSolver()
    rng = np.random.default_rng(0)
    for n in (9, 12, 16):
        solver.solve([0, 0, 0], np.abs(_random_unit(rng, n)), method="socp-cvxpy")
    assert solver.built == ((16, False),)
    solver.solve([0, 0, 0], np.abs(_random_unit(rng, 5)), AllowedCone([-1, -1, -1], 1.0),
                 method="socp-cvxpy")
    assert solver.built == ((8, True), (16, False))
    prob = solver._problems[(16, False)].problem
    assert prob.is_dpp()
    solver.solve([0, 0, 0], np.abs(_random_unit(rng, 10)), method="socp-cvxpy")
    assert solver._problems[(16, False)].problem is prob


@pytest.mark.parametrize("method", ["socp", "socp-cvxpy", "global"])
def test_solver_is_silent(capfd, method):
    pts = np.abs(_random_unit(np.random.default_rng(1), 20))
    BestConeSolver().solve([0, 0, 0], pts, AllowedCone([-1, -1, -1], 0.5), method=method)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_import_does_not_load_cvxpy_or_scipy_spatial():
    code = (
        "import sys, tactile_opt.exploration;"
        "assert 'cvxpy' not in sys.modules and 'scipy.spatial' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_public_names_exist():
    for name in exploration.__all__:
        assert hasattr(exploration, name)


# ---------------------------------------------------------------- bad input

BAD_CALLS = [
    ({"origin": [0, 0]}, InvalidInputError, r"origin must have shape \(3,\)"),
    ({"origin": [0, np.nan, 0]}, InvalidInputError, "origin must be finite"),
    ({"points": [[1, 2]]}, InvalidInputError, r"points must have shape \(N, 3\)"),
    ({"points": [[1, 2, 3], [np.inf, 0, 0]]}, InvalidInputError, "row 1"),
    ({"points": [[1, 0, 0], [0, 0, 0]]}, DegenerateError, "row 1 coincides with the origin"),
    ({"points": "abc"}, InvalidInputError, "points must be numeric"),
    ({"allowed": (0, 0, 1)}, InvalidInputError, "allowed must be an AllowedCone"),
    ({"method": "newton"}, UnknownNameError, "valid: auto, global, socp, socp-cvxpy"),
    (
        {"points": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
         "method": "socp"},
        DegenerateError,
        "not in an open hemisphere",
    ),
    (
        {"points": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
         "method": "socp-cvxpy"},
        DegenerateError,
        "not in an open hemisphere",
    ),
]


@pytest.mark.parametrize(("kwargs", "error", "match"), BAD_CALLS)
def test_bad_input(kwargs, error, match):
    args = {"origin": [0, 0, 0], "points": [[1, 0, 0]]} | kwargs
    with pytest.raises(error, match=match):
        best_cone(args.pop("origin"), args.pop("points"), **args)


BAD_ALLOWED = [
    ([0, 0, 0], 1.0, DegenerateError, "AllowedCone axis must be non-zero"),
    ([0, 0], 1.0, InvalidInputError, r"AllowedCone axis must have shape \(3,\)"),
    ([0, 0, 1], 0.0, InvalidInputError, r"half_angle must be in \(0, pi\]"),
    ([0, 0, 1], -1.0, InvalidInputError, r"half_angle must be in \(0, pi\]"),
    ([0, 0, 1], 3.5, InvalidInputError, r"half_angle must be in \(0, pi\]"),
    ([0, 0, 1], np.nan, InvalidInputError, "half_angle must be finite"),
    ([0, 0, 1], "wide", InvalidInputError, "half_angle must be a number"),
]


@pytest.mark.parametrize(("axis", "half", "error", "match"), BAD_ALLOWED)
def test_bad_allowed_cone(axis, half, error, match):
    with pytest.raises(error, match=match):
        AllowedCone(axis, half)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"half_angle": 4.0}, InvalidInputError, r"half_angle must be in \[0, pi\]"),
        ({"method": "magic"}, UnknownNameError, "valid: degenerate, global, socp"),
        ({"direction": [0, 0, 0]}, DegenerateError, "direction must be non-zero"),
    ],
)
def test_bad_cone_result(kwargs, error, match):
    args = {"direction": [0, 0, 1], "half_angle": 1.0, "method": "socp"} | kwargs
    with pytest.raises(error, match=match):
        ConeResult(**args)


def test_values_are_read_only():
    res = best_cone([0, 0, 0], [[1, 0, 0], [0, 1, 0]])
    for arr in (res.direction, res.active, AllowedCone([0, 0, 1], 1.0).axis):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0
