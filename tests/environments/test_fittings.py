"""The fittings library: every family draws valid, reachable environments within its ranges."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from env_cases import probe_touch_labels
from hypothesis import example, given, settings
from hypothesis import strategies as st

from tactile_opt.environments import (
    FITTING_FAMILIES,
    MIN_REACH_FRACTION,
    check_environment,
    dumps,
    fitting,
    get,
    loads,
)
from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.geometry import Cone, Cylinder, EllipticCylinder, Sphere, Torus

#: The kinds each family is made of (only mapped kinds).
KINDS = {
    "reducer": {"cylinder", "cone"},
    "eccentric_reducer": {"cylinder", "cone"},
    "elbow45": {"cylinder", "torus"},
    "elbow90": {"cylinder", "torus"},
    "tee": {"cylinder"},
    "wye": {"cylinder"},
    "oval_casing": {"elliptic_cylinder"},
    "washout": {"cylinder", "sphere"},
}


def test_every_family_is_listed() -> None:
    assert set(FITTING_FAMILIES) == set(KINDS)


@settings(max_examples=5, deadline=None)
@given(family=st.sampled_from(sorted(FITTING_FAMILIES)), seed=st.integers(0, 10**6))
@example(family="tee", seed=116620)  # a branch touched by 4 % of random paths
def test_a_random_draw_is_reachable_and_every_wall_is_touched(family: str, seed: int) -> None:
    env = fitting(family, seed)
    assert {s.primitive.kind for s in env.walls} == KINDS[family]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no wall under the reach threshold
        report = check_environment(env, n_paths=1000)  # no construction surface leaks
    assert min(report.walls.values()) >= MIN_REACH_FRACTION
    # enough random paths that a wall touched by a fraction f of the check's paths is missed
    # with probability < 1e-6, at half that rate (the probe's paths turn away from the wall
    # just touched; a tee's branch, f = 0.07, got 0 touches in 80 paths in 4 of 10 seeds)
    rate = 0.5 * min(report.walls.values())
    n_paths = max(80, math.ceil(math.log(1e-6) / math.log1p(-rate)))
    labels = probe_touch_labels(env, n_paths, seed=seed, restart_every=8)
    assert set(labels) == {s.label for s in env.walls}


@pytest.mark.parametrize("family", sorted(FITTING_FAMILIES))
def test_draws_are_seeded_and_round_trip(family: str) -> None:
    a, b = fitting(family, 5), fitting(family, 5)
    assert a.name == f"{family}@5" and dumps(a) == dumps(b)
    assert dumps(fitting(family, 6)) != dumps(a)
    back = loads(dumps(a))
    rng = np.random.default_rng(0)
    o = np.repeat(a.start[None], 300, 0)
    d = rng.normal(size=(300, 3))
    np.testing.assert_allclose(back.cast_rays(o, d).t, a.cast_rays(o, d).t, atol=1e-9)
    assert fitting(family, np.random.default_rng(1)).name == family


def _dims(env) -> dict[str, float]:
    walls = {s.label: s.primitive for s in env.walls}
    out = {}
    for lab, p in walls.items():
        if isinstance(p, Cylinder | Sphere):
            out[lab] = p.radius
        elif isinstance(p, Cone):
            out["half_angle"] = p.half_angle
        elif isinstance(p, Torus):
            out["bend_ratio"] = p.major_radius / (2 * p.minor_radius)
            out["tube"] = p.minor_radius
        elif isinstance(p, EllipticCylinder):
            mean = 0.5 * (p.semi_major + p.semi_minor)
            out["mean"], out["ovality"] = mean, (p.semi_major - p.semi_minor) / mean
    return out


@pytest.mark.parametrize("seed", range(0, 30, 7))
def test_dimensions_stay_in_the_documented_ranges(seed: int) -> None:
    red = _dims(fitting("reducer", seed))
    assert 0.1 <= red["big_pipe"] <= 0.2 and 0.55 <= red["small_pipe"] / red["big_pipe"] <= 0.85
    assert math.radians(4.5) < red["half_angle"] < math.radians(18.5)
    for fam in ("elbow45", "elbow90"):
        elbow = _dims(fitting(fam, seed))
        assert 1.0 <= elbow["bend_ratio"] <= 1.5 and 0.1 <= elbow["tube"] <= 0.2
    for fam in ("tee", "wye"):
        br = _dims(fitting(fam, seed))
        assert 0.1 <= br["run"] <= 0.2 and 0.5 <= br["branch"] / br["run"] <= 1.0
    oval = _dims(fitting("oval_casing", seed))
    assert 0.1 <= oval["mean"] <= 0.2 and 0.02 <= oval["ovality"] <= 0.10
    wash = _dims(fitting("washout", seed))
    assert 1.3 <= wash["cavity"] / wash["bore"] <= 1.8 and wash["cavity"] <= 0.3
    ecc = fitting("eccentric_reducer", seed)
    big, small = ecc.surface_spec("big_pipe").primitive, ecc.surface_spec("small_pipe").primitive
    # flat on one side: both bores touch the plane x = -R
    assert small.point[0] - small.radius == pytest.approx(big.point[0] - big.radius, abs=1e-12)


def test_wye_angles_span_their_range() -> None:
    angles = []
    for seed in range(40):
        branch = fitting("wye", seed).surface_spec("branch").primitive
        angles.append(math.degrees(math.acos(-branch.axis[2])))
    assert 30 <= min(angles) < 35 and 55 < max(angles) <= 60
    tee = fitting("tee", 3).surface_spec("branch").primitive
    assert abs(tee.axis[2]) < 1e-12


def test_names_seeds_and_cli_spellings() -> None:
    assert get("reducer@7").name == "reducer@7"
    assert get("eccentric-reducer", seed=3).name == "eccentric_reducer@3"
    assert get("elbow90").name == "elbow90@0"
    with pytest.raises(UnknownNameError, match=r"unknown fitting family 'elbow'; valid: .*elbow45"):
        fitting("elbow", 0)
    with pytest.raises(InvalidInputError, match=r"the seed after '@' must be an integer >= 0"):
        get("tee@x")
    with pytest.raises(InvalidInputError, match=r"fitting seed must be >= 0, got -1"):
        fitting("tee", -1)
    with pytest.raises(InvalidInputError, match=r"rng_or_seed must be an int or a numpy Generator"):
        fitting("tee", 1.5)
