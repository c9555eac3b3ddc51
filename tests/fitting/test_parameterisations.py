"""The minimal parameterisations: round trips, rotations and the flat limit."""

from __future__ import annotations

import numpy as np
import pytest
from fitting_cases import KINDS, patch
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.fitting.parameterisations import (
    cayley,
    local_frame,
    minimal_from_primitive,
    primitive_from_minimal,
)


@settings(max_examples=25, deadline=None)
@given(w=st.lists(st.floats(-10, 10), min_size=3, max_size=3))
def test_cayley_is_a_rotation(w: list[float]) -> None:
    r = cayley(np.array(w))
    assert np.allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_round_trip(kind: str, rng: np.random.Generator) -> None:
    prim, pts = patch(kind, rng, 20)
    frame = local_frame(pts, np.ones(len(pts)))
    theta, r0 = minimal_from_primitive(prim, frame)
    back = primitive_from_minimal(kind, theta, r0, frame)
    assert back.isclose(prim, atol=1e-12)


def test_flat_sphere_is_a_finite_plane(rng: np.random.Generator) -> None:
    """κ = 0 is a regular point of the sphere's distance (no 1/κ anywhere)."""
    from tactile_opt.fitting.solvers import CompiledFit, compiled_fit

    pts = rng.uniform(-1, 1, (8, 3))
    cf = compiled_fit("sphere", 8)
    p = CompiledFit.pack(pts, np.ones(8), np.eye(3), 8)
    d = cf.residuals(np.array([0.2, 0.0, 0.0, 0.0]), p, 8)
    # κ = 0: the plane through 0.2 n with n = e1, distance measured towards −n
    assert np.allclose(d, -(pts[:, 0] - 0.2), atol=1e-15)
    jac = cf.jac(np.array([0.2, 0.0, 0.0, 0.0]), p, 8)
    assert np.all(np.isfinite(jac))
