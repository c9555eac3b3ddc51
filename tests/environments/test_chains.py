"""Pipes as chains: pieces join coaxially or tangentially, and their joints are never touched."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from env_cases import probe_touch_labels
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import (
    Bend,
    Environment,
    Straight,
    Taper,
    chain_surfaces,
    load,
    loads,
    reach_report,
)
from tactile_opt.errors import ConfigError, EnvironmentFileError
from tactile_opt.geometry import Cone, Cylinder, Torus
from tactile_opt.probing import Workspace

FITTINGS = Path(__file__).resolve().parents[2] / "sims" / "fittings"


def _random_chain(rng: np.random.Generator):
    r = rng.uniform(0.05, 0.15)
    pieces, radius = [Straight("p0", rng.uniform(0.1, 0.4))], r
    for k in range(1, rng.integers(2, 5)):
        if rng.uniform() < 0.5:
            radius *= rng.uniform(0.6, 1.4)
            pieces.append(Taper(f"p{k}", rng.uniform(0.1, 0.3), radius))
        else:
            pieces.append(
                Bend(
                    f"p{k}", radius * rng.uniform(1.5, 3), rng.uniform(0.3, 3.1), rng.normal(size=3)
                )
            )
        pieces.append(Straight(f"q{k}", rng.uniform(0.1, 0.3)))
    d = rng.normal(size=3)
    return chain_surfaces(rng.uniform(-0.2, 0.2, 3), d, r, pieces), r


def _joint_planes(specs):
    """The (cut of piece k, cut of piece k + 1) that meet at each joint: the pair of cuts
    closest to being one plane facing both ways (a narrowing cone's cuts are reversed)."""

    def gap(pq):
        p, q = pq
        return float(np.linalg.norm(p.normal + q.normal) + abs((q.point - p.point) @ p.normal))

    out = []
    for a, b in itertools.pairwise(specs):
        pairs = [(p, q) for _, p in a.section.caps() for _, q in b.section.caps()]
        out.append(min(pairs, key=gap))
    return out


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_pieces_join_on_shared_planes_coaxially_or_tangentially(seed: int) -> None:
    rng = np.random.default_rng(seed)
    specs, _ = _random_chain(rng)
    for (end, start), a, b in zip(_joint_planes(specs), specs[:-1], specs[1:], strict=True):
        # the same plane, facing the other way
        np.testing.assert_allclose(end.normal, -start.normal, atol=1e-12)
        assert abs((start.point - end.point) @ end.normal) < 1e-12
        # both walls have the same circle on it (every joint has a cylinder on one side)
        cyl = a if isinstance(a.primitive, Cylinder) else b
        other = (b if cyl is a else a).primitive
        h = (end.point - cyl.primitive.point) @ cyl.primitive.axis
        centre, radius = cyl.primitive.point + h * cyl.primitive.axis, cyl.primitive.radius
        if isinstance(other, Cone):
            q = centre - other.apex
            assert np.linalg.norm(q - (q @ other.axis) * other.axis) < 1e-9  # coaxial
            assert (q @ other.axis) * math.tan(other.half_angle) == pytest.approx(radius, abs=1e-9)
        elif isinstance(other, Torus):
            q = centre - other.center
            assert abs(q @ other.axis) < 1e-9  # on the bend's centre circle: tangent
            assert np.linalg.norm(q) == pytest.approx(other.major_radius, abs=1e-9)
            assert other.minor_radius == pytest.approx(radius, abs=1e-12)
            # the leg's axis is the centre circle's tangent there
            assert abs(cyl.primitive.axis @ q) < 1e-9
            assert abs(cyl.primitive.axis @ other.axis) < 1e-9
        else:
            assert isinstance(other, Cylinder) and other.radius == pytest.approx(radius)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_rays_inside_a_chain_never_touch_a_joint(seed: int) -> None:
    rng = np.random.default_rng(seed)
    specs, _ = _random_chain(rng)
    labels = [s.label for s in specs]
    first = specs[0].primitive
    ws = Workspace(first.point - 0.1 * first.axis, link_lengths=(0.2, 0.19))
    env = Environment("chain", specs, " | ".join(labels), ws, first.point - 0.12 * first.axis)
    corners = np.array([p.point for s in specs for _, p in s.section.caps()])
    pts = rng.uniform(corners.min(0) - 0.4, corners.max(0) + 0.4, (60000, 3))
    pts = pts[env.contains(pts)][:300]
    d = rng.normal(size=pts.shape)
    hits = env.cast_rays(pts, d)
    assert set(hits.labels[hits.hit]) <= set(labels)


BAD_CHAINS = [
    ([Straight("a", 0.2, radius=0.2)], {}, r"piece 'a': radius 0.2 differs from the bore's 0.1"),
    ([Taper("t", 0.2, 0.05)], {}, r"an open chain start must be a cylinder, got Taper 't'"),
    ([Straight("a", 0.2), Taper("t", 0.2, 0.05)], {}, r"an open chain end must be a cylinder"),
    ([Straight("a"), Straight("b")], {}, r"piece 'a': a cylinder needs a length"),
    (
        [Straight("a", 0.2), Taper("t", 0.2, 0.1)],
        {"open_end": False},
        r"piece 't': end_radius equals the bore's 0.1 m; use a cylinder",
    ),
    (
        [Straight("a", 0.2), Bend("b", 0.05, 1.0, [1, 0, 0]), Straight("c")],
        {},
        r"piece 'b': bend_radius 0.05 m must exceed the bore radius 0.1 m",
    ),
    (
        [Straight("a", 0.2), Bend("b", 0.3, 4.0, [1, 0, 0]), Straight("c")],
        {},
        r"piece 'b': bend angle must be at most pi",
    ),
    (
        [Straight("a", 0.2), Bend("b", 0.3, 1.0, [0, 0, 2]), Straight("c")],
        {},
        r"piece 'b': toward must not be parallel to the pipe axis",
    ),
    ([Straight("a", -0.2)], {"open_end": False}, r"piece 'a' length must be finite and > 0"),
    ([], {}, r"a chain needs at least one piece"),
]


@pytest.mark.parametrize(("pieces", "flags", "message"), BAD_CHAINS)
def test_bad_chains(pieces, flags, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        chain_surfaces([0, 0, 0], [0, 0, 1], 0.1, pieces, **flags)


@pytest.mark.parametrize("name", ["reducer", "elbow90"])
def test_fittings_written_as_chains_load_and_touch_every_wall(name: str) -> None:
    env = load(FITTINGS / f"{name}.toml")
    kinds = {s.primitive.kind for s in env.walls}
    assert kinds == ({"cylinder", "cone"} if name == "reducer" else {"cylinder", "torus"})
    report = reach_report(env)
    assert min(report.walls.values()) > 0.05 and not report.leaks()
    labels = probe_touch_labels(env, 150, seed=1)
    assert set(labels) == {s.label for s in env.walls}


def test_chain_errors_in_files_name_the_piece() -> None:
    text = (FITTINGS / "reducer.toml").read_text()
    bad = text.replace("end_radius = ", "end_radius = -", 1)
    with pytest.raises(
        EnvironmentFileError,
        match=r"chain\[0\]\.piece\[1\] 'taper'\.end_radius: "
        r"must be > 0",
    ):
        loads(bad)
    bad = text.replace('kind = "cone"', 'kind = "sphere"', 1)
    with pytest.raises(EnvironmentFileError, match=r"unknown piece kind 'sphere'; valid: cylinder"):
        loads(bad)
