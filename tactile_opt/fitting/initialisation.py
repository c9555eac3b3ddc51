"""Automatic starting points for the geometric fits.

The starts of each kind are its own (:meth:`tactile_opt.kinds.PrimitiveKind.starts`: the
strategies are documented in each kind's module); this module runs them. A
:class:`FitContext` hands a kind the local points of the fit and, on request, the best fit of
another kind to the same points (a cone or a torus starts from the best cylinder); the
algebraic helpers the kinds use are re-exported here for the callers that import them from
the fitter.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from tactile_opt._validation import FloatArray
from tactile_opt.geometry import Primitive
from tactile_opt.kinds import LocalFrame
from tactile_opt.kinds.algebraic import AXIS_SEARCH, circle_algebraic, pca, sphere_algebraic

__all__ = ["AXIS_SEARCH", "FitContext", "circle_algebraic", "pca", "sphere_algebraic"]


@dataclass(eq=False)
class FitContext:
    """The :class:`~tactile_opt.kinds.StartContext` of one fit.

    Parameters
    ----------
    local : (N, 3) ndarray
        Local points.
    weights : (N,) ndarray
        Their weights.
    frame : LocalFrame
        The fit's local frame.
    fitter : callable
        ``fitter(kind) -> Primitive | None``, the automatic fit of another kind to the same
        points (called at most once per kind: the answer is cached).
    """

    local: FloatArray
    weights: FloatArray
    frame: LocalFrame
    fitter: Callable[[str], Primitive | None]
    _cache: dict[str, Primitive | None] = field(default_factory=dict, repr=False)

    def prefit(self, kind: str) -> Primitive | None:
        """The best automatic fit of ``kind`` to the same points (world units), or None."""
        if kind not in self._cache:
            self._cache[kind] = self.fitter(kind)
        return self._cache[kind]
