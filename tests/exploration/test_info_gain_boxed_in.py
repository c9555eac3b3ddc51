"""Info-gain on the edge of the workspace, facing out: it still picks a line that can move.

An elbow90 run (draw 107) ended "stuck" after 93 touches: a line that touched nothing took the
tip to the top of the arm's reach, the last wall's free side pointed out of the workspace, and
every direction drawn from that hemisphere had no room, 25 times in a row. The same run is now
identified at 94 touches.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import generic
from tactile_opt.exploration import InfoGainSearch, View

WORKSPACE = generic().workspace
MIN_TRAVEL = 0.02  # InfoGainSearch's default min_travel [m]


def _edge_view(depth: float) -> tuple[View, np.ndarray]:
    """A view with the tip ``depth`` [m] inside the top of the shoulder's reach (away from the
    stroke), and the outward unit vector there."""
    out = -np.asarray(WORKSPACE.stroke_axis, dtype=float)
    p = np.asarray(WORKSPACE.shoulder, dtype=float) + (WORKSPACE.outer_radius - depth) * out
    empty = SimpleNamespace(primitives=(), points=np.empty((0, 3)), explains=lambda p: None)
    return View(empty, p, WORKSPACE, 0.001, lambda pid: False), out


def _room(view: View, d: np.ndarray) -> float:
    return float(WORKSPACE.exit_distance(view.position[None, :], d[None, :])[0])


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), depth=st.floats(1e-6, 1e-3))
def test_a_roomy_direction_has_room_when_the_last_wall_faces_out(seed: int, depth: float) -> None:
    view, out = _edge_view(depth)
    strat = InfoGainSearch(rng=np.random.default_rng(seed))
    strat._last_touch = view.position  # a touch the (empty) map does not explain, whose
    strat._last_free = out  # free side (the reverse approach) points out of the workspace
    assert strat._wall_normal(view) is not None
    assert _room(view, strat._roomy_direction(view)) >= MIN_TRAVEL


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), depth=st.floats(1e-6, 1e-3))
def test_candidate_lines_keep_room_when_the_wall_filter_faces_out(seed: int, depth: float) -> None:
    """The candidate directions within ``allowed_half_angle`` of an outward free side all
    leave the workspace at once; the candidates fall back to the directions with room."""
    view, out = _edge_view(depth)
    strat = InfoGainSearch(rng=np.random.default_rng(seed))
    strat._last_touch, strat._last_free = view.position, out
    d = strat._directions(view)
    rooms = WORKSPACE.exit_distance(np.broadcast_to(view.position, d.shape), d)
    assert len(d) > 1 and np.all(rooms >= MIN_TRAVEL)
