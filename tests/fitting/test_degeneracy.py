"""Degenerate point sets get the same DegenerateError in any orientation, position and scale,
for every kind; genuine sets under the same motions pass."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import DegenerateError
from tactile_opt.fitting import fit
from tactile_opt.fitting.nls import prepare_points
from tactile_opt.kinds import KINDS, lookup
from tactile_opt.kinds.patches import random_rotation

NAMES = tuple(KINDS)


def _motion(seed: int, log_scale: float, log_shift: float):  # type: ignore[no-untyped-def]
    """``x -> s R x + t``: a random rotation, a scale ``10**log_scale`` and a translation of
    size ``10**log_shift`` [m]."""
    rng = np.random.default_rng(seed)
    rot, shift = random_rotation(rng), rng.normal(size=3) * 10.0**log_shift
    return lambda x: 10.0**log_scale * x @ rot.T + shift


def _degenerate(shape: str, rng: np.random.Generator, n: int) -> np.ndarray:
    t = rng.uniform(-1.0, 1.0, (n, 2))
    if shape == "coincident":
        return np.tile(rng.normal(size=3), (n, 1))
    if shape == "collinear":
        return rng.normal(size=3) + t[:, :1] * rng.normal(size=3)
    return rng.normal(size=3) + t[:, :1] * rng.normal(size=3) + t[:, 1:] * rng.normal(size=3)


motions = {
    "seed": st.integers(0, 2**32 - 1),
    "log_scale": st.floats(-3.0, 3.0),
    "log_shift": st.floats(-2.0, 3.0),
}


@settings(max_examples=60, deadline=None)
@given(shape=st.sampled_from(("coincident", "collinear", "coplanar")), **motions)
def test_degenerate_sets_are_rejected_in_any_pose_and_scale(
    shape: str, seed: int, log_scale: float, log_shift: float
) -> None:
    rng = np.random.default_rng(seed)
    pts = _motion(seed, log_scale, log_shift)(_degenerate(shape, rng, 12))
    for name in NAMES:
        if shape == "coplanar" and name == "plane":
            prepare_points(pts, name)  # a plane is determined by coplanar points
            continue
        with pytest.raises(DegenerateError, match=f"points are {shape}; a {name} is"):
            prepare_points(pts, name)


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(NAMES), **motions)
def test_genuine_patches_pass_in_any_pose_and_scale(
    name: str, seed: int, log_scale: float, log_shift: float
) -> None:
    """A noisy 12-touch patch (1 mm on a bore-sized wall) is never called degenerate."""
    rng = np.random.default_rng(seed)
    _, pts = lookup(name).random_patch(rng, 12)
    pts = pts + rng.normal(0.0, 1e-3, pts.shape)
    prepare_points(_motion(seed, log_scale, log_shift)(pts), name)


def test_issue_examples() -> None:
    """Collinear along (1, 1, 1) (scikit-spatial's plane test) and a coplanar set rotated off
    the axes (it gave a cylinder of radius 2.5e9)."""
    t = np.linspace(-1.0, 1.0, 10)[:, None]
    with pytest.raises(DegenerateError, match="points are collinear; a plane"):
        fit(t * np.ones(3), "plane")
    rng = np.random.default_rng(0)
    flat = np.column_stack([rng.uniform(-0.1, 0.1, (20, 2)), np.zeros(20)])
    rot = random_rotation(rng)
    with pytest.raises(DegenerateError, match="points are coplanar; a cylinder"):
        fit(flat @ rot.T + [0.3, -0.2, 1.0], "cylinder")
