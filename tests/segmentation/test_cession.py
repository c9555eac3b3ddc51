"""Cession (:mod:`tactile_opt.segmentation.cession`): a region grown over two walls gives the
points another region explains back to it, and two right regions stay as they are.

The walls are those of the junction deep below its lateral opening: the main bore (r 0.11 m)
on one side and the lateral bore (r 0.085 m, 5° off the main axis) on the other, where one
tilted cylinder between the two holds both sides at the σ of a 2 % rough wall (2.4 mm; the
touches carry 1 mm of noise)."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from tactile_opt.fitting import fit
from tactile_opt.geometry import Cylinder
from tactile_opt.segmentation.cession import cede_all
from tactile_opt.segmentation.regions import RegionSet
from tactile_opt.segmentation.settings import MapSettings

SIGMA = 0.0024
NOISE = 0.001
MAIN = Cylinder([0, 0, 0], [0, 0, 1], 0.11)
LATERAL = Cylinder([0, 0, 0], [np.sin(np.radians(5)), 0, -np.cos(np.radians(5))], 0.085)


def _wall(rng: np.random.Generator, c: Cylinder, other: Cylinder, n: int, z: tuple) -> np.ndarray:
    """``n`` noisy touches of ``c`` between heights ``z``, outside ``other`` (the union's
    wall)."""
    e1 = np.cross(c.axis, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(c.axis, e1)
    out: list[np.ndarray] = []
    while len(out) < n:
        phi, h = rng.uniform(0, 2 * np.pi), rng.uniform(*z)
        p = c.point + h / c.axis[2] * c.axis + c.radius * (np.cos(phi) * e1 + np.sin(phi) * e2)
        if other.signed_distance(p[None, :])[0] > 4 * NOISE:
            out.append(p)
    return np.array(out) + rng.normal(0.0, NOISE, (n, 3))


def _regions(seed: int, mixed: bool) -> tuple[RegionSet, int, int]:
    """The main bore's upper wall as one region (60 touches); deep down, 20 main-bore and 30
    lateral touches: with ``mixed`` one region of all 50, else the 30 lateral ones alone (the
    20 main-bore ones join the main bore's region)."""
    rng = np.random.default_rng(seed)
    top = _wall(rng, MAIN, LATERAL, 60, (-0.3, 0.3))
    deep_main = _wall(rng, MAIN, LATERAL, 20, (-1.0, -0.4))
    deep_lateral = _wall(rng, LATERAL, MAIN, 30, (-1.0, -0.4))
    rs = RegionSet(MapSettings(SIGMA))
    for p in np.vstack([top, deep_main, deep_lateral]):
        rs.append(p)
    first = np.arange(60) if mixed else np.arange(80)
    second = np.arange(60, 110) if mixed else np.arange(80, 110)
    a = rs.new_region(first, fit(rs.points[first], "cylinder", sigma=SIGMA))
    b = rs.new_region(second, fit(rs.points[second], "cylinder", sigma=SIGMA))
    return rs, a, b


def _settled(rs: RegionSet) -> bool:
    """:func:`cede_all` repeated until it changes nothing, within the map's consolidation
    rounds (the map runs its passes to a fixed point, for at most that many rounds); whether
    the first round ceded."""
    first = None
    for _ in range(rs.settings.consolidation_rounds):
        changed = cede_all(rs)
        first = changed if first is None else first
        if not changed:
            return first
    raise AssertionError("cession did not settle")


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
# seeds whose block once kept a lateral touch outside the main bore's gate with it (43, 48),
# carried touches of the giver's own wall (100, 112), left a deep main-bore touch just beyond
# the main bore's trusted extrapolation in the rest (213), or needed a second round (2001)
@example(seed=43)
@example(seed=48)
@example(seed=100)
@example(seed=112)
@example(seed=213)
@example(seed=2001)
def test_a_region_over_two_walls_cedes_the_main_bores_touches(seed: int) -> None:
    rs, a, b = _regions(seed, mixed=True)
    assert rs.regions[b].fit.primitive.radius > 0.112  # between the two bores: neither
    assert _settled(rs)
    main, lateral = rs.regions[a], rs.regions[b]
    # every touch goes to its own bore, but those both final gates explain may go to either:
    # where the lateral bore's surface, extended, crosses the main bore's wall (a gate is 3σ
    # of the wall and of the fit's prediction, up to 3√2·σ, 10 mm, where the prediction is
    # uncertain)
    own, side = np.arange(80), np.arange(80, 110)
    in_lateral, _ = rs.gated(lateral, rs.pts[own], rs.reach)
    in_main, _ = rs.gated(main, rs.pts[side], rs.reach)
    assert np.all(np.isin(own[~in_lateral], main.indices))
    assert np.all(np.isin(side[~in_main], lateral.indices))
    assert len(lateral.indices) >= 20
    # the lateral bore's radius within 3 of its standard deviations (1.2–2 mm: σ 2.4 mm, about
    # 30 touches on a patch); the main bore's within the map's 1 % (its σ is 0.26 mm, but
    # touches of the other wall within its gate pull it by up to 0.8 mm)
    std = lateral.fit.std["radius"]
    assert abs(lateral.fit.primitive.radius - LATERAL.radius) <= 3 * std
    assert abs(main.fit.primitive.radius - MAIN.radius) <= 0.01 * MAIN.radius


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_two_right_regions_cede_nothing(seed: int) -> None:
    rs, _, _ = _regions(seed, mixed=False)
    before = {rid: sorted(r.indices) for rid, r in rs.regions.items()}
    assert not cede_all(rs)
    assert {rid: sorted(r.indices) for rid, r in rs.regions.items()} == before
