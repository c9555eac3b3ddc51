"""Info-gain's completeness test on spheres: a ball is not finished by one side of it, and a
cap closing a bore is a wall only on its own side of the equator."""

from __future__ import annotations

import numpy as np
import pytest
from touch_cases import explored_generic

from tactile_opt.environments import generic
from tactile_opt.errors import InvalidInputError
from tactile_opt.exploration import InfoGainSearch, View
from tactile_opt.segmentation import MapState

SIGMA = 1e-3
GENERIC = generic()
RADIUS = 0.115  # the generic shape's cap and body


def _lower_cap_state(**options) -> tuple[InfoGainSearch, View]:
    """Only the cap mapped, from 20 touches on its lower part (south of 23°), the tip
    having stayed inside the ball: the map is a closed sphere — a ball-shaped cavity."""
    rng = np.random.default_rng(4)
    u = rng.normal(size=(20, 3))
    u[:, 2] = -np.abs(u[:, 2]) - 1.0
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    pts = RADIUS * u + rng.normal(0, SIGMA, (20, 3))
    m = MapState(sigma=SIGMA)
    m.extend(pts)
    strat = InfoGainSearch(rng=np.random.default_rng(0), **options)
    strat.visited = [np.array([0.0, 0.0, -0.05 + 0.01 * k]) for k in range(5)]
    strat._travelled = [np.vstack(strat.visited)]
    strat._free_at = {i: -u[i] for i in range(20)}
    return strat, View(m, strat.visited[-1], GENERIC.workspace, 0.01, lambda pid: False)


def test_the_touches_are_what_the_test_says() -> None:
    strat, view = _lower_cap_state()
    assert [p.kind for p in view.map.primitives] == ["sphere"]
    assert not strat.caps(view)  # no bore: no cap relation
    z = view.map.points[:, 2] / RADIUS
    assert z.max() < -0.39  # every touch well south of the equator


def test_a_sphere_touched_on_one_side_is_not_covered() -> None:
    strat, view = _lower_cap_state()
    q = strat.uncovered(view)
    # the untouched northern part is flagged: nothing there lies within one radius of a touch
    assert q.shape[0] > 0 and q[:, 2].max() > 0.5 * RADIUS
    d = np.min(np.linalg.norm(q[:, None, :] - view.map.points[None], axis=2), axis=1)
    assert d.min() > view.map.primitives[0].primitive.radius
    assert not strat.complete(view)


def test_with_the_plain_coverage_one_side_would_pass() -> None:
    # the behaviour this replaced: the 0.25 m coverage exceeds the ball's 0.23 m diameter
    strat, view = _lower_cap_state(sphere_coverage=0.25 / RADIUS + 0.1)
    assert strat.uncovered(view).shape == (0, 3)


@pytest.mark.slow
def test_a_cap_tangent_to_the_bore_is_a_wall_on_its_own_side_only(monkeypatch) -> None:
    # the body touched only above z = 0.2 m: no touch within a radius of the cap's north pole
    strat, view = explored_generic(SIGMA, body_above=0.2)
    prims = view.map.primitives
    caps = strat.caps(view)
    (k,) = caps
    assert prims[k].kind == "sphere" and prims[k].relations[0].relation == "sphere-tangent-cylinder"
    centre, axis = caps[k]
    assert axis @ np.array([0.0, 0.0, 1.0]) > 0.99  # into the bore (the body is at z > 0)
    assert strat.uncovered(view).shape == (0, 3) and strat.complete(view)
    # without the cap trim the sphere's northern half, inside the body where no touch can
    # ever land, is asked to be touched
    monkeypatch.setattr(InfoGainSearch, "caps", staticmethod(lambda view: {}))
    q = strat.uncovered(view)
    assert q.shape[0] > 0
    assert np.all((q - centre) @ axis > 0.0)
    assert np.allclose(np.linalg.norm(q - centre, axis=1), RADIUS, atol=5 * SIGMA)


@pytest.mark.parametrize("value", [0.0, -1.0, np.nan])
def test_a_bad_sphere_coverage_raises(value: float) -> None:
    with pytest.raises(InvalidInputError, match="sphere_coverage"):
        InfoGainSearch(rng=np.random.default_rng(0), sphere_coverage=value)
