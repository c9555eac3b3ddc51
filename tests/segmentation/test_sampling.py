"""Sample-consensus seeds: a sparse wall among the touches of another is found."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from tactile_opt.geometry import Cylinder
from tactile_opt.segmentation.sampling import sample_consensus

SIGMA = 0.001
KINDS = ("plane", "sphere", "cylinder")


def _bore(rng: np.random.Generator, axis: np.ndarray, radius: float, n: int) -> np.ndarray:
    """``n`` noisy points of a bore along ``axis`` through the origin, spread over 2 m."""
    cyl = Cylinder([0.0, 0.0, 0.0], axis, radius)
    u = np.cross(cyl.axis, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(cyl.axis, u)
    t = rng.uniform(-2.0, 0.0, n)
    phi = rng.uniform(0.0, 2 * np.pi, n)
    pts = t[:, None] * cyl.axis + radius * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)
    return pts + rng.normal(0.0, SIGMA, pts.shape)


def _two_bores(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    tilt = np.deg2rad(5.0)
    main = _bore(rng, np.array([0.0, 0.0, 1.0]), 0.115, 14)
    lateral = _bore(rng, np.array([np.sin(tilt), 0.0, -np.cos(tilt)]), 0.09, 20)
    return np.vstack([main, lateral]), np.r_[np.zeros(14, int), np.ones(20, int)]


@pytest.mark.slow
@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 2**16))
@example(seed=502)
def test_consensus_is_one_of_two_interleaved_bores(seed: int) -> None:
    pts, labels = _two_bores(seed)
    cons = sample_consensus(pts, KINDS, SIGMA, np.random.default_rng(seed), min_inliers=8)
    assert cons is not None and cons.kind == "cylinder"
    # the inliers are mostly one bore's touches: a touch of the other bore may lie within the
    # gate where the bores meet, and is then explained at the noise level (checked below; the
    # CI random example seed 502 had 4 such of 24); the radius is that bore's within a few
    # noise levels
    major = np.bincount(labels[cons.inliers]).argmax()
    assert np.mean(labels[cons.inliers] == major) > 0.5
    assert abs(cons.primitive.radius - (0.115, 0.09)[major]) <= 5 * SIGMA
    own = np.flatnonzero(labels == major)
    assert np.isin(own, cons.inliers).mean() >= 0.9  # it explains the whole sparse bore
    # every inlier is within the gate of the returned surface
    assert np.all(np.abs(cons.primitive.signed_distance(pts[cons.inliers])) <= 3 * SIGMA)


def test_consensus_is_reproducible_from_the_generator_seed() -> None:
    pts, _ = _two_bores(3)
    a = sample_consensus(pts, KINDS, SIGMA, np.random.default_rng(11))
    b = sample_consensus(pts, KINDS, SIGMA, np.random.default_rng(11))
    assert a is not None and b is not None
    assert np.array_equal(a.inliers, b.inliers)


def test_scattered_points_give_no_consensus() -> None:
    rng = np.random.default_rng(5)
    pts = rng.uniform(-0.5, 0.5, (30, 3))
    assert sample_consensus(pts, KINDS, SIGMA, np.random.default_rng(0), min_inliers=8) is None


def test_candidates_and_others_limit_the_consensus() -> None:
    pts, labels = _two_bores(4)
    cand = labels == 1  # only the lateral bore's touches may be sampled
    cons = sample_consensus(pts, KINDS, SIGMA, np.random.default_rng(0), min_inliers=8,
                            candidates=cand, min_candidates=8, max_others=1)
    assert cons is not None
    assert np.count_nonzero(cand[cons.inliers]) >= 8
    assert np.count_nonzero(~cand[cons.inliers]) <= 1
    none = sample_consensus(pts, KINDS, SIGMA, np.random.default_rng(0), min_inliers=8,
                            candidates=cand, min_candidates=21)
    assert none is None  # fewer candidates than asked for
