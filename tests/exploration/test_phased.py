"""The USD-then-jump skeleton (:mod:`tactile_opt.exploration.phased`): the path after paths
that went nowhere (an arm at its joint limits, where the free side can be the blocked one)."""

from __future__ import annotations

import numpy as np
from touch_cases import bore_map

from tactile_opt.environments import generic
from tactile_opt.exploration.searches import SemiRandomSearch
from tactile_opt.exploration.strategy import View

SIGMA = 1e-3
DRAWS = 200


def _after_idle(idle: int) -> np.ndarray:
    """Cosines between the free side of a touched bore wall and the next path's direction,
    over ``DRAWS`` draws, after ``idle`` paths in a row that neither moved nor touched."""
    m, env = bore_map(SIGMA), generic()
    tip = m.points[0]
    inward = -np.r_[tip[:2], 0.0] / np.linalg.norm(tip[:2])
    s = SemiRandomSearch(rng=np.random.default_rng(0))
    s.phase, s._last_touch, s._last_free = "jump", tip.copy(), inward
    view = View(m, tip + 0.005 * inward, env.workspace, 0.01, lambda pid: True)
    out = []
    for _ in range(DRAWS):
        s._idle = idle
        (path,) = s.next_path(view)
        out.append(float(path.direction @ inward))
    return np.array(out)


def test_after_one_idle_path_the_next_leaves_the_wall() -> None:
    assert np.all(_after_idle(1) >= 0.0)


def test_after_two_idle_paths_both_sides_are_tried() -> None:
    """Towards the wall too: a touch is a way out of a joint-limit corner (the arm's Table I,
    `paper` errors: three runs ended "stuck" after 25 paths away from the wall)."""
    cos = _after_idle(2)
    assert 0.3 < np.mean(cos < 0.0) < 0.7
