"""Info-gain's predicted walls stop at a fitting's seams (:meth:`PredictedWalls.sections`).

An elbow's bend is a torus, its legs cylinders; the fitted surfaces are infinite. Beyond the
seam with a leg the torus is no wall (the leg's straight wall is), and the leg's cylinder is
no wall inside the bend. Before the sections, 108 of 250 lines of an elbow45 run (draw 116)
were aimed at the torus and touched a leg.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from joint_cases import elbow_triple, reducer_pair

from tactile_opt.environments import generic
from tactile_opt.exploration import InfoGainSearch, View
from tactile_opt.exploration.information import first_exits
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.segmentation.joints import seam_plane
from tactile_opt.segmentation.relations import RelationLink

SEEDS = st.integers(0, 2**32 - 1)
MARGIN = 0.005  # the default union_margin
RAYS = 24


def _view(groups, relations, position) -> View:
    """A view of a minimal map: ``(primitive, touches)`` per primitive (ids 0, 1, ...)."""
    pts, prims, start = [], [], 0
    for k, (prim, p) in enumerate(groups):
        idx = tuple(range(start, start + len(p)))
        start += len(p)
        pts.append(p)
        prims.append(SimpleNamespace(id=k, kind=prim.kind, primitive=prim, indices=idx,
                                     n_points=len(p), relations=relations[k]))
    fake = SimpleNamespace(primitives=tuple(prims), points=np.vstack(pts))
    return View(fake, position, generic().workspace, 0.01, lambda pid: False)


def _elbow_view(seed: int):
    """An exact elbow's map (leg, bend, leg, joined by ``elbow``) seen from leg 2's axis, one
    tube radius past its seam; the generating pieces and that point."""
    rng = np.random.default_rng(seed)
    (c1, tor, c2), (p1, pt, p2) = elbow_triple(rng, 25, 40, 0.0)
    links = [(RelationLink("elbow", 1),), (RelationLink("elbow", 0), RelationLink("elbow", 2)),
             (RelationLink("elbow", 1),)]
    at = c2.point + tor.minor_radius * c2.axis
    return _view([(c1, p1), (tor, pt), (c2, p2)], links, at), (c1, tor, c2), at


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS)
def test_each_piece_is_a_wall_where_its_touches_are(seed: int) -> None:
    view, (c1, tor, c2), _ = _elbow_view(seed)
    sections = InfoGainSearch(rng=np.random.default_rng(0)).sections(view)
    assert [len(s) for s in sections] == [1, 2, 1]
    pts = view.map.points
    for mp, sec in zip(view.map.primitives, sections, strict=True):
        own = pts[list(mp.indices)]
        for point, normal in sec:
            assert np.all((own - point) @ normal >= -1e-9)
    # the seams are the planes through the bend's centre normal to each leg's axis
    for k, leg in ((0, c1), (2, c2)):
        point, normal = sections[k][0]
        assert abs(float((tor.center - point) @ normal)) < 1e-9
        assert abs(abs(float(normal @ leg.axis)) - 1.0) < 1e-12


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS)
def test_rays_across_a_leg_past_its_seam_meet_the_leg_not_the_bend(seed: int) -> None:
    """From leg 2's axis one tube radius past the seam, rays square to the leg meet its wall
    at that radius; the infinite torus (inside whose tube the point lies) would be met first
    on the bend's outer side."""
    view, (_, tor, c2), at = _elbow_view(seed)
    strat = InfoGainSearch(rng=np.random.default_rng(0))
    e1, e2 = orthonormal_frame(c2.axis)
    phi = np.linspace(0.0, 2 * np.pi, RAYS, endpoint=False)
    dirs = np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2)
    room = np.full(RAYS, 10.0)
    t, which = strat.predicted_contacts(view, dirs, room)
    np.testing.assert_array_equal(which, 2)
    np.testing.assert_allclose(t, tor.minor_radius, rtol=1e-9)
    # the same rays without the seams: the bend's torus is predicted on some of them
    _, unclipped = first_exits([m.primitive for m in view.map.primitives], [-1.0] * 3, at,
                               dirs, room)
    assert np.any(unclipped == 1)


def test_a_reducer_seam_is_its_edge_plane() -> None:
    rng = np.random.default_rng(5)
    cyl, cone, pc, pk = reducer_pair(rng, 20, 20, 0.0)
    point, normal = seam_plane(cyl, cone)
    assert abs(abs(float(normal @ cyl.axis)) - 1.0) < 1e-12
    assert abs(float(cyl.signed_distance(point[None])[0]) + cyl.radius) < 1e-9  # on the axis
    # the edge circle: the cone's radius there is the cylinder's
    depth = float(cone.signed_distance(point[None])[0])
    assert abs(depth + cyl.radius * np.cos(cone.half_angle)) < 1e-9
    rel = "cylinder-coaxial-cone"
    links = [(RelationLink(rel, 1),), (RelationLink(rel, 0),)]
    view = _view([(cyl, pc), (cone, pk)], links, point)
    (cp, cn), = InfoGainSearch(rng=np.random.default_rng(0)).sections(view)[0]
    assert np.all((pc - cp) @ cn >= -1e-9) and np.all((pk - cp) @ cn <= 1e-9)


def test_unrelated_pieces_have_no_sections() -> None:
    view, _, _ = _elbow_view(3)
    for mp in view.map.primitives:
        mp.relations = ()
    assert InfoGainSearch(rng=np.random.default_rng(0)).sections(view) == [[], [], []]


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS)
def test_a_union_of_the_pieces_voids_only_within_the_joined_piece_section(seed: int) -> None:
    """The pieces of an elbow can look like bores that meet (each one's touches deep in the
    other's rock), and be joined by a union. The leg's wall inside the torus's tube past the
    seam is then still a wall: the torus's free side counts only within its own section."""
    view, (_, tor, c2), at = _elbow_view(seed)
    strat = InfoGainSearch(rng=np.random.default_rng(0))
    e1, e2 = orthonormal_frame(c2.axis)
    phi = np.linspace(0.0, 2 * np.pi, RAYS, endpoint=False)
    dirs = np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2)
    prims = [m.primitive for m in view.map.primitives]
    joined = [[1, 2], [0, 2], [0, 1]]
    t, which = first_exits(prims, [-1.0] * 3, at, dirs, np.full(RAYS, 10.0), unions=joined,
                           union_margin=MARGIN, sections=strat.sections(view))
    np.testing.assert_array_equal(which, 2)
    np.testing.assert_allclose(t, tor.minor_radius, rtol=1e-9)
