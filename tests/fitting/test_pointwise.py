"""The vectorised single-point evaluation agrees with the bucket functions, for every kind."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.fitting.pointwise import CHUNK, pointwise
from tactile_opt.fitting.solvers import compiled_fit
from tactile_opt.kinds import KINDS


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_replay_matches_the_bucket_functions(kind) -> None:
    replay = pointwise(kind)
    assert replay is not None, f"{kind} uses an operation the replay lacks"
    rng = np.random.default_rng(7)
    cf = compiled_fit(kind, 64)
    dof = kind_spec(kind).dof
    for _ in range(3):
        theta = rng.uniform(0.2, 0.6, dof)
        r0 = Rotation.random(random_state=rng.integers(2**31)).as_matrix()
        local = rng.normal(size=(50, 3))
        p = cf.pack(local, np.ones(50), r0, 64)
        d, jac = replay.evaluate(theta, local, r0)
        scale = 1.0 + np.abs(cf.jac(theta, p, 50)).max()
        np.testing.assert_allclose(d, cf.residuals(theta, p, 50), rtol=0, atol=1e-12)
        np.testing.assert_allclose(jac, cf.jac(theta, p, 50), rtol=0, atol=1e-12 * scale)


def test_chunks_join_seamlessly() -> None:
    # more points than one vectorised pass: the pieces must line up with a point-by-point run
    replay = pointwise("cylinder")
    rng = np.random.default_rng(3)
    local = rng.normal(size=(CHUNK + 17, 3))
    theta = rng.uniform(0.2, 0.6, kind_spec("cylinder").dof)
    d, jac = replay.evaluate(theta, local, np.eye(3))
    tail_d, tail_jac = replay.evaluate(theta, local[-17:], np.eye(3))
    head_d, _ = replay.evaluate(theta, local[:5], np.eye(3))
    assert d.shape == (CHUNK + 17,) and jac.shape == (CHUNK + 17, theta.size)
    np.testing.assert_array_equal(d[-17:], tail_d)
    np.testing.assert_array_equal(jac[-17:], tail_jac)
    np.testing.assert_array_equal(d[:5], head_d)
