"""Scoring a segmentation against the ground truth: the grey-zone criterion, the shared-point
count and the incremental mode."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tactile_opt.environments import generic, junction
from tactile_opt.errors import UnknownNameError
from tactile_opt.geometry import Plane
from tactile_opt.segmentation import segment
from tactile_opt.segmentation.evaluation import (
    evaluate_case,
    grey_zone_correct,
    matched_walls,
    shared_points,
)

SIGMA = 0.001


@pytest.fixture(scope="module")
def two_planes():
    """A segmentation of two far planes (12 touches each): primitives 0 ↔ rows 0–11, 1 ↔ 12–23."""
    rng = np.random.default_rng(2)
    a = Plane([0, 0, 0], [0, 0, 1]).sample(rng, 12)
    b = Plane([5, 0, 0], [1, 0, 0]).sample(rng, 12)
    pts = np.vstack([a, b]) + rng.normal(0, SIGMA, (24, 3))
    seg = segment(pts, SIGMA)
    assert [p.kind for p in seg.primitives] == ["plane", "plane"]
    order = sorted(seg.primitives, key=lambda p: p.indices.min())
    assert set(order[0].indices) == set(range(12)) and set(order[1].indices) == set(range(12, 24))
    return seg


LABELS = np.array(["A"] * 12 + ["B"] * 12)


@pytest.mark.parametrize(
    ("labels", "walls", "expected"),
    [
        (LABELS, {"A": "plane", "B": "plane"}, True),
        # a grey-zone wall (5 touches, not in these labels' counts ≥ 8) may be missed
        (np.r_[LABELS[:7], ["C"] * 5, LABELS[12:]], {"A": "plane", "B": "plane", "C": "plane"},
         True),
        # a supported wall that no primitive stands for
        (LABELS, {"A": "plane", "B": "plane", "C": "plane"}, True),  # C has no touch at all
        (np.r_[["A"] * 12, ["A"] * 3, ["B"] * 9], {"A": "plane", "B": "plane"}, True),
        # both primitives stand for the same wall
        (np.r_[["A"] * 12, ["A"] * 7, ["B"] * 5], {"A": "plane", "B": "plane"}, False),
        # a primitive of the wrong kind
        (LABELS, {"A": "plane", "B": "sphere"}, False),
    ],
)
def test_grey_zone_table(two_planes, labels, walls, expected) -> None:
    assert grey_zone_correct(two_planes.primitives, labels, walls, 8) is expected


def test_a_missed_supported_wall_fails(two_planes) -> None:
    labels = np.r_[LABELS, ["C"] * 9]  # nine touches of a wall the map does not have
    walls = {"A": "plane", "B": "plane", "C": "cylinder"}
    assert not grey_zone_correct(two_planes.primitives, labels, walls, 8)
    assert grey_zone_correct(two_planes.primitives, labels, walls, 10)  # 9 < 10: grey zone
    assert sorted(matched_walls(two_planes.primitives, labels)) == ["A", "B"]


def test_shared_points_counts_overlaps(two_planes) -> None:
    prims, assign = two_planes.primitives, two_planes.assignment
    assert shared_points(prims, assign) == 0
    grab = dataclasses.replace(prims[1], indices=np.r_[prims[1].indices, prims[0].indices[:3]])
    # three points listed twice, and their assignment disagrees with the second listing
    assert shared_points((prims[0], grab), assign) == 6


@pytest.mark.parametrize("env", [junction(), generic()], ids=lambda e: e.name)
def test_incremental_mode_scores_a_valid_map(env) -> None:
    case = evaluate_case(env, 30, SIGMA, 5, mode="incremental")
    assert case.shared == 0
    assert sum(n for _, n in case.wall_touches) == 30


def test_unknown_mode_lists_the_modes() -> None:
    with pytest.raises(UnknownNameError, match="valid: batch, incremental"):
        evaluate_case(junction(), 20, SIGMA, 0, mode="online")
