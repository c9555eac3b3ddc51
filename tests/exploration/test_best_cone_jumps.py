"""Best Cone jumps (:class:`tactile_opt.exploration.searches.BestConeSearch`): a jump does not
graze the identified wall it starts from (``min_jump``)."""

from __future__ import annotations

import numpy as np
from touch_cases import GENERIC_RADIUS, bore_map

from tactile_opt.environments import generic
from tactile_opt.exploration.searches import BestConeSearch
from tactile_opt.exploration.strategy import View

SIGMA = 1e-3
MIN_JUMP = 0.08


def _chord(tip: np.ndarray, d: np.ndarray) -> float:
    """Distance from ``tip`` (inside the generic body, radius 0.115 m, axis z) along ``d`` to
    its wall [m] (inf along the axis)."""
    dxy = d[:2]
    a, b = dxy @ dxy, 2.0 * tip[:2] @ dxy
    c = tip[:2] @ tip[:2] - GENERIC_RADIUS**2
    return float((-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)) if a > 1e-12 else np.inf


def _jumps(min_jump: float) -> list[float]:
    """The chord of the jump from each of the 20 touches of the identified bore map."""
    m, env = bore_map(SIGMA), generic()
    out = []
    for tip in m.points:
        inward = -np.r_[tip[:2], 0.0] / np.linalg.norm(tip[:2])
        s = BestConeSearch(rng=np.random.default_rng(0), min_jump=min_jump)
        s._last_touch, s._last_free = tip.copy(), inward
        d = s.jump_direction(View(m, tip, env.workspace, 0.01, lambda pid: True))
        out.append(_chord(tip, d))
    return out


def test_jumps_leave_the_identified_wall() -> None:
    """From every touch of an identified bore the jump travels at least ``min_jump`` before
    the wall (less 1 cm: the prediction starts 5 mm off the wall, on a map within mm of the
    truth); without the rule, the widest empty cone hugs the wall on some of them."""
    assert min(_jumps(MIN_JUMP)) >= MIN_JUMP - 0.01
    assert min(_jumps(0.0)) < 0.5 * MIN_JUMP
