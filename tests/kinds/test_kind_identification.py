"""The identification rule of each kind: it accepts the truth and rejects a 2 % error; its
semantics are those of the segmentation's oracle."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.geometry import Plane, Primitive
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.kinds import KINDS, MAX_AXIS_ANGLE, dimension_errors, identified, lookup
from tactile_opt.segmentation.identification import _errors as oracle_errors

NAMES = tuple(KINDS)
TOLERANCE = 0.01
SIGMA = 1e-3


def _scaled(prim: Primitive, name: str, factor: float) -> Primitive:
    """``prim`` with the dimension ``name`` multiplied by ``factor``."""
    params = prim.to_params().copy()
    params[lookup(prim.kind).dimension_index[name]] *= factor
    return type(prim).from_params(params)


def _tilted(vector: np.ndarray, angle: float) -> np.ndarray:
    return np.cos(angle) * vector + np.sin(angle) * orthonormal_frame(vector)[0]


@settings(max_examples=20, deadline=None)
@given(name=st.sampled_from(NAMES), seed=st.integers(0, 2**32 - 1))
def test_the_rule_accepts_the_truth_and_rejects_a_two_percent_error(name: str, seed: int) -> None:
    truth, pts = lookup(name).random_patch(np.random.default_rng(seed), 20)
    assert identified(truth, truth, TOLERANCE, points=pts, sigma=SIGMA)
    if isinstance(truth, Plane):  # a plane is judged by its normal, in radians
        for angle, ok in ((0.02, False), (0.005, True)):
            moved = Plane(truth.point, _tilted(truth.normal, angle))
            assert identified(moved, truth, TOLERANCE) is ok
        return
    for dim in truth.dimensions():
        assert not identified(_scaled(truth, dim, 1.02), truth, TOLERANCE)
        assert not identified(_scaled(truth, dim, 0.98), truth, TOLERANCE)
        assert identified(_scaled(truth, dim, 1.005), truth, TOLERANCE)


@settings(max_examples=15, deadline=None)
@given(name=st.sampled_from(NAMES[1:]), seed=st.integers(0, 2**32 - 1))
def test_the_axis_and_the_support_must_match(name: str, seed: int) -> None:
    kind = lookup(name)
    truth, pts = kind.random_patch(np.random.default_rng(seed), 20)
    axis = kind.axis(truth)
    if axis is not None:  # every value type with an axis stores it as its ``axis`` field
        tilted = dataclasses.replace(truth, axis=_tilted(axis, 1.5 * MAX_AXIS_ANGLE))
        assert not identified(tilted, truth, TOLERANCE)
        assert identified(truth, truth, TOLERANCE)
    normals = truth.normal_at(pts)
    assert not identified(truth, truth, TOLERANCE, points=pts + 10 * SIGMA * normals, sigma=SIGMA)
    assert identified(truth, truth, TOLERANCE, points=pts + 2 * SIGMA * normals, sigma=SIGMA)


@settings(max_examples=20, deadline=None)
@given(
    name=st.sampled_from(("plane", "sphere", "cylinder", "cone", "torus")),
    seed=st.integers(0, 2**32 - 1),
)
def test_dimension_errors_are_the_oracle_errors(name: str, seed: int) -> None:
    """The rule keeps :func:`segmentation.identification.oracle_status`'s semantics."""
    rng = np.random.default_rng(seed)
    truth, _ = lookup(name).random_patch(rng, 10)
    fitted, _ = lookup(name).random_patch(rng, 10)
    assert dimension_errors(fitted, truth) == pytest.approx(oracle_errors(fitted, truth))


def test_a_different_kind_never_identifies() -> None:
    rng = np.random.default_rng(3)
    cyl, _ = lookup("cylinder").random_patch(rng, 10)
    ell, _ = lookup("elliptic_cylinder").random_patch(rng, 10)
    assert not identified(cyl, ell, 0.5)
    assert not identified(ell, cyl, 0.5)
