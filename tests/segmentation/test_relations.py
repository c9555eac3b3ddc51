"""Typed relation links (:class:`tactile_opt.segmentation.relations.RelationLink`)."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry import Sphere
from tactile_opt.segmentation import MappedPrimitive, RelationLink
from tactile_opt.segmentation.relations import related_by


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
