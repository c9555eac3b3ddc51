"""Typed relation links (:class:`tactile_opt.segmentation.relations.RelationLink`)."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from tactile_opt.errors import InvalidInputError
from tactile_opt.fitting import fit
from tactile_opt.geometry import Cylinder, Sphere
from tactile_opt.segmentation import MappedPrimitive, RelationLink
from tactile_opt.segmentation.relations import axis_gap, related_by


@pytest.mark.parametrize(
    ("relation", "partner", "message"),
    [
        ("", 3, "RelationLink.relation must be a non-empty string, got ''"),
        (None, 3, "RelationLink.relation must be a non-empty string, got None"),
        ("sphere-tangent-cylinder", "3", "RelationLink.partner must be an int, got '3'"),
        ("sphere-tangent-cylinder", True, "RelationLink.partner must be an int, got True"),
        ("sphere-tangent-cylinder", 3.0, "RelationLink.partner must be an int, got 3.0"),
    ],
)
def test_bad_links_are_refused(relation, partner, message: str) -> None:
    with pytest.raises(InvalidInputError, match=f"^{message}$".replace("(", r"\(")):
        RelationLink(relation, partner)


def test_the_json_form_is_a_plain_object() -> None:
    link = RelationLink("cylinder-tangent-torus", np.int64(4), 0.001, 1e-14)
    assert json.loads(json.dumps(link.to_dict())) == {
        "relation": "cylinder-tangent-torus", "partner": 4, "rms": 0.001,
        "constraint_residual": 1e-14,
    }


def test_related_by_reads_either_side() -> None:
    a = SimpleNamespace(id=1, relations=(RelationLink("sphere-tangent-cylinder", 2),))
    b = SimpleNamespace(id=2, relations=())
    c = SimpleNamespace(id=3, relations=(RelationLink("coaxial-cylinders", 1),))
    assert related_by(a, b) == related_by(b, a) == {"sphere-tangent-cylinder"}
    assert related_by(a, c) == {"coaxial-cylinders"} and related_by(b, c) == set()


def test_a_mapped_primitive_refuses_string_relations() -> None:
    sphere = Sphere([0.0, 0.0, 0.0], 0.1)
    kwargs = dict(id=0, kind="sphere", primitive=sphere, covariance=np.eye(4), std={},
                  indices=np.arange(3), rms=0.0, fit=None)
    with pytest.raises(InvalidInputError, match="relations must be RelationLink values"):
        MappedPrimitive(**kwargs, relations=("sphere-tangent-cylinder:3",))
    mp = MappedPrimitive(**kwargs, relations=[RelationLink("sphere-tangent-cylinder", 3)])
    assert mp.relations == (RelationLink("sphere-tangent-cylinder", 3),)


def _leg_fits(seed: int, offset: float) -> tuple:
    """Two bores of radius 0.1 m whose axes cross at right angles ``offset`` [m] apart, each
    touched 25 times (1 mm) on a quarter of its wall 0.2–0.3 m from where the axes cross."""
    rng = np.random.default_rng(seed)
    fits = []
    for cyl in (Cylinder([0, 0, 0], [0, 0, 1], 0.1), Cylinder([0, offset, 0], [1, 0, 0], 0.1)):
        pts = cyl.sample(rng, 25, angle_range=(0.0, np.pi / 2), height_range=(0.2, 0.3))
        pts = pts + rng.normal(0.0, 1e-3, (25, 1)) * cyl.normal_at(pts)
        fits.append(fit(pts, "cylinder", sigma=1e-3))
    return tuple(fits)


def test_the_axis_gap_std_counts_the_lever_of_the_axis_tilt() -> None:
    """Over 60 noise draws the gap of two crossing axes scatters as :func:`axis_gap` predicts
    (std within 25 %; the std of 60 draws is known to about 9 %). Without the lever the
    predicted std was the fitted points' own (about 1 mm) while the gap scattered by 6 mm, so
    the bend between an elbow's legs was not seeded (test_elbow_seeds, seed 129)."""
    gaps, spreads = [], []
    for seed in range(60):
        a, b = _leg_fits(seed, 0.0)
        gap, spread = axis_gap(a, b)
        gaps.append(gap)
        spreads.append(spread)
    # |gap| of a zero-mean normal: its RMS is the std
    emp = float(np.sqrt(np.mean(np.square(gaps))))
    assert 0.75 <= emp / float(np.median(spreads)) <= 1.33


def test_the_axis_gap_of_parallel_axes_has_no_std() -> None:
    a, _ = _leg_fits(0, 0.0)
    gap, spread = axis_gap(a, a)
    assert gap == pytest.approx(0.0, abs=1e-12) and spread == np.inf
