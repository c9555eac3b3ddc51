"""The wall's free-side normal at the last touch (``free_side_normal``).

Right after a touch the tip rests on the wall and the measured touch point lies within the
sensing noise of it, on either side. Oriented towards the tip, the normal pointed into the wall
for about one touch in twenty, and the next jump touched the same spot again (a reducer run,
development draw 8503: 5 of 101 touches were such 1–3 mm jumps). The reverse approach
direction orients it instead.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import generic
from tactile_opt.exploration import View
from tactile_opt.exploration.strategy import free_side_normal
from tactile_opt.geometry import Cylinder

WORKSPACE = generic().workspace
RADIUS = 0.1  # bore radius [m]
NOISE = 0.001  # sensing noise σ [m]; the touch is displaced by up to 3σ


def _view(position: np.ndarray, primitive: object | None) -> View:
    found = None if primitive is None else SimpleNamespace(primitive=primitive)
    state = SimpleNamespace(primitives=(), points=np.empty((0, 3)), explains=lambda p: found)
    return View(state, position, WORKSPACE, 0.01, lambda pid: False)


@settings(max_examples=60, deadline=None)
@given(
    phi=st.floats(0.0, 2 * np.pi),
    z=st.floats(-0.5, 0.5),
    offset=st.floats(-3 * NOISE, 3 * NOISE),
    tilt=st.floats(-1.3, 1.3),
)
def test_the_normal_at_a_noisy_touch_points_off_the_wall(
    phi: float, z: float, offset: float, tilt: float
) -> None:
    """The tip on a bore's wall, the measured touch up to 3σ off it along the normal, either
    way; the approach came in at up to 75° from the wall's normal: the normal points into the
    bore, whichever side of the tip the noise put the touch on."""
    bore = Cylinder(np.zeros(3), np.array([0.0, 0.0, 1.0]), RADIUS)
    radial = np.array([np.cos(phi), np.sin(phi), 0.0])
    tip = RADIUS * radial + np.array([0.0, 0.0, z])
    touch = tip + offset * radial
    inward = -radial
    free = np.cos(tilt) * inward + np.sin(tilt) * np.array([0.0, 0.0, 1.0])  # reverse approach
    n = free_side_normal(_view(tip, bore), touch, free)
    assert n is not None
    assert float(n @ inward) > 0.99


def test_without_an_approach_the_normal_faces_the_tip() -> None:
    """With no approach direction to go by, the tip's side of the wall is the free side (the
    tip has moved off the wall since the touch)."""
    bore = Cylinder(np.zeros(3), np.array([0.0, 0.0, 1.0]), RADIUS)
    touch = np.array([RADIUS, 0.0, 0.0])
    n = free_side_normal(_view(np.array([0.02, 0.0, 0.1]), bore), touch, None)
    assert n is not None and float(n @ np.array([-1.0, 0.0, 0.0])) > 0.99
    outside = free_side_normal(_view(np.array([0.3, 0.0, 0.0]), bore), touch, None)
    assert outside is not None and float(outside @ np.array([1.0, 0.0, 0.0])) > 0.99


def test_a_touch_no_primitive_explains_keeps_the_approach() -> None:
    free = np.array([0.0, 0.0, 1.0])
    n = free_side_normal(_view(np.zeros(3), None), np.array([0.0, 0.0, -0.1]), free)
    assert n is free
    assert free_side_normal(_view(np.zeros(3), None), None, free) is None
