"""The geometric probe: exact contacts, noise statistics, arcs, tip radius, limits, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_opt.environments import generic, junction
from tactile_opt.errors import (
    DegenerateError,
    InvalidInputError,
    OutsideFreeSpaceError,
    OutsideWorkspaceError,
)
from tactile_opt.probing import GeometricProbe, Prober

JUNCTION = junction()
GENERIC = generic()


def probe(env=JUNCTION, seed=0, **kw) -> GeometricProbe:
    return GeometricProbe(env, rng=np.random.default_rng(seed), **kw)


def test_is_a_prober() -> None:
    assert isinstance(probe(), Prober)


def test_horizontal_line_touches_the_main_bore_exactly() -> None:
    p = probe(noise=0.0)
    r = p.move_line([1.0, 0.0, 0.0])
    assert r.status == "contact" and r.touch.label == "main_bore"
    np.testing.assert_allclose(r.touch.point, [0.115, 0.0, -0.2], atol=1e-12)
    assert r.length == pytest.approx(0.115 + p.retract)
    np.testing.assert_allclose(p.position, [0.115 - p.retract, 0.0, -0.2], atol=1e-12)
    np.testing.assert_allclose(r.touch.normal, [1.0, 0.0, 0.0], atol=1e-12)


unit = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1)


@given(st.lists(unit, min_size=1, max_size=6), st.sampled_from([JUNCTION, GENERIC]))
def test_contacts_lie_on_the_wall_and_the_path_is_free(dirs, env) -> None:
    p = probe(env, noise=0.0)
    for d in dirs:
        r = p.move_line(d)
        if r.contact:
            assert abs(env.signed_distance(r.touch.true_point[None])[0]) < 1e-9
        # every travelled point is in the free space (up to the contact) and the workspace
        seg = r.path[:2]
        ts = np.linspace(0.0, 1.0, 50)[:-1]
        pts = seg[0] + ts[:, None] * (seg[1] - seg[0])
        assert env.contains(pts).all()
        assert env.workspace.contains(pts).all()


def test_noise_has_the_requested_sigma() -> None:
    sigma = 0.001
    p = probe(noise=sigma, seed=7)
    rng = np.random.default_rng(8)
    err = []
    for _ in range(600):
        d = rng.normal(size=3)
        r = p.move_line(d)
        if r.contact:
            err.append(r.touch.point - r.touch.true_point)
    err = np.array(err)
    n = err.size
    # the sample variance of n normal draws has relative sd sqrt(2/n): allow 4 sd
    assert abs(err.var() / sigma**2 - 1.0) < 4 * math.sqrt(2.0 / n)
    assert np.all(np.abs(err.mean(axis=0)) < 4 * sigma / math.sqrt(len(err)))


def test_same_seed_same_touches() -> None:
    def run(seed: int) -> np.ndarray:
        p = probe(seed=seed)
        rng = np.random.default_rng(seed)
        return np.array([p.move_line(rng.normal(size=3)).end for _ in range(10)])

    np.testing.assert_array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


def test_arc_contact_is_where_the_circle_first_meets_the_wall() -> None:
    # generic shape: swing the tip from (0, 0, 0.05) about the horizontal y axis through
    # (0, 0, 0.2) (radius 0.15 m); it first meets the cylinder x = -0.115 at sin θ = 0.115/0.15
    p = probe(GENERIC, noise=0.0)
    p.reset([0.0, 0.0, 0.05])
    r = p.move_arc([0.0, 0.0, 0.2], [0.0, 1.0, 0.0])
    assert r.contact and r.touch.label == "body"
    theta = math.asin(0.115 / 0.15)
    np.testing.assert_allclose(
        r.touch.true_point, [-0.115, 0.0, 0.2 - 0.15 * math.cos(theta)], atol=1e-9
    )
    assert r.length == pytest.approx(0.15 * theta + p.retract, abs=1e-9)
    assert abs(GENERIC.signed_distance(r.touch.true_point[None])[0]) < 1e-9


def test_arc_without_contact_stops_at_max_angle() -> None:
    p = probe(GENERIC, noise=0.0)
    p.reset([0.0, 0.0, 0.05])
    r = p.move_arc([0.03, 0.0, 0.0], [0.0, 0.0, 1.0], max_angle=1.0)
    assert r.status == "max_travel" and r.touch is None
    assert r.length == pytest.approx(0.03)
    np.testing.assert_allclose(
        p.position, [0.03 - 0.03 * math.cos(1.0), -0.03 * math.sin(1.0), 0.05], atol=1e-12
    )


def test_arc_on_its_axis_is_degenerate() -> None:
    p = probe(GENERIC)
    with pytest.raises(DegenerateError, match="no radius"):
        p.move_arc(GENERIC.start, [0.0, 0.0, 1.0])


def test_workspace_limits_the_motion() -> None:
    p = probe(noise=0.0)
    r = p.move_line([0.0, 0.0, 1.0])  # up the bore: nothing to touch
    assert r.status == "workspace" and r.touch is None
    assert p.workspace.contains(p.position[None])[0]
    assert not p.workspace.contains((p.position + 1e-5 * np.array([0, 0, 1.0]))[None])[0]
    r = probe(noise=0.0).move_line([0.0, 0.0, 1.0], max_travel=0.1)
    assert r.status == "max_travel" and r.length == pytest.approx(0.1)


def test_tip_radius_reports_the_centre() -> None:
    r_tip = 0.003
    p = probe(noise=0.0, tip_radius=r_tip)
    r = p.move_line([1.0, 0.0, 0.0])
    np.testing.assert_allclose(r.touch.point, [0.115 - r_tip, 0.0, -0.2], atol=1e-12)
    np.testing.assert_allclose(r.touch.true_wall_point, [0.115, 0.0, -0.2], atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"noise": -1.0}, InvalidInputError, "noise must be finite and >= 0"),
        ({"noise": float("nan")}, InvalidInputError, "noise must be finite and >= 0"),
        ({"retract": 0.0}, InvalidInputError, "retract must be finite and > 0"),
        ({"start": (0.5, 0.0, -0.2)}, OutsideFreeSpaceError, "is not in the free space"),
        ({"start": (0.0, 0.0, 0.5)}, OutsideWorkspaceError, "is outside the workspace"),
    ],
)
def test_bad_probe(kwargs, error, message) -> None:
    with pytest.raises(error, match=message):
        probe(**kwargs)


def test_bad_rng_and_direction() -> None:
    with pytest.raises(InvalidInputError, match="rng must be a numpy.random.Generator"):
        GeometricProbe(JUNCTION, rng=0)  # type: ignore[arg-type]
    with pytest.raises(DegenerateError, match="direction must be non-zero"):
        probe().move_line([0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="direction must be finite"):
        probe().move_line([np.nan, 0.0, 0.0])
