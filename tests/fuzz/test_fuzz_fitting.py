"""Fuzz ``fit``, ``fit_best`` and ``crb``: a typed error or a finite result, never a hang."""

from __future__ import annotations

import numpy as np
from fuzz_cases import budget, guarded, point_sets, scalars
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, crb, fit, fit_best
from tactile_opt.geometry import Cylinder, Plane, Sphere

KINDS = ("plane", "sphere", "cylinder", "cone", "torus")
kinds = st.one_of(st.sampled_from(KINDS), scalars())
sigmas = st.one_of(st.none(), scalars(st.floats(1e-6, 0.1)))


def _sphere_points(seed: int, n: int) -> np.ndarray:
    return Sphere([0.1, -0.2, 0.3], 0.1).sample(np.random.default_rng(seed), n, cap_angle=1.2)


points = st.one_of(point_sets(), st.tuples(st.integers(0, 99), st.integers(1, 30)).map(
    lambda t: _sphere_points(*t)
))  # fmt: skip


#: Fields of a FitResult checked by :func:`check_fit` rather than by the generic guard.
FIT_FIELDS = frozenset({"sigma", "minimal_covariance", "std"})


def check_fit(res: FitResult) -> None:
    """Finite, except the documented infinite covariance of a singular information matrix
    (σ too: a fit with as many points as parameters and no σ is a TooFewPointsError)."""
    singular = not res.converged and "covariance is inf" in res.status
    if not singular:
        assert np.all(np.isfinite(res.minimal_covariance)), res.status
        assert all(np.isfinite(v) for v in res.std.values()), res.std
    assert np.isfinite(res.sigma), (res.sigma, res.status)


@settings(max_examples=budget(40))
@given(points=points, kind=kinds, sigma=sigmas, weights=st.one_of(st.none(), point_sets()))
def test_fit(points, kind, sigma, weights) -> None:
    if isinstance(weights, np.ndarray) and weights.ndim == 2 and weights.shape[1]:
        weights = np.abs(weights[:, 0])  # (N,) weights, sometimes of the right length
    out = guarded(fit, points, kind, sigma=sigma, weights=weights, skip=FIT_FIELDS)
    if not isinstance(out, TactileOptError):
        assert isinstance(out, FitResult) and out.primitive.kind == kind
        check_fit(out)


@settings(max_examples=budget(12))
@given(
    points=points,
    kinds=st.one_of(st.lists(st.sampled_from(KINDS), max_size=3, unique=True), scalars()),
    sigma=sigmas,
)
def test_fit_best(points, kinds, sigma) -> None:
    out = guarded(fit_best, points, kinds, sigma=sigma, skip=FIT_FIELDS)
    if not isinstance(out, TactileOptError):
        for ranked in out.ranking:
            check_fit(ranked.result)


primitives = st.one_of(
    st.just(Sphere([0.1, -0.2, 0.3], 0.1)),
    st.just(Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.05)),
    st.just(Plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0])),
    scalars(),
)


@settings(max_examples=budget(30))
@given(primitive=primitives, points=points, sigma=scalars(st.floats(1e-6, 0.1)))
def test_crb(primitive, points, sigma) -> None:
    guarded(crb, primitive, points, sigma)
