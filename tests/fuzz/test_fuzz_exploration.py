"""Fuzz ``explore``, ``best_cone`` and the geometric probe's moves: a typed error or a finite
result, never a hang."""

from __future__ import annotations

import functools
import math

import numpy as np
from fuzz_cases import budget, guarded, point_sets, scalars, vectors
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import generic, junction, lab_tank
from tactile_opt.errors import TactileOptError
from tactile_opt.exploration import STRATEGIES, explore
from tactile_opt.exploration.best_cone import AllowedCone, ConeResult, best_cone
from tactile_opt.probing import GeometricProbe
from tactile_opt.probing.motion import MotionTimeModel


@functools.cache
def _env(name: str):
    return {"junction": junction, "generic": generic, "lab_tank": lab_tank}[name]()


#: Valid values of explore's arguments (small limits: a valid draw runs a short exploration).
VALID = {
    "strategy": st.sampled_from(sorted(STRATEGIES)),
    "seed": st.integers(0, 2**40),
    "noise": st.floats(0.0, 0.05),
    "tolerance": st.floats(0.005, 0.5),
    "stop": st.sampled_from(("oracle", "confidence")),
    "prober": st.none(),
    "strategy_options": st.none(),
    "sigma": st.one_of(st.none(), st.floats(1e-4, 0.05)),
    "max_touches": st.integers(1, 4),
    "max_path": st.floats(0.01, 5.0),
    "max_motions": st.integers(1, 12),
    "timing": st.one_of(st.none(), st.just(MotionTimeModel())),
    "callback": st.one_of(st.none(), st.just(lambda progress: None)),
}
#: Bad values beyond the generic junk, per argument.
BAD = {
    "strategy": st.one_of(st.text(max_size=8), st.just(object())),
    "stop": st.text(max_size=8),
    "prober": st.sampled_from(("geometric", 5, object())),
    "strategy_options": st.sampled_from(([1, 2], "spacing", {1: 2}, {"spacing": "x"},
                                         {"max_usd_points": -1}, {"n_directions": "many"})),
    "timing": st.sampled_from(("fast", 2.6, {})),
    "callback": st.sampled_from((5, "print")),
}  # fmt: skip


@st.composite
def explore_arguments(draw: st.DrawFn) -> tuple[dict, bool]:
    """Valid arguments with up to two of them replaced by junk; and whether the strategy
    options are junk."""
    kwargs = {k: draw(v) for k, v in VALID.items()}
    names = draw(st.lists(st.sampled_from(sorted(VALID)), max_size=2, unique=True))
    for name in names:
        kwargs[name] = draw(st.one_of(BAD.get(name, scalars()), scalars()))
    return kwargs, "strategy_options" in names


@settings(max_examples=budget(30))
@given(env=st.sampled_from(("junction", "generic", "lab_tank")), arguments=explore_arguments())
def test_explore(env, arguments) -> None:
    kwargs, _ = arguments
    guarded(explore, _env(env), limit=120.0, **kwargs)


allowed = st.one_of(
    st.none(),
    st.sampled_from(
        (AllowedCone([0, 0, 1], 0.5), AllowedCone([1, 0, 0], 2.0), AllowedCone([0, 1, 1], math.pi))
    ),
    st.sampled_from((5, "cone", (0, 0, 1))),
)


@settings(max_examples=budget(60))
@given(
    origin=vectors(),
    points=point_sets(),
    allowed=st.one_of(allowed, st.just(None)),
    method=st.one_of(st.sampled_from(("auto", "socp", "global")), scalars()),
)
def test_best_cone(origin, points, allowed, method) -> None:
    out = guarded(best_cone, origin, points, allowed=allowed, method=method)
    if not isinstance(out, TactileOptError):
        assert isinstance(out, ConeResult) and 0.0 <= out.half_angle <= math.pi
        assert abs(float(np.linalg.norm(out.direction)) - 1.0) < 1e-9


def test_allowed_cone_with_junk_is_typed() -> None:
    for axis in ([0, 0, 1], [0, 0, 0], [1j, 0, 0], None, "z", [0, 0, 1e300]):
        for half in (0.5, 0.0, math.nan, "0.5", True, 4.0):
            guarded(AllowedCone, axis, half)


moves = st.one_of(
    st.tuples(st.just("move_line"), vectors(), st.one_of(st.none(), scalars(st.floats(0, 1)))),
    st.tuples(st.just("move_to"), vectors()),
    st.tuples(st.just("move_arc"), vectors(), vectors(), scalars(st.floats(0.01, 7.0))),
    st.tuples(st.just("reset"), st.one_of(st.none(), vectors())),
)


@settings(max_examples=budget(60))
@given(env=st.sampled_from(("junction", "generic", "lab_tank")), steps=st.lists(moves, max_size=4))
def test_probe_moves(env, steps) -> None:
    probe = GeometricProbe(_env(env), rng=np.random.default_rng(0))
    for name, *args in steps:
        if name == "move_line":
            guarded(probe.move_line, args[0], max_travel=args[1])
        elif name == "move_arc":
            guarded(probe.move_arc, args[0], args[1], max_angle=args[2])
        else:
            guarded(getattr(probe, name), *args)
        assert np.all(np.isfinite(probe.position))


@settings(max_examples=budget(30))
@given(
    rng=st.one_of(st.just(np.random.default_rng(0)), scalars()),
    noise=scalars(st.floats(0.0, 0.05)),
    tip=scalars(st.floats(0.0, 0.01)),
    start=st.one_of(st.none(), vectors()),
)
def test_probe_constructor(rng, noise, tip, start) -> None:
    guarded(GeometricProbe, _env("generic"), rng=rng, noise=noise, tip_radius=tip, start=start)
