"""Best Cone jumps (:class:`tactile_opt.exploration.searches.BestConeSearch`): a jump does not
graze the identified wall it starts from (``min_jump``), avoids where the map predicts an
explored identified wall (``avoid_explored``) and is not held off by the touches of a wall
not yet identified (``seek_unidentified``)."""

from __future__ import annotations

import functools

import numpy as np
from touch_cases import GENERIC_RADIUS, bore_map

from tactile_opt.environments import generic, get
from tactile_opt.exploration.searches import BestConeSearch
from tactile_opt.exploration.strategy import View
from tactile_opt.segmentation import MapState

SIGMA = 1e-3
MIN_JUMP = 0.08


def _chord(tip: np.ndarray, d: np.ndarray) -> float:
    """Distance from ``tip`` (inside the generic body, radius 0.115 m, axis z) along ``d`` to
    its wall [m] (inf along the axis)."""
    dxy = d[:2]
    a, b = dxy @ dxy, 2.0 * tip[:2] @ dxy
    c = tip[:2] @ tip[:2] - GENERIC_RADIUS**2
    return float((-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)) if a > 1e-12 else np.inf


def _jumps(min_jump: float, avoid: int = 0) -> list[float]:
    """The chord of the jump from each of the 20 touches of the identified bore map
    (``avoid``: the ``avoid_explored`` re-solves)."""
    m, env = bore_map(SIGMA), generic()
    out = []
    for tip in m.points:
        inward = -np.r_[tip[:2], 0.0] / np.linalg.norm(tip[:2])
        s = BestConeSearch(rng=np.random.default_rng(0), min_jump=min_jump, avoid_explored=avoid)
        s._last_touch, s._last_free = tip.copy(), inward
        d = s.jump_direction(View(m, tip, env.workspace, 0.01, lambda pid: True))
        out.append(_chord(tip, d))
    return out


def test_jumps_leave_the_identified_wall() -> None:
    """From every touch of an identified bore the jump travels at least ``min_jump`` before
    the wall (less 1 cm: the prediction starts 5 mm off the wall, on a map within mm of the
    truth); without the rule, the widest empty cone hugs the wall on some of them. The
    ``avoid_explored`` re-solves alone keep the jumps off it too (a grazing jump lands next
    to the bore's touches)."""
    assert min(_jumps(MIN_JUMP)) >= MIN_JUMP - 0.01
    assert min(_jumps(0.0)) < 0.5 * MIN_JUMP
    assert min(_jumps(0.0, avoid=4)) >= MIN_JUMP - 0.01


@functools.cache
def _reducer_touches(n_pipe: int, n_taper: int) -> tuple:
    """A reducer (draw 42) and ``n_pipe`` noisy touches on its two pipes plus ``n_taper`` on
    its taper, each from a ray cast from a random free point of the workspace: the points
    (N, 3), their free directions (N, 3), their walls' labels and their map."""
    env = get("reducer@42")
    rng = np.random.default_rng(42)
    pts: list[np.ndarray] = []
    free: list[np.ndarray] = []
    labels: list[str] = []
    while len(pts) < n_pipe + n_taper:
        o = rng.uniform([-0.3, -0.3, -2.5], [0.3, 0.3, 2.5], size=(2000, 3))
        o = o[(env.signed_distance(o) < -0.01) & env.workspace.contains(o)]
        d = rng.normal(size=o.shape)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        hits = env.cast_rays(o, d)
        for k in np.flatnonzero(hits.hit):
            taper = hits.labels[k] == "taper"
            wanted = labels.count("taper") < n_taper if taper else len(pts) - labels.count(
                "taper") < n_pipe  # fmt: skip
            if wanted and env.workspace.contains(hits.points[k][None])[0]:
                pts.append(hits.points[k])
                free.append(-d[k])
                labels.append(str(hits.labels[k]))
    points = np.asarray(pts) + rng.normal(0, SIGMA, (len(pts), 3))
    m = MapState(sigma=SIGMA)
    m.extend(points)
    return env, points, np.asarray(free), labels, m


def _landings(seek: bool, avoid: int, n_taper: int) -> list[str]:
    """Where the jumps from the first 40 pipe touches of :func:`_reducer_touches` land (the
    true wall's label, ``*`` when within a USD spacing of a touch), with the pipes' cylinders
    identified and nothing else."""
    env, pts, free, labels, m = _reducer_touches(80, n_taper)

    def identified(pid: int) -> bool:
        mp = m.primitive(pid)
        return mp.kind == "cylinder" and sum(labels[i] != "taper" for i in mp.indices) > 15

    free_at = dict(enumerate(free))
    out = []
    for i in [i for i, lab in enumerate(labels) if lab != "taper"][:40]:
        s = BestConeSearch(rng=np.random.default_rng(0), seek_unidentified=seek,
                           avoid_explored=avoid)  # fmt: skip
        s._last_touch, s._last_free, s._free_at = pts[i].copy(), free[i], free_at
        d = s.jump_direction(View(m, pts[i], env.workspace, 0.01, identified))
        hit = env.cast_rays((pts[i] + 0.005 * free[i])[None], d[None])
        if hit.hit[0]:
            near = np.min(np.linalg.norm(pts - hit.points[0], axis=1)) < s.spacing
            out.append(str(hit.labels[0]) + ("*" if near else ""))
    return out


def test_jumps_avoid_the_explored_pipes() -> None:
    """With both pipes of a reducer identified, ``avoid_explored`` re-solves the jumps the map
    predicts to land next to the pipes' own touches: fewer than half as many land there
    (measured: 9 of 39 landings without the rule, 3 with it)."""
    explored = {a: sum(lab.endswith("*") for lab in _landings(False, a, 0)) for a in (0, 4)}
    assert explored[4] < 0.5 * explored[0]


def test_jumps_seek_the_unidentified_taper() -> None:
    """The taper's 10 touches (not an identified primitive) close its directions to the
    paper's cone but not with ``seek_unidentified``: more jumps land on it (measured: 8 of
    39 landings against 11)."""
    taper = {seek: sum(lab.startswith("taper") for lab in _landings(seek, 4, 10))
             for seek in (False, True)}  # fmt: skip
    assert taper[True] > taper[False]
