"""A sample of every class of bad input of issue 18, pinned with the error it must raise.

Classes: seeds; argument types at the public boundary; values once accepted silently; complex
arrays; overflow. The last tables pin the defects the fuzzers found in the environments, the
map's settings, StudyConfig and the fits' σ estimate (once strict xfails), each with its error.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from fuzz_cases import guarded

from tactile_opt.environments import Environment, IrregularWall, generic, junction, lab_tank
from tactile_opt.errors import (
    ConfigError,
    InvalidInputError,
    TactileOptError,
    TooFewPointsError,
    UnknownNameError,
)
from tactile_opt.exploration import explore
from tactile_opt.exploration.best_cone import best_cone
from tactile_opt.fitting import crb, fit, fit_best
from tactile_opt.geometry import Cylinder, Sphere
from tactile_opt.probing import GeometricProbe
from tactile_opt.segmentation import MapSettings, MapState, segment
from tactile_opt.studies import StudyConfig

ENV = lab_tank()
SPHERE = Sphere([0.1, -0.2, 0.3], 0.1)
POINTS = SPHERE.sample(np.random.default_rng(0), 20, cap_angle=1.2)


class SpyProbe(GeometricProbe):
    """A geometric probe that counts its moves (to show that nothing ran)."""

    moves = 0

    def move_line(self, *args, **kwargs):
        SpyProbe.moves += 1
        return super().move_line(*args, **kwargs)

    def move_arc(self, *args, **kwargs):
        SpyProbe.moves += 1
        return super().move_arc(*args, **kwargs)


SEED = "seed must be an integer >= 0"


@pytest.mark.parametrize(
    ("seed", "message"),
    [(-1, SEED), (1.5, SEED), ("abc", SEED), (math.nan, SEED), (None, SEED), ([1, 2], SEED),
     (True, SEED), (np.float64(3.0), SEED), (2**70 * -1, SEED)],
)  # fmt: skip
def test_seeds_are_refused_before_any_work(seed, message) -> None:
    SpyProbe.moves = 0
    probe = SpyProbe(ENV, rng=np.random.default_rng(0))
    with pytest.raises(InvalidInputError, match=message):
        explore(ENV, "usd", seed=seed, prober=probe, max_touches=3)
    assert SpyProbe.moves == 0


def test_large_and_numpy_integer_seeds_are_seeds() -> None:
    for seed in (np.int64(7), 2**70):
        assert explore(ENV, "usd", seed=seed, max_touches=2).seed == int(seed)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: explore(ENV, noise="0.001"), r"noise \[m\] must be a number in \[0, 0.05\]"),
        (lambda: explore(ENV, max_touches="10"), "max_touches must be an integer >= 1, got '10'"),
        (lambda: explore(ENV, max_touches=10.0), "max_touches must be an integer >= 1, got 10.0"),
        (lambda: explore(ENV, timing="fast"), "timing must be a MotionTimeModel or None"),
        (lambda: explore(ENV, callback=5), "callback must be callable or None, got 5"),
        (lambda: explore(ENV, prober="geometric"), "prober must be a Prober or None"),
        (lambda: explore(ENV, strategy_options=[1, 2]), "strategy_options must be a mapping"),
        (lambda: explore(ENV, strategy_options="spacing"), "strategy_options must be a mapping"),
        (lambda: explore(ENV, strategy_options={1: 2}), "strategy_options keys must be option"),
        (lambda: explore(ENV, strategy=5), "strategy must be a strategy name or a Strategy"),
        (lambda: explore("lab_tank"), "env must be a Environment"),
        (lambda: explore(ENV, "usd", strategy_options={"spacing": "0.04"}),
         "usd option spacing must be a number > 0, got '0.04'"),
        (lambda: fit(POINTS, "sphere", sigma="0.001"), "sigma must be a number"),
        (lambda: fit(POINTS, "sphere", strict="no"), "strict must be True or False"),
        (lambda: fit_best(POINTS, kinds=5), "fit_best kinds must be a list or tuple of names"),
        (lambda: fit_best(POINTS, kinds="sphere"), "fit_best kinds must be a list or tuple"),
        (lambda: fit_best(POINTS, initial=[1]), "fit_best initial must be a Mapping"),
        (lambda: best_cone(np.zeros(3), None), r"points must be an \(N, 3\) array of points"),
        (lambda: best_cone(np.zeros(3), POINTS, method=[1]), "unknown best-cone method"),
        (lambda: crb("sphere", POINTS, 0.001), "crb primitive must be a Primitive"),
        (lambda: MapState(0.001).add("abc"), "map point must be numeric"),
        (lambda: Sphere([0, 0, 0], "0.1"), "Sphere radius must be a number, got '0.1'"),
        (lambda: GeometricProbe(ENV, rng=np.random.default_rng(0), tip_radius="0"),
         "tip_radius must be a number"),
    ],
)  # fmt: skip
def test_argument_types(call, message) -> None:
    with pytest.raises((InvalidInputError, UnknownNameError), match=message):
        call()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"tolerance": 5.0}, r"tolerance must be a number in \(0, 1\), got 5.0"),
        ({"tolerance": 1.0}, r"tolerance must be a number in \(0, 1\), got 1.0"),
        ({"tolerance": True}, r"tolerance must be a number in \(0, 1\), got True"),
        ({"max_touches": math.nan}, "max_touches must be an integer >= 1, got nan"),
        ({"max_motions": math.nan}, "max_motions must be an integer >= 1, got nan"),
        ({"max_motions": True}, "max_motions must be an integer >= 1, got True"),
        ({"max_path": True}, "max_path must be a number, got True"),
        ({"noise": 0.5}, r"noise \[m\] must be a number in \[0, 0.05\], got 0.5"),
        ({"sigma": 0.0}, "sigma must be finite and > 0, got 0.0"),
    ],
)
def test_values_once_accepted_silently(kwargs, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        explore(ENV, "usd", **kwargs)


COMPLEX = "must be real numbers, got a complex array"


@pytest.mark.parametrize(
    "call",
    [
        lambda: fit(POINTS + 0j, "sphere"),
        lambda: fit(POINTS, "sphere", weights=np.ones(20) + 0j),
        lambda: fit_best(POINTS.astype(complex)),
        lambda: crb(SPHERE, POINTS + 1j, 0.001),
        lambda: best_cone(np.zeros(3, dtype=complex), POINTS),
        lambda: best_cone(np.zeros(3), POINTS + 0j),
        lambda: segment(POINTS + 0j, 0.001),
        lambda: MapState(0.001).add(np.array([0.1, 0.0, 0.0]) + 0j),
        lambda: Sphere(np.zeros(3) + 0j, 0.1),
        lambda: Cylinder([0, 0, 0], [0, 0, 1 + 1j], 0.1),
        lambda: SPHERE.signed_distance(POINTS + 0j),
        lambda: GeometricProbe(ENV, rng=np.random.default_rng(0)).move_line([1j, 0, 0]),
    ],
)
def test_complex_arrays_are_refused(call) -> None:
    with pytest.raises(InvalidInputError, match=COMPLEX):
        call()


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: fit(POINTS, "sphere", sigma=1e300), r"sigma must be at most 1e\+09 m"),
        (lambda: fit(POINTS * 1e200, "sphere"), r"points must lie within ±1e\+09"),
        (lambda: fit(np.full((20, 3), 10**400), "sphere"), "points must be finite"),
        (lambda: fit(np.full((5, 3), np.longdouble("1e400")), "plane"), "points must be finite"),
        (lambda: crb(SPHERE, POINTS, 1e300), r"sigma must be at most 1e\+09 m"),
        (lambda: fit_best(POINTS, ["plane"], sigma=1e-300), r"sigma must be at least 1e-12 m"),
        (lambda: explore(ENV, sigma=5e-324), r"sigma must be at least 1e-12 m"),
        (lambda: best_cone([0, 0, 1e300], POINTS), r"origin must lie within ±1e\+09"),
        (lambda: explore(ENV, max_path=1e300), r"max_path must be at most 1e\+09 m"),
        (lambda: Sphere([0, 0, 0], 10**400), "Sphere radius must be finite and > 0, got inf"),
    ],
)  # fmt: skip
def test_overflow_is_a_typed_error(call, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        call()


def test_an_arc_about_a_far_centre_answers_at_once() -> None:
    probe = GeometricProbe(junction(), rng=np.random.default_rng(0))
    # sampling 5 mm chords of these arcs once took minutes (1e6 m), or 2 TiB (1e9 m)
    out = guarded(probe.move_arc, [1e6, 1e6, 1e6], [0.0, 0.0, 1.0], max_angle=1.0, limit=30)
    assert out.status in ("workspace", "contact") and np.isfinite(out.end).all()
    out = guarded(probe.move_arc, [1e9, 1e9, 1e9], [0.0, 0.0, 1.0], max_angle=1.0, limit=30)
    assert isinstance(out, InvalidInputError) and "must lie within" in str(out)  # leaves ±1e9


def test_huge_but_valid_values_give_finite_results() -> None:
    far = fit(POINTS + 1e8, "sphere", sigma=1e-3)  # 100 000 km from the origin
    assert abs(far.primitive.radius - 0.1) < 1e-3
    assert Cylinder([0, 0, 0], [0, 0, 1e300], 0.1).axis.tolist() == [0.0, 0.0, 1.0]
    assert np.isfinite(Sphere([0, 0, 0], 1e8).signed_distance([[1e9, 0, 0]])).all()
    cone = best_cone([1e9, 0, 0], POINTS + np.array([1e9 - 1, 0, 0]))
    assert np.isfinite(cone.direction).all() and 0 <= cone.half_angle <= math.pi


# -- defects the fuzzers found (once strict xfails), now typed errors ------------------------
def _no_warning(fn, *args):
    """``fn(*args)`` with warnings turned into errors (a ComplexWarning is no typed error)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return fn(*args)
        except Warning as exc:
            raise AssertionError(f"warned: {exc}") from None


DIAMETER = r"junction main_diameter must be a number, got"
FRACTION = r"irregular fraction must be a number >= 0, got"
TIP = r"tip_radius \[m\] must be a number in \[0, 1e\+09\], got"


@pytest.mark.parametrize(
    ("call", "message"),
    [
        pytest.param(lambda: junction(main_diameter="abc"), DIAMETER + " 'abc'", id="junction-str"),
        pytest.param(lambda: junction(main_diameter=10**400),
                     "junction main_diameter must be finite and > 0, got inf",
                     id="junction-huge-int"),
        pytest.param(lambda: junction(main_diameter=True), DIAMETER + " True",
                     id="junction-bool"),
        pytest.param(lambda: junction(divergence_deg="abc"),
                     r"junction divergence_deg must be a number in \(0, 90\), got 'abc'",
                     id="junction-divergence-str"),
        pytest.param(lambda: junction(stroke=-1.0), r"junction stroke \[m\] must be",
                     id="junction-stroke"),
        pytest.param(lambda: lab_tank(divergence_deg=90.0), "lab_tank divergence_deg must be",
                     id="lab-tank-divergence"),
        pytest.param(lambda: generic(radius=math.nan), "generic radius must be finite",
                     id="generic-nan"),
        pytest.param(lambda: IrregularWall("abc"), FRACTION + " 'abc'", id="irregular-str"),
        pytest.param(lambda: IrregularWall(1j), FRACTION + " 1j", id="irregular-complex"),
        pytest.param(lambda: IrregularWall(True), FRACTION + " True", id="irregular-bool"),
        pytest.param(lambda: IrregularWall(0.01, seed=-1), "irregular seed must be an integer",
                     id="irregular-wall-seed"),
        pytest.param(lambda: ENV.with_irregular_walls(0.01, seed=-1),
                     "seed must be an integer >= 0, got -1", id="irregular-seed"),
        pytest.param(lambda: ENV.with_irregular_walls(0.01, seed=math.nan),
                     "seed must be an integer >= 0, got nan", id="irregular-nan"),
        pytest.param(lambda: ENV.eroded("abc"), TIP + " 'abc'", id="eroded-str"),
        pytest.param(lambda: ENV.eroded(10**400), TIP, id="eroded-huge-int"),
        pytest.param(lambda: _no_warning(ENV.with_irregular_walls, np.complex128(0.01)),
                     FRACTION, id="irregular-walls-complex"),
        pytest.param(lambda: _no_warning(ENV.eroded, np.complex128(0.001)), TIP,
                     id="eroded-complex"),
        pytest.param(lambda: Environment("x", [math.nan], "a", ENV.workspace, ENV.start),
                     "surfaces must be SurfaceSpec, got nan", id="surfaces"),
        pytest.param(lambda: Environment("x", "abc", "a", ENV.workspace, ENV.start),
                     "surfaces must be a sequence of SurfaceSpec", id="surfaces-str"),
        pytest.param(lambda: Environment(5, ENV.surfaces, ENV.free_space, ENV.workspace,
                                         ENV.start),
                     "environment name must be a string", id="name"),
        pytest.param(lambda: Environment("x", ENV.surfaces, 5, ENV.workspace, ENV.start),
                     "free_space must be a string, got 5", id="free-space-type"),
    ],
)  # fmt: skip
def test_environment_arguments(call, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        call()


def test_deeply_nested_free_space_is_a_typed_error() -> None:
    free = "(" * 3000 + ENV.free_space + ")" * 3000  # once a RecursionError
    with pytest.raises(TactileOptError):
        Environment("x", ENV.surfaces, free, ENV.workspace, ENV.start)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"kinds": math.nan}, "MapState kinds must be a list or tuple of names, got nan"),
     ({"kinds": []}, "MapState kinds must name at least one primitive kind"),
     ({"kinds": ["sphere", 5]}, "MapState kinds entries must be non-empty strings"),
     ({"seed_size": "abc"}, "MapState seed_size must be an integer >= 4, got 'abc'"),
     ({"seed_size": 4.5 + 0j}, "MapState seed_size must be an integer >= 4"),
     ({"seed_size": 8.0}, "MapState seed_size must be an integer >= 4, got 8.0"),
     ({"seed_size": 3}, "MapState seed_size must be an integer >= 4, got 3"),
     ({"min_support": True}, "MapState min_support must be a positive integer, got True"),
     ({"duplicate_distance": 1j}, r"MapState duplicate_distance \[m\] must be a number in"),
     ({"duplicate_distance": -1e-6}, r"MapState duplicate_distance \[m\] must be"),
     ({"seed": -1}, "MapState seed must be an integer >= 0, got -1"),
     ({"seed": "x"}, "MapState seed must be an integer >= 0, got 'x'"),
     ({"tolerance": 1.5}, r"MapState tolerance must be a number in \(0, 1\), got 1.5"),
     ({"gate": "3"}, "MapState gate must be a number, got '3'"),
     ({"reach": 1e300}, "MapState reach must be at most 1e\\+09 m"),
     ({"sigma": 1e-300}, "MapState sigma must be at least 1e-12 m"),
     ({"sigma": True}, "MapState sigma must be a number, got True")],
)  # fmt: skip
def test_map_settings_are_validated(kwargs, message) -> None:
    kwargs = {"sigma": 0.001, **kwargs}
    with pytest.raises(InvalidInputError, match=message):
        MapState(**kwargs)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [("update_rounds", 8.0, "MapSettings update_rounds must be an integer >= 0, got 8.0"),
     ("trial_unambiguous", 1, "MapSettings trial_unambiguous must be True or False, got 1"),
     ("merge_release", "0.1", "MapSettings merge_release must be a number, got '0.1'"),
     ("trial_std", math.inf, "MapSettings trial_std must be finite and >= 0, got inf"),
     ("group_support", -1, "MapSettings group_support must be an integer >= 0, got -1")],
)  # fmt: skip
def test_map_constants_are_validated(field, value, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        dataclasses.replace(MapSettings(0.001), **{field: value})
    assert dataclasses.replace(MapSettings(0.001), group_support=None).group_support is None


def test_a_tiny_sigma_is_refused_before_any_point() -> None:
    # sigma**2 once underflowed to 0 in the map's gates (a ZeroDivisionError at the 12th point)
    with pytest.raises(InvalidInputError, match="MapState sigma must be at least 1e-12 m"):
        MapState(1e-300)
    world = MapState(1e-12)  # the smallest valid sigma maps points without an error
    for p in Cylinder([0, 0, 0], [0, 0, 1], 0.1).sample(np.random.default_rng(0), 12):
        world.add(p)
    assert world.n_points == 12


@pytest.mark.parametrize(
    ("strategy", "options"),
    [("semi-random", {"max_usd_points": -1}), ("best-cone", {"min_travel": math.nan}),
     ("gpis", {"n_directions": 0}), ("gpis", {"n_directions": "many"})],
)  # fmt: skip
def test_strategy_options_are_validated(strategy, options) -> None:
    with pytest.raises(InvalidInputError):
        explore(ENV, strategy, strategy_options=options, max_touches=2)


@pytest.mark.parametrize(
    ("fields", "message"),
    [({"noises": [10**400]}, r"StudyConfig.noises entries must be a number in \[0, 0.05\]"),
     ({"irregularities": [-(10**400)]}, "StudyConfig.irregularities entries must be a number"),
     ({"max_path": 10**400}, "StudyConfig.max_path must be a number > 0, got 1000"),
     ({"tolerance": 10**400}, r"StudyConfig.tolerance must be a number in \(0, 1\)"),
     ({"trials": 2**70 + 0.5}, "StudyConfig.trials must be an integer >= 1")],
)  # fmt: skip
def test_study_config_ints_beyond_float_range(fields, message) -> None:
    with pytest.raises(ConfigError, match=message):
        StudyConfig(name="x", environments=("lab_tank",), strategies=("usd",), **fields)


ZERO_DOF = "the noise σ cannot be estimated from zero residual degrees of freedom"


@pytest.mark.parametrize(
    ("points", "kind"),
    [([[0, 0, 0], [1, 0, 0], [0, 1, 0.1]], "plane"),
     ([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0.1]], "sphere")],
)  # fmt: skip
def test_sigma_from_zero_residual_dof_is_a_typed_error(points, kind) -> None:
    # the estimate sqrt(cost / (N - dof)) was once NaN (0 / 0); a given sigma still fits
    with pytest.raises(TooFewPointsError, match=ZERO_DOF):
        fit(points, kind)
    res = fit(points, kind, sigma=1e-3)
    assert math.isfinite(res.sigma) and res.sigma == 1e-3 and np.all(np.isfinite(res.residuals))
