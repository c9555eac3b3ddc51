"""Fuzz the environment and primitive constructors and their queries: a typed error or finite
values, never a hang."""

from __future__ import annotations

import functools
import inspect

import numpy as np
from fuzz_cases import (
    budget,
    guarded,
    point_sets,
    real_arrays,
    scalars,
    vectors,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import Environment, IrregularWall, generic, junction, lab_tank
from tactile_opt.errors import TactileOptError
from tactile_opt.geometry import Cone, Cylinder, Plane, Sphere, Torus

MAKERS = {"junction": junction, "generic": generic, "lab_tank": lab_tank}


@functools.cache
def _env(name: str) -> Environment:
    return MAKERS[name]()


lengths = scalars(st.floats(0.01, 0.5))
PRIMITIVES = {
    "sphere": (Sphere, (vectors(), lengths)),
    "cylinder": (Cylinder, (vectors(), vectors(), lengths)),
    "plane": (Plane, (vectors(), vectors())),
    "cone": (Cone, (vectors(), vectors(), scalars(st.floats(0.01, 1.5)))),
    "torus": (Torus, (vectors(), vectors(), lengths, lengths)),
}


@st.composite
def primitive_calls(draw: st.DrawFn):
    kind = draw(st.sampled_from(sorted(PRIMITIVES)))
    cls, parts = PRIMITIVES[kind]
    return cls, tuple(draw(p) for p in parts)


@settings(max_examples=budget(60))
@given(call=primitive_calls(), points=point_sets(), params=real_arrays((8,)))
def test_primitives(call, points, params) -> None:
    cls, args = call
    prim = guarded(cls, *args)
    guarded(cls.from_params, params[: cls.n_params])
    if not isinstance(prim, TactileOptError):
        for query in (prim.signed_distance, prim.project, prim.normal_at):
            guarded(query, points)


@st.composite
def maker_arguments(draw: st.DrawFn) -> tuple[str, dict]:
    """A built-in maker and up to two of its own keyword arguments, as scalars of any kind."""
    maker = draw(st.sampled_from(sorted(MAKERS)))
    own = sorted(inspect.signature(MAKERS[maker]).parameters)
    names = draw(st.lists(st.sampled_from(own), max_size=2, unique=True))
    return maker, {n: draw(scalars(st.floats(0.05, 0.4))) for n in names}


@settings(max_examples=budget(12))
@given(arguments=maker_arguments())
def test_builtin_environments(arguments) -> None:
    maker, kwargs = arguments
    out = guarded(MAKERS[maker], **kwargs)
    if isinstance(out, Environment):
        assert np.all(np.isfinite(out.start))


@settings(max_examples=budget(30))
@given(
    env=st.sampled_from(sorted(MAKERS)),
    fraction=scalars(st.floats(0.0, 0.05)),
    correlation=scalars(st.floats(0.01, 0.2)),
    seed=scalars(st.integers(0, 2**32)),
    eccentricity=scalars(st.floats(0.0, 0.9)),
    tip=scalars(st.floats(0.0, 0.02)),
    points=point_sets(),
)
def test_environment_variants(env, fraction, correlation, seed, eccentricity, tip, points):
    base = _env(env)
    for variant in (
        guarded(base.with_irregular_walls, fraction, correlation_length=correlation, seed=seed),
        guarded(base.with_elliptic_bore, base.walls[0].label, eccentricity),
        guarded(base.eroded, tip),
    ):
        if isinstance(variant, Environment):
            guarded(variant.contains, points)
            guarded(variant.signed_distance, points)


@settings(max_examples=budget(30))
@given(
    fraction=scalars(st.floats(0.0, 0.05)),
    correlation=scalars(st.floats(0.01, 0.2)),
    seed=scalars(st.integers(0, 2**32)),
    reference=st.one_of(st.none(), scalars(st.floats(0.01, 1.0))),
)
def test_irregular_wall(fraction, correlation, seed, reference) -> None:
    guarded(IrregularWall, fraction, correlation, seed, reference)


@settings(max_examples=budget(30))
@given(
    name=scalars(st.text(min_size=1, max_size=6)),
    surfaces=st.one_of(st.just(None), st.just(()), st.lists(scalars(), max_size=2)),
    free_space=st.one_of(st.text(max_size=12), scalars(),
                         st.integers(1, 3000).map(lambda k: "(" * k + "main_bore" + ")" * k)),
    start=vectors(),
)  # fmt: skip
def test_environment_constructor(name, surfaces, free_space, start) -> None:
    base = _env("junction")
    real = base.surfaces if surfaces is None else surfaces
    guarded(Environment, name, real, free_space, base.workspace, start)
