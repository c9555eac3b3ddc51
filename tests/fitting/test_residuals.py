"""The CasADi distances equal the geometry types' signed distances; derivatives agree with
finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from fitting_cases import KINDS, patch

from tactile_opt.fitting.parameterisations import local_frame, minimal_from_primitive
from tactile_opt.fitting.solvers import CompiledFit, compiled_fit


@pytest.mark.parametrize("kind", KINDS)
def test_distance_matches_geometry_and_jacobian_matches_fd(
    kind: str, rng: np.random.Generator
) -> None:
    prim, pts = patch(kind, rng, 16)
    pts = pts + rng.normal(0.0, 5e-3, pts.shape)  # off the surface, near it
    frame = local_frame(pts, np.ones(16))
    theta, r0 = minimal_from_primitive(prim, frame)
    cf = compiled_fit(kind, 16)
    p = CompiledFit.pack(frame.to_local(pts), np.ones(16), r0, 16)
    d = cf.residuals(theta, p, 16) * frame.scale
    assert np.allclose(d, prim.signed_distance(pts), atol=1e-12)
    jac = cf.jac(theta, p, 16)
    h = 1e-6
    fd = np.column_stack(
        [
            (cf.residuals(theta + h * e, p, 16) - cf.residuals(theta - h * e, p, 16)) / (2 * h)
            for e in np.eye(theta.size)
        ]
    )
    # central differences: O(h²) truncation plus 1e-16/h rounding
    assert np.allclose(jac, fd, atol=1e-8)
