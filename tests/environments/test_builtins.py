"""The built-in environments have the paper's dimensions and a consistent free space."""

from __future__ import annotations

import math

import numpy as np
import pytest
from env_cases import legacy

from tactile_opt.environments import ENVIRONMENTS, generic, get, junction, junction_length, lab_tank
from tactile_opt.errors import UnknownNameError
from tactile_opt.geometry import Cylinder, Plane, Sphere


def test_junction_dimensions_are_the_papers() -> None:
    env = junction()
    truth = env.ground_truth
    assert set(truth) == {"main_bore", "lateral_bore"}
    main, lateral = truth["main_bore"], truth["lateral_bore"]
    assert isinstance(main, Cylinder) and isinstance(lateral, Cylinder)
    assert 2 * main.radius == pytest.approx(0.23)
    assert 2 * lateral.radius == pytest.approx(0.18)
    angle = math.degrees(math.acos(abs(float(main.axis @ lateral.axis))))
    assert angle == pytest.approx(5.0)
    # the paper: "approximately 203 cm long"
    assert junction_length(main.radius, lateral.radius, math.radians(5.0)) == pytest.approx(
        2.03, abs=0.05
    )


def test_lateral_wall_appears_where_the_geometry_says() -> None:
    env = junction()
    emerge = (0.115 - 0.09) / math.tan(math.radians(5.0))  # 0.286 m below the kick-off
    for depth, expected in [(emerge - 0.05, "main_bore"), (emerge + 0.3, "lateral_bore")]:
        # a horizontal ray from the main axis towards the lateral (+x)
        hits = env.cast_rays([[0.0, 0.0, -depth]], [[1.0, 0.0, 0.0]])
        assert hits.labels[0] == expected
    # away from the lateral (-x) the wall is always the main bore, at its radius
    hits = env.cast_rays([[0.0, 0.0, -1.0]], [[-1.0, 0.0, 0.0]])
    assert hits.labels[0] == "main_bore"
    assert hits.t[0] == pytest.approx(0.115, abs=1e-12)


@pytest.mark.parametrize("name", sorted(ENVIRONMENTS))
def test_every_wall_is_reachable_and_start_is_free(name: str) -> None:
    env = get(name)
    assert env.contains(env.start[None])[0]
    assert env.workspace.contains(env.start[None])[0]
    rng = np.random.default_rng(0)
    d = rng.normal(size=(500, 3))
    hits = env.cast_rays(np.repeat(env.start[None], 500, 0), d)
    labels = {lab for lab in hits.labels if lab is not None}
    # construction surfaces never bound the free space
    assert labels <= set(env.ground_truth)
    on = hits.points[hits.hit]
    assert np.all(np.abs(env.signed_distance(on)) < 1e-9)


def test_generic_is_sphere_cylinder_plane_with_tangency() -> None:
    env = generic()
    truth = env.ground_truth
    body, cap, top = truth["body"], truth["cap"], truth["top"]
    assert isinstance(body, Cylinder) and isinstance(cap, Sphere) and isinstance(top, Plane)
    assert cap.radius == body.radius  # tangent: same radius, centre on the axis
    off_axis = (cap.center - body.point) - ((cap.center - body.point) @ body.axis) * body.axis
    assert np.linalg.norm(off_axis) == 0.0
    # every wall is touched by rays from the start
    rng = np.random.default_rng(1)
    d = rng.normal(size=(400, 3))
    hits = env.cast_rays(np.repeat(env.start[None], 400, 0), d)
    assert {"body", "cap", "top"} <= set(hits.labels[hits.hit])
    reach = env.workspace.contains(hits.points[hits.hit])
    assert reach.all()


def test_lab_tank_fits_the_fixed_arm() -> None:
    env = lab_tank()
    assert env.workspace.stroke == 0.0
    rng = np.random.default_rng(2)
    d = rng.normal(size=(2000, 3))
    hits = env.cast_rays(np.repeat(env.start[None], 2000, 0), d)
    reachable = hits.hit & env.workspace.contains(np.nan_to_num(hits.points))
    labels = set(hits.labels[reachable])
    assert {"main_bore", "lateral_bore"} <= labels


def test_unknown_environment_lists_the_valid_names() -> None:
    with pytest.raises(UnknownNameError, match="unknown environment 'junktion'; valid: .*junction"):
        get("junktion")


def test_lab_tank_dash_alias() -> None:
    assert get("lab-tank").name == "lab_tank"


def _variants(env):
    """The built-in, and the variants the studies derive from it."""
    bore = "main_bore" if "main_bore" in env.labels else "body"
    return {
        "plain": lambda e: e,
        "irregular": lambda e: e.with_irregular_walls(0.01, seed=4),
        "elliptic": lambda e: e.with_elliptic_bore(bore, 0.5),
        "eroded": lambda e: e.eroded(0.004),
    }


@pytest.mark.parametrize("variant", ["plain", "irregular", "elliptic", "eroded"])
@pytest.mark.parametrize("name", sorted(ENVIRONMENTS))
def test_sections_give_the_same_casts_as_the_old_cut_planes(name: str, variant: str) -> None:
    # the built-ins now use finite sections; their geometry, and so every existing result,
    # is that of the explicit cut planes they were written with before
    new = get(name)
    make = _variants(new)[variant]
    a, b = make(new), make(legacy(new))
    rng = np.random.default_rng(abs(hash((name, variant))) % 2**32)
    n = 600 if variant == "irregular" else 4000
    lo, hi = new.workspace.bounds()
    o = rng.uniform(lo, hi, (n, 3))
    d = rng.normal(size=(n, 3))
    ha, hb = a.cast_rays(o, d), b.cast_rays(o, d)
    np.testing.assert_array_equal(ha.hit, hb.hit)
    np.testing.assert_allclose(ha.t[ha.hit], hb.t[hb.hit], rtol=0, atol=1e-12)
    # the old cut planes are the sections' cuts (the elliptic generic bore pokes out of the
    # cap's sphere, so rays from outside the free space do meet its cut, under either name)
    renamed = {"equator": "body__start", "lateral_cut": "lateral_bore__start"}
    np.testing.assert_array_equal(ha.labels, [renamed.get(x, x) for x in hb.labels])
    np.testing.assert_allclose(ha.normals[ha.hit], hb.normals[hb.hit], atol=1e-12)
    np.testing.assert_array_equal(a.contains(o), b.contains(o))
    # arcs about the bore axis and about random axes
    c = o + 0.05 * rng.normal(size=(n, 3))
    axes = rng.normal(size=(n, 3))
    ok = np.linalg.norm(np.cross(o - c, axes), axis=1) > 1e-3
    aa, ab = a.cast_arcs(o[ok], c[ok], axes[ok]), b.cast_arcs(o[ok], c[ok], axes[ok])
    np.testing.assert_allclose(aa.angle[aa.hit], ab.angle[ab.hit], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(aa.labels, [renamed.get(x, x) for x in ab.labels])
