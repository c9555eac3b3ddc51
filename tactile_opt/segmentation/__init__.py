"""Fit-and-grow segmentation of sparse touches and the incremental map.

``MapState`` is the map of one run (``add`` a touch, read ``primitives``); ``segment`` is the
batch version; ``truth_free_status`` and ``oracle_status`` say whether the map is identified.

The map's modules, by concern: ``settings`` (:class:`MapSettings`: settings and named
constants), ``regions`` (stored points, the gate, growth of one region, seeds), ``merging``,
``replacement`` (adjacent pieces replaced by one larger registered kind: a cylinder chain by a
torus, spheres by a cone, cylinders on an oval bore by an elliptic cylinder; χ² test plus BIC),
``trial_joins`` (far touches), ``consolidation`` (the ordered passes and the batch growth),
``sphere_cylinder`` (the passes written for tangent spheres and cylinders), ``resegmentation``
(the incremental map checked against a batch of its touches) and ``map_state`` (the public
:class:`MapState`, its snapshots and relations); the pieces they use are ``seeds``,
``sampling``, ``tangency``, ``relations`` and ``mapped``.
"""

from tactile_opt.segmentation.evaluation import random_touch_set, structure_correct
from tactile_opt.segmentation.fit_and_grow import Segmentation, segment, snapshot
from tactile_opt.segmentation.identification import (
    CONFIDENCE,
    OracleStatus,
    PrimitiveIdentification,
    TruthFreeStatus,
    confidence_quantiles,
    family_size,
    oracle_status,
    primitive_identification,
    truth_free_status,
)
from tactile_opt.segmentation.map_state import MapState, MapUpdate
from tactile_opt.segmentation.mapped import MappedPrimitive
from tactile_opt.segmentation.relations import RELATIONS, Relation, RelationLink
from tactile_opt.segmentation.settings import MapSettings

__all__ = [
    "CONFIDENCE",
    "RELATIONS",
    "MapSettings",
    "MapState",
    "MapUpdate",
    "MappedPrimitive",
    "OracleStatus",
    "PrimitiveIdentification",
    "Relation",
    "RelationLink",
    "Segmentation",
    "TruthFreeStatus",
    "confidence_quantiles",
    "family_size",
    "oracle_status",
    "primitive_identification",
    "random_touch_set",
    "segment",
    "snapshot",
    "structure_correct",
    "truth_free_status",
]
