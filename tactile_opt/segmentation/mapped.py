"""The value describing one primitive of the map (numpy only)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray, frozen
from tactile_opt.errors import InvalidInputError
from tactile_opt.fitting import ConstrainedFitResult, FitResult
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.geometry import Primitive
from tactile_opt.segmentation.relations import RelationLink

__all__ = ["MappedPrimitive", "dimension_std"]


def dimension_std(kind: str, covariance: FloatArray) -> dict[str, float]:
    """Standard deviations of the named dimensions of a ``kind`` from the covariance of its
    ``to_params()`` vector [m, rad] (``inf`` where the covariance is not finite)."""
    out = {}
    for name, i in kind_spec(kind).dimension_index.items():
        v = float(covariance[i, i])
        out[name] = float(np.sqrt(max(v, 0.0))) if np.isfinite(v) else float("inf")
    return out


@dataclass(frozen=True, eq=False)
class MappedPrimitive:
    """One primitive of a map (a snapshot: later updates of the map build new values).

    Attributes
    ----------
    id : int
        Identifier, stable across updates as far as possible: a growing region keeps its id,
        a merge keeps the older (smaller) id.
    kind : str
        Primitive kind ("plane", "sphere", ...).
    primitive : Primitive
        The fitted surface (the constrained one when ``relations`` is not empty).
    covariance : (n_params, n_params) ndarray
        Covariance of ``primitive.to_params()`` [m, rad].
    std : dict of str to float
        Standard deviation of each named dimension (``primitive.dimensions()``) [m, rad].
    indices : (k,) int ndarray
        Indices (into the map's points) of the supporting points, sorted.
    rms : float
        RMS geometric residual of the supporting points [m].
    fit : FitResult or ConstrainedFitResult
        The fit the primitive comes from (a joint fit when a relation was applied).
    relations : tuple of RelationLink
        Constraints applied (relation name, partner id, joint-fit residuals), e.g.
        ``(RelationLink("sphere-tangent-cylinder", 3, ...),)``.
    """

    id: int
    kind: str
    primitive: Primitive
    covariance: FloatArray
    std: dict[str, float]
    indices: np.ndarray
    rms: float
    fit: FitResult | ConstrainedFitResult
    relations: tuple[RelationLink, ...] = ()

    def __post_init__(self) -> None:
        if self.primitive.kind != self.kind:
            raise InvalidInputError(
                f"MappedPrimitive {self.id}: primitive is a {self.primitive.kind}, "
                f"expected {self.kind}"
            )
        n = self.primitive.n_params
        cov = np.array(self.covariance, dtype=float)
        if cov.shape != (n, n):
            raise InvalidInputError(
                f"MappedPrimitive {self.id}: covariance must have shape ({n}, {n}), "
                f"got {cov.shape}"
            )
        idx = np.array(self.indices, dtype=np.int64)
        if idx.ndim != 1:
            raise InvalidInputError(
                f"MappedPrimitive {self.id}: indices must be 1-D, got shape {idx.shape}"
            )
        object.__setattr__(self, "covariance", frozen(cov))
        idx.setflags(write=False)
        object.__setattr__(self, "indices", idx)
        object.__setattr__(self, "std", dict(self.std))
        links = tuple(self.relations)
        bad = [r for r in links if not isinstance(r, RelationLink)]
        if bad:
            raise InvalidInputError(
                f"MappedPrimitive {self.id}: relations must be RelationLink values, got {bad[0]!r}"
            )
        object.__setattr__(self, "relations", links)

    @property
    def n_points(self) -> int:
        """Number of supporting points."""
        return int(self.indices.shape[0])
