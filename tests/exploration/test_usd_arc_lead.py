"""USD ``arc_lead``: the swing starts part way down its circle; same vertices, shorter path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from touch_cases import floor_box

from tactile_opt.errors import InvalidInputError
from tactile_opt.exploration import Arc, Line, MoveTo, UsdLattice, execute
from tactile_opt.probing import GeometricProbe

SIGMA = 0.001
SPACING = 0.04
LEAD = 0.9


def _grow(seed: int, lead: float, n: int = 20) -> tuple[np.ndarray, float, int, list]:
    """Lattice vertices, total probe path [m], paths executed and the paths themselves."""
    probe = GeometricProbe(floor_box(), rng=np.random.default_rng(seed), noise=SIGMA)
    first = execute(probe, [Line([0.0, 0.0, -1.0])])[-1]
    lat = UsdLattice(SPACING, first.touch.point, -first.touch.approach,
                     np.random.default_rng(seed), arc_lead=lead)
    total, paths = 0.0, []
    while lat.n_vertices < n:
        path = lat.next_path()
        if path is None:
            break
        paths.append(path)
        results = execute(probe, path)
        total += sum(r.length for r in results)
        hit = results[-1].touch
        lat.observe(None if hit is None else hit.point, hit is not None and len(results) == 2, None)
    return np.asarray(lat.points), total, len(paths), paths


@pytest.mark.parametrize("seed", [0, 1])
def test_a_lead_builds_the_same_vertices_on_a_shorter_path(seed: int) -> None:
    full, full_len, full_n, _ = _grow(seed, 0.0)
    lead, lead_len, lead_n, _ = _grow(seed, LEAD)
    assert len(full) == len(lead) == 20 and full_n == lead_n
    # a flat wall is touched 90° down every swing, with or without the lead
    np.testing.assert_allclose(lead, full, atol=SIGMA)
    np.testing.assert_allclose(lead[:, 2], 0.0, atol=5 * SIGMA)
    # the arc before the lead is replaced by the (shorter) straight move to its start: the
    # saving per swing is between 0.5 and 1 arc of h·lead (about 0.65 measured)
    saved = full_len - lead_len
    assert 0.5 * SPACING * LEAD * full_n < saved < SPACING * LEAD * full_n


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``v`` rotated by ``angle`` about the unit ``axis`` (right hand, Rodrigues)."""
    return (v * math.cos(angle) + np.cross(axis, v) * math.sin(angle)
            + axis * float(axis @ v) * (1.0 - math.cos(angle)))


def test_the_swing_starts_lead_down_the_circle_and_is_shortened_by_it() -> None:
    _, _, _, paths = _grow(3, LEAD, n=8)
    assert len(paths) >= 6
    for move, arc in paths:
        assert isinstance(move, MoveTo) and isinstance(arc, Arc)
        assert arc.max_angle == pytest.approx(math.pi - LEAD)
        r = np.asarray(move.target) - np.asarray(arc.center)
        assert abs(float(r @ arc.axis)) < 1e-12  # in the swing plane
        h = float(np.linalg.norm(r))
        # LEAD below the free normal (+z, as estimated from noisy vertices)...
        assert float(r[2]) / h == pytest.approx(math.cos(LEAD), abs=10 * SIGMA / SPACING)
        # ... on the side the arc turns to: the floor is 90° - LEAD further on
        down = _rotate(r, np.asarray(arc.axis), 0.5 * math.pi - LEAD)
        assert abs(float(down[2])) / h < 10 * SIGMA / SPACING


@pytest.mark.parametrize("lead", [-0.1, 0.5 * math.pi, 2.0, float("nan"), float("inf")])
def test_bad_arc_lead(lead: float) -> None:
    with pytest.raises(InvalidInputError, match=r"arc_lead must be in \[0, pi/2\)"):
        UsdLattice(SPACING, np.zeros(3), np.array([0.0, 0.0, 1.0]), np.random.default_rng(0),
                   arc_lead=lead)
