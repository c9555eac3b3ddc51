"""The arm's workspace: membership by definition and exact exit distances."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_opt.errors import DegenerateError, InvalidInputError
from tactile_opt.probing.workspace import LINK_LENGTHS, Workspace

FIXED = Workspace((0.0, 0.0, 0.0))
SWEPT = Workspace((0.0, 0.0, 0.1), stroke=1.0, stroke_axis=(0.0, 0.0, -1.0))


def brute_contains(ws: Workspace, p: np.ndarray) -> np.ndarray:
    """Definition: some shoulder position on the stroke puts p in the shell."""
    s = np.linspace(0.0, ws.stroke, 2001)
    centres = ws.shoulder + s[:, None] * ws.stroke_axis
    d = np.linalg.norm(p[:, None, :] - centres[None], axis=2)
    return np.any((d >= ws.inner_radius) & (d <= ws.outer_radius), axis=1)


def test_shell_radii_are_the_papers_links() -> None:
    assert FIXED.outer_radius == pytest.approx(sum(LINK_LENGTHS))
    assert FIXED.inner_radius == pytest.approx(0.2032 - 0.1524)


@pytest.mark.parametrize("ws", [FIXED, SWEPT])
def test_contains_matches_definition(ws: Workspace) -> None:
    rng = np.random.default_rng(3)
    p = rng.uniform(-0.6, 0.6, size=(3000, 3))
    got = ws.contains(p)
    want = brute_contains(ws, p)
    # the brute force discretises the stroke: disagreements only within its resolution
    resolution = ws.stroke / 2000 + 1e-12
    lo, hi = ws._distance_range(p)
    near = (np.abs(lo - ws.outer_radius) < resolution) | (np.abs(hi - ws.inner_radius) < resolution)
    assert np.all((got == want) | near)
    assert got.any() and (~got).any()


unit = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1)


@given(st.sampled_from([FIXED, SWEPT]), unit, st.integers(0, 10_000))
def test_exit_distance_is_the_first_exit(ws: Workspace, direction, seed: int) -> None:
    rng = np.random.default_rng(seed)
    while True:
        o = rng.uniform(-0.4, 0.4, 3) + ws.shoulder
        if ws.contains(o[None])[0]:
            break
    d = np.asarray(direction) / np.linalg.norm(direction)
    t = ws.exit_distance(o[None], d[None])[0]
    step = 1e-4
    ts = np.arange(0.0, t, step)
    assert ws.contains(o + ts[:, None] * d).all()
    beyond = o + (t + np.array([step]))[:, None] * d
    assert not ws.contains(beyond)[0]


def test_exit_from_outside_is_zero() -> None:
    o = np.array([[1.0, 0.0, 0.0]])
    assert FIXED.exit_distance(o, [[1.0, 0.0, 0.0]])[0] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"shoulder": (0, 0, np.nan)}, InvalidInputError, "Workspace shoulder must be finite"),
        ({"shoulder": (0, 0)}, InvalidInputError, r"must have shape \(3,\)"),
        (
            {"shoulder": (0, 0, 0), "link_lengths": (0.2, -1)},
            InvalidInputError,
            "link_lengths must be two positive",
        ),
        ({"shoulder": (0, 0, 0), "stroke": -1.0}, InvalidInputError, "stroke must be finite"),
        (
            {"shoulder": (0, 0, 0), "stroke_axis": (0, 0, 0)},
            DegenerateError,
            "stroke_axis must be non-zero",
        ),
    ],
)
def test_bad_workspace(kwargs, error, message) -> None:
    with pytest.raises(error, match=message):
        Workspace(**kwargs)


@pytest.mark.parametrize("ws", [FIXED, SWEPT])
def test_samples_are_uniform_in_the_workspace(ws: Workspace) -> None:
    rng = np.random.default_rng(0)
    pts = ws.sample(rng, 4000)
    assert pts.shape == (4000, 3) and brute_contains(ws, pts).all()
    lo, hi = ws.bounds()
    assert np.all(pts >= lo) and np.all(pts <= hi)
    # uniform: the share of samples in the upper half-space z > shoulder matches its volume
    # share, estimated by plain rejection from the box (binomial error, 5 sigma)
    box = rng.uniform(lo, hi, (40000, 3))
    inside = box[ws.contains(box)]
    expected = float(np.mean(inside[:, 2] > ws.shoulder[2]))
    share = float(np.mean(pts[:, 2] > ws.shoulder[2]))
    assert abs(share - expected) < 5 * np.sqrt(expected * (1 - expected) / 4000) + 0.01
    # a mask restricts the region
    ball = ws.sample(rng, 200, within=lambda p: np.linalg.norm(p - ws.shoulder, axis=1) < 0.2)
    assert np.all(np.linalg.norm(ball - ws.shoulder, axis=1) < 0.2)


def test_sampling_errors() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(DegenerateError, match=r"only 0 of 10 points accepted in 2 rounds"):
        FIXED.sample(rng, 10, within=lambda p: np.zeros(len(p), dtype=bool), max_rounds=2)
    with pytest.raises(InvalidInputError, match=r"n must be a positive integer, got 0"):
        FIXED.sample(rng, 0)
    with pytest.raises(InvalidInputError, match=r"rng must be a numpy Generator, got int"):
        FIXED.sample(3, 10)
