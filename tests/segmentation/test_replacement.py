"""The replacement pass: pieces of one larger surface become that surface.

Each case samples a larger surface (a torus bend, a cone taper, an oval bore) with 1 mm
noise, cuts the touches into pieces along the surface and gives each piece the simpler kind
that explains it at the noise level (cylinders, spheres), as the map's seeds would. The pass
must turn the pieces into the generating kind with its dimensions within a few noise-derived
standard deviations, and must leave pieces of two different walls apart.
"""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.fitting import fit
from tactile_opt.geometry import Cone, Cylinder, EllipticCylinder, Plane, Torus
from tactile_opt.segmentation.regions import RegionSet
from tactile_opt.segmentation.replacement import adjacent_pairs, replace_by_larger
from tactile_opt.segmentation.seeds import simplest_explaining
from tactile_opt.segmentation.settings import MapSettings

NOISE = 0.001


def _pieces(pts: np.ndarray, coord: np.ndarray, n_pieces: int) -> list[np.ndarray]:
    """Row indices of ``pts`` cut into ``n_pieces`` runs of ``coord`` (a surface parameter)."""
    order = np.argsort(coord)
    return list(np.array_split(order, n_pieces))


def _region_set(pts: np.ndarray, pieces: list[np.ndarray], kinds: tuple[str, ...]) -> RegionSet:
    """A region set holding ``pts``, each piece a region of the simplest of ``kinds`` that
    explains it at the noise level (as a seed of the map would be)."""
    rs = RegionSet(MapSettings(NOISE, reach=0.3))
    for p in pts:
        rs.append(p)
    for piece in pieces:
        chosen = simplest_explaining(pts[piece], kinds, NOISE, max_release=0.0)
        assert chosen is not None, "a piece must fit a simpler kind"
        rs.new_region(piece, chosen[0])
    return rs


def _elbow(rng: np.random.Generator) -> tuple[Torus, np.ndarray, np.ndarray]:
    big, small = rng.uniform(0.25, 0.4), rng.uniform(0.08, 0.12)
    torus = Torus([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], big, small)
    pts = torus.sample(rng, 80, major_range=(0.0, np.pi / 2), minor_range=(0.0, 2 * np.pi))
    return torus, pts, np.arctan2(pts[:, 1], pts[:, 0])


def _taper(rng: np.random.Generator) -> tuple[Cone, np.ndarray, np.ndarray]:
    cone = Cone([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], np.radians(rng.uniform(10.0, 20.0)))
    pts = cone.sample(rng, 80, slant_range=(0.4, 0.6))
    return cone, pts, pts[:, 2]


def _oval(rng: np.random.Generator) -> tuple[EllipticCylinder, np.ndarray, np.ndarray]:
    ell = EllipticCylinder.from_eccentricity(
        [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], rng.uniform(0.1, 0.12), 0.5
    )
    pts = ell.sample(rng, 80, height_range=(-0.15, 0.15))
    return ell, pts, np.arctan2(pts[:, 1], pts[:, 0])


#: name -> (surface, kinds of the pieces, number of pieces); 80 touches cut into pieces of
#: 10-13 touches, about as many as a seed of the map holds.
CASES = {
    "cylinder chain -> torus": (_elbow, ("sphere", "cylinder"), 8),
    "spheres along a cone -> cone": (_taper, ("sphere",), 6),
    "cylinders on an oval bore -> elliptic cylinder": (_oval, ("cylinder",), 6),
}


def _noisy_case(name: str, seed: int) -> tuple[object, RegionSet]:
    make, piece_kinds, n_pieces = CASES[name]
    rng = np.random.default_rng(seed)
    truth, pts, coord = make(rng)
    pts = pts + rng.normal(0.0, NOISE, pts.shape) * truth.normal_at(pts)
    return truth, _region_set(pts, _pieces(pts, coord, n_pieces), piece_kinds)


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("seed", [0, 1])
def test_pieces_become_the_larger_surface(name: str, seed: int) -> None:
    truth, rs = _noisy_case(name, seed)
    assert replace_by_larger(rs)
    kinds = sorted(r.fit.kind for r in rs.regions.values())
    assert kinds == [truth.kind], [r.history for r in rs.regions.values()]
    (region,) = rs.regions.values()
    assert len(region.indices) >= 0.9 * rs.n
    for key, value in truth.dimensions().items():
        err = abs(region.fit.primitive.dimensions()[key] - value)
        # dimensions of a 7-parameter fit on ~60 touches: a few mm at most from 1 mm noise
        assert err <= max(5.0 * region.fit.std[key], 0.02 * abs(value)), key


def test_pieces_of_two_walls_stay_apart() -> None:
    """A bore and a plate across it: no larger kind explains both at the noise level."""
    rng = np.random.default_rng(3)
    cyl = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1)
    bore = cyl.sample(rng, 30, height_range=(0.02, 0.2))
    plate = Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]).sample(rng, 20, radius=0.09)
    pts = np.vstack([bore, plate]) + rng.normal(0.0, NOISE, (50, 3))
    rs = RegionSet(MapSettings(NOISE, reach=0.3))
    for p in pts:
        rs.append(p)
    rs.new_region(np.arange(30), fit(pts[:30], "cylinder", sigma=NOISE))
    rs.new_region(np.arange(30, 50), fit(pts[30:], "plane", sigma=NOISE))
    assert adjacent_pairs(rs) == []  # they meet at a right angle
    rs.settings = MapSettings(NOISE, reach=0.3, replacement_kink=np.pi / 2)
    assert adjacent_pairs(rs) == [(0, 1)]
    assert not replace_by_larger(rs)
    assert sorted(r.fit.kind for r in rs.regions.values()) == ["cylinder", "plane"]


def test_no_larger_kind_leaves_the_pieces() -> None:
    """Without larger kinds to try the pass cannot replace anything (the pass is what does it)."""
    _, rs = _noisy_case("cylinder chain -> torus", 0)
    n_pieces = len(rs.regions)
    rs.settings = MapSettings(NOISE, reach=0.3, replacement_kinds=("plane",))
    assert not replace_by_larger(rs)
    assert len(rs.regions) == n_pieces


def _taper_with_strays(seed: int, release: float) -> tuple[Cone, RegionSet, np.ndarray]:
    """A taper cut into two pieces, each holding two touches of a neighbouring wall 6 mm off
    the cone (a pipe's touches near the edge that the short pieces absorbed); the pieces are
    the cylinders fitted to them, strays included. Returns the cone, the set, the strays."""
    rng = np.random.default_rng(seed)
    cone, pts, coord = _taper(rng)
    pts = pts[:40] + rng.normal(0.0, NOISE, (40, 1)) * cone.normal_at(pts[:40])
    coord = coord[:40]
    pieces = _pieces(pts, coord, 2)
    strays = []
    for piece in pieces:
        for i in rng.choice(piece, 2, replace=False):
            strays.append(len(pts))
            near = pts[i] + 0.006 * cone.normal_at(pts[i : i + 1])[0]
            pts = np.vstack([pts, near])
    pieces = [np.r_[pieces[0], strays[:2]], np.r_[pieces[1], strays[2:]]]
    rs = RegionSet(MapSettings(NOISE, reach=0.3, replacement_release=release))
    for p in pts:
        rs.append(p)
    for piece in pieces:
        rs.new_region(piece, fit(pts[piece], "cylinder", sigma=NOISE))
    return cone, rs, np.array(strays)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pieces_that_absorbed_strays_are_replaced_and_release_them(seed: int) -> None:
    cone, rs, strays = _taper_with_strays(seed, release=0.25)
    assert replace_by_larger(rs)
    (region,) = rs.regions.values()
    assert region.fit.kind == "cone"
    assert set(strays).isdisjoint(region.indices)  # released: 6 sigma off the cone
    # a touch of the cone itself beyond the 3-sigma gate is released too (0.3 % each at 1 mm
    # noise, more where the 7-parameter fit bends to the noise): at most two of 40
    assert len(region.indices) >= rs.n - len(strays) - 2
    err = abs(region.fit.primitive.dimensions()["half_angle"] - cone.half_angle)
    assert err <= 5.0 * region.fit.std["half_angle"]


def test_without_release_the_strays_keep_the_pieces() -> None:
    """``replacement_release = 0``: the cone must explain every touch, and the strays 6 mm
    off it forbid that (what the release is needed for)."""
    _, rs, _ = _taper_with_strays(0, release=0.0)
    assert not replace_by_larger(rs)
    assert sorted(r.fit.kind for r in rs.regions.values()) == ["cylinder", "cylinder"]
