"""Fit-and-grow segmentation of sparse touches and the incremental map.

``MapState`` is the map of one run (``add`` a touch, read ``primitives``); ``segment`` is the
batch version; ``truth_free_status`` and ``oracle_status`` say whether the map is identified.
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
from tactile_opt.segmentation.relations import RELATIONS, Relation

__all__ = [
    "CONFIDENCE",
    "RELATIONS",
    "MapState",
    "MapUpdate",
    "MappedPrimitive",
    "OracleStatus",
    "PrimitiveIdentification",
    "Relation",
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
