"""Fuzz ``segment``, ``MapState`` and ``StudyConfig``: a typed error or a finite result, never a
hang."""

from __future__ import annotations

import numpy as np
from fuzz_cases import budget, guarded, point_sets, real_arrays, scalars, vectors
from hypothesis import example, given, settings
from hypothesis import strategies as st

from tactile_opt.geometry import Cylinder
from tactile_opt.segmentation import MapState, segment
from tactile_opt.studies import StudyConfig

_WALL = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1)
#: Fields that may be infinite by design (a singular information matrix, reported in status).
_MAP_FIELDS = frozenset({"std", "covariance", "minimal_covariance", "sigma"})


def _wall_points(seed: int, n: int) -> np.ndarray:
    return _WALL.sample(np.random.default_rng(seed), n, height_range=(-0.15, 0.15))


points = st.one_of(
    point_sets(max_rows=25),
    st.tuples(st.integers(0, 99), st.integers(1, 25)).map(lambda t: _wall_points(*t)),
)
SETTINGS = {
    "gate": st.floats(1.0, 5.0),
    "seed_size": st.integers(4, 10),
    "reach": st.one_of(st.none(), st.floats(0.01, 1.0)),
    "min_support": st.integers(1, 12),
    "tolerance": st.floats(0.005, 0.5),
    "duplicate_distance": st.floats(1e-9, 1e-3),
    "seed": st.integers(0, 2**32),
}


@st.composite
def map_settings(draw: st.DrawFn) -> dict:
    """Some settings, one of them sometimes junk."""
    names = draw(st.lists(st.sampled_from(sorted(SETTINGS)), max_size=3, unique=True))
    out = {n: draw(SETTINGS[n]) for n in names}
    if names and draw(st.booleans()):
        out[names[0]] = draw(scalars())
    return out


sigmas = scalars(st.floats(1e-4, 0.01))
KINDS = st.one_of(
    st.just(("plane", "sphere", "cylinder")), st.lists(st.sampled_from(("plane", "cone")))
)


@settings(max_examples=budget(25))
@given(points=points, sigma=sigmas, kinds=st.one_of(KINDS, scalars()), options=map_settings())
def test_segment(points, sigma, kinds, options) -> None:
    guarded(segment, points, sigma, kinds, skip=_MAP_FIELDS, **options)


@settings(max_examples=budget(25))
@given(
    sigma=sigmas,
    options=map_settings(),
    touches=st.lists(st.one_of(vectors(), real_arrays((3,))), max_size=15),
    wall=st.integers(0, 99),
)
def test_map_state_add(sigma, options, touches, wall) -> None:
    world = guarded(MapState, sigma, **options)
    if not isinstance(world, MapState):
        return
    for i, p in enumerate([*touches, *_wall_points(wall, 12)]):
        guarded(world.add, p, skip=_MAP_FIELDS)
        if i % 5 == 4:
            for prim in world.primitives:
                assert np.all(np.isfinite(prim.primitive.to_params()))


FIELDS = {
    "name": st.one_of(st.just("fuzz"), st.text(max_size=6)),
    "environments": st.one_of(st.just(("lab_tank",)), st.lists(st.text(max_size=8), max_size=2)),
    "strategies": st.one_of(st.just(("usd",)), st.lists(st.text(max_size=8), max_size=2)),
    "noises": st.lists(scalars(st.floats(0.0, 0.05)), max_size=3),
    "irregularities": st.lists(scalars(st.floats(0.0, 0.4)), max_size=2),
    "eccentricities": st.lists(scalars(st.floats(0.0, 0.9)), max_size=2),
    "trials": scalars(st.integers(1, 50)),
    "seed": scalars(st.integers(0, 2**40)),
    "tolerance": scalars(st.floats(0.001, 0.5)),
    "stop": st.one_of(st.sampled_from(("oracle", "confidence")), scalars()),
    "max_touches": scalars(st.integers(1, 300)),
    "max_path": scalars(st.floats(0.1, 100.0)),
    "correlation_length": scalars(st.floats(0.01, 0.5)),
    "elliptic_wall": st.one_of(st.just("auto"), scalars()),
    "prober": st.one_of(st.sampled_from(("geometric", "arm")), scalars()),
    "description": st.one_of(st.just(""), scalars()),
}


@settings(max_examples=budget(60))
@given(st.fixed_dictionaries({}, optional=FIELDS))
@example({"stop": [1, 2]})  # a random example: an unhashable name raised TypeError
@example({"prober": {"a": 1}})
def test_study_config(fields) -> None:
    fields = {"name": "fuzz", "environments": ("lab_tank",), "strategies": ("usd",), **fields}
    out = guarded(StudyConfig, **fields)
    if isinstance(out, StudyConfig):
        assert out.n_cases >= 1 and 0 < out.tolerance < 1
        assert StudyConfig.from_mapping(out.to_dict()) == out
