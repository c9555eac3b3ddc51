"""A sample of every class of bad input of issue 18, pinned with the error it must raise.

Classes: seeds; argument types at the public boundary; values once accepted silently; complex
arrays; overflow. The last tables pin defects the fuzzers found in other areas' code, as strict
xfails naming the area: each turns into a failure (XPASS) once fixed, so its marker is removed.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from fuzz_cases import guarded

from tactile_opt.environments import Environment, IrregularWall, junction, lab_tank
from tactile_opt.errors import InvalidInputError, TactileOptError, UnknownNameError
from tactile_opt.exploration import explore
from tactile_opt.exploration.best_cone import best_cone
from tactile_opt.fitting import crb, fit, fit_best
from tactile_opt.geometry import Cylinder, Sphere
from tactile_opt.probing import GeometricProbe
from tactile_opt.segmentation import MapState, segment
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


# -- defects found by the fuzzers in other areas' code (strict xfails naming the area) ------
def _no_warning(fn, *args):
    """``fn(*args)`` with warnings turned into errors (a ComplexWarning is no typed error)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return fn(*args)
        except Warning as exc:
            raise AssertionError(f"warned: {exc}") from None


ENVIRONMENTS = "environments area (issue 18.3): raw exception or bool taken for a number"
SEGMENTATION = "segmentation area (issue 18.1): MapState settings not validated"
STUDY_CONFIG = "front door / StudyConfig ranges: an int beyond float range raises OverflowError"
FITS = "fits area: sigma estimated from zero residual degrees of freedom is NaN"


@pytest.mark.parametrize(
    "call",
    [
        pytest.param(lambda: junction(main_diameter="abc"), id="junction-str"),
        pytest.param(lambda: junction(main_diameter=10**400), id="junction-huge-int"),
        pytest.param(lambda: junction(main_diameter=True), id="junction-bool"),
        pytest.param(lambda: junction(divergence_deg="abc"), id="junction-divergence-str"),
        pytest.param(lambda: IrregularWall("abc"), id="irregular-str"),
        pytest.param(lambda: IrregularWall(1j), id="irregular-complex"),
        pytest.param(lambda: IrregularWall(True), id="irregular-bool"),
        pytest.param(lambda: ENV.with_irregular_walls(0.01, seed=-1), id="irregular-seed"),
        pytest.param(lambda: ENV.with_irregular_walls(0.01, seed=math.nan), id="irregular-nan"),
        pytest.param(lambda: ENV.eroded("abc"), id="eroded-str"),
        pytest.param(lambda: ENV.eroded(10**400), id="eroded-huge-int"),
        pytest.param(
            lambda: _no_warning(ENV.with_irregular_walls, np.complex128(0.01)),
            id="irregular-walls-complex",
        ),
        pytest.param(lambda: _no_warning(ENV.eroded, np.complex128(0.001)), id="eroded-complex"),
        pytest.param(
            lambda: Environment("x", [math.nan], "a", ENV.workspace, ENV.start), id="surfaces"
        ),
    ],
)  # fmt: skip
@pytest.mark.xfail(strict=True, reason=ENVIRONMENTS)
def test_environments_defects(call) -> None:
    with pytest.raises(InvalidInputError):
        call()


def test_deeply_nested_free_space_is_a_typed_error() -> None:
    free = "(" * 3000 + ENV.free_space + ")" * 3000  # once a RecursionError
    with pytest.raises(TactileOptError):
        Environment("x", ENV.surfaces, free, ENV.workspace, ENV.start)


@pytest.mark.parametrize(
    "kwargs",
    [{"kinds": math.nan}, {"seed_size": "abc"}, {"seed_size": 4.5 + 0j}, {"min_support": True},
     {"seed_size": 8.0}, {"duplicate_distance": 1j}, {"seed": -1}, {"seed": "x"}],
)  # fmt: skip
@pytest.mark.xfail(strict=True, reason=SEGMENTATION)
def test_segmentation_defects(kwargs) -> None:
    with pytest.raises(InvalidInputError):
        MapState(0.001, **kwargs)


@pytest.mark.xfail(strict=True, reason=SEGMENTATION + " (sigma whose square underflows)")
def test_segmentation_tiny_sigma_defect() -> None:
    world = MapState(1e-300)
    with pytest.raises(InvalidInputError):
        for p in Cylinder([0, 0, 0], [0, 0, 1], 0.1).sample(np.random.default_rng(0), 12):
            world.add(p)


@pytest.mark.parametrize(
    ("strategy", "options"),
    [("semi-random", {"max_usd_points": -1}), ("best-cone", {"min_travel": math.nan}),
     ("gpis", {"n_directions": 0}), ("gpis", {"n_directions": "many"})],
)  # fmt: skip
def test_strategy_options_are_validated(strategy, options) -> None:
    with pytest.raises(InvalidInputError):
        explore(ENV, strategy, strategy_options=options, max_touches=2)


@pytest.mark.parametrize(
    "fields",
    [{"noises": [10**400]}, {"irregularities": [-(10**400)]}, {"max_path": 10**400},
     {"tolerance": 10**400}],
)  # fmt: skip
@pytest.mark.xfail(strict=True, reason=STUDY_CONFIG)
def test_study_config_defects(fields) -> None:
    with pytest.raises(InvalidInputError):
        StudyConfig(name="x", environments=("lab_tank",), strategies=("usd",), **fields)


@pytest.mark.parametrize(
    ("points", "kind"),
    [([[0, 0, 0], [1, 0, 0], [0, 1, 0.1]], "plane"),
     ([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0.1]], "sphere")],
)  # fmt: skip
@pytest.mark.xfail(strict=True, reason=FITS)
def test_fit_defects(points, kind) -> None:
    try:
        res = fit(points, kind)
    except TactileOptError:
        return  # a typed error is an acceptable answer
    assert math.isfinite(res.sigma)
