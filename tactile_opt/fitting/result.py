"""The value returned by a geometric fit (numpy only)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from tactile_opt._validation import FloatArray, frozen
from tactile_opt.errors import InvalidInputError
from tactile_opt.fitting.parameterisations import (
    LocalFrame,
    finite_difference_jacobian,
    kind_spec,
    natural_from_minimal,
)
from tactile_opt.geometry import Primitive

__all__ = ["FitResult", "natural_covariance"]


def natural_covariance(
    kind: str,
    theta: FloatArray,
    r0: FloatArray,
    frame: LocalFrame,
    minimal_covariance: FloatArray,
) -> FloatArray:
    """Propagate a minimal-parameter covariance to the primitive's ``to_params()`` vector.

    ``Σ_nat = G Σ_min Gᵀ`` with ``G = ∂ params / ∂ θ`` by central differences (the map is
    smooth at the optimum). The result has rank ``dof`` (e.g. a unit axis has no variance
    along itself); positions refer to the point the primitive stores (for a cylinder, the
    foot of the perpendicular from the fit's local origin).
    """
    if not np.all(np.isfinite(minimal_covariance)):
        size = kind_spec(kind).primitive_type.n_params
        return np.full((size, size), np.inf)
    g = finite_difference_jacobian(lambda t: natural_from_minimal(kind, t, r0, frame), theta)
    return g @ minimal_covariance @ g.T


@dataclass(frozen=True, eq=False)
class FitResult:
    """Outcome of :func:`tactile_opt.fitting.fit`.

    Attributes
    ----------
    kind : str
        Fitted primitive kind.
    primitive : Primitive
        The fitted surface (a geometry value type).
    residuals : (N,) ndarray
        Signed geometric distances of the input points to ``primitive`` [m].
    rms : float
        Weighted RMS of the residuals, ``√(Σ w r² / Σ w)`` [m].
    cost : float
        The minimised objective ``Σ w r²`` [m²].
    sigma : float
        Noise standard deviation used for the covariance [m]: the given one, or the estimate
        ``√(Σ w r² / (N − dof))`` (always finite: without a given σ, ``fit`` needs N > dof).
    sigma_estimated : bool
        Whether ``sigma`` was estimated from the residuals.
    minimal_params : (dof,) ndarray
        The minimal parameters at the optimum (local units, ``ω = 0``; see
        :mod:`~tactile_opt.fitting.parameterisations`).
    minimal_covariance : (dof, dof) ndarray
        ``σ² (JᵀWJ)⁻¹`` of the minimal parameters (local units).
    converged : bool
        Whether the fit is a minimum consistent with the noise: the solver succeeded, the
        gradient is small, the covariance is finite and, with a given σ, the residuals pass
        the χ² test (:mod:`~tactile_opt.fitting.convergence`).
    status : str
        Solver status plus notes (re-initialisation, clamped curvature, ...).
    iterations : int
        Solver iterations of the retained start.
    solve_time : float
        Wall time of the whole fit, initialisation included [s].
    n_starts : int
        Number of starts solved.
    frame : LocalFrame
        The fit's local frame.
    reference : (3, 3) ndarray
        The reference rotation of ``minimal_params``.
    solver_success : bool
        The solver's own status (``converged`` also asks for the checks above).
    relative_offset : float
        Bates–Watts relative offset of the solution (the remaining Gauss–Newton step in
        standard errors; ``converged`` needs it <= 1e-3).
    consistent : bool or None
        The χ² test of the residuals against the given σ (None when σ was estimated).
    """

    kind: str
    primitive: Primitive
    residuals: FloatArray
    rms: float
    cost: float
    sigma: float
    sigma_estimated: bool
    minimal_params: FloatArray
    minimal_covariance: FloatArray
    converged: bool
    status: str
    iterations: int
    solve_time: float
    n_starts: int
    frame: LocalFrame
    reference: FloatArray
    solver_success: bool
    relative_offset: float
    consistent: bool | None
    param_names: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        spec = kind_spec(self.kind)
        if self.primitive.kind != self.kind:
            raise InvalidInputError(
                f"FitResult primitive is a {self.primitive.kind}, expected {self.kind}"
            )
        for name, shape in (
            ("minimal_params", (spec.dof,)),
            ("minimal_covariance", (spec.dof, spec.dof)),
            ("reference", (3, 3)),
        ):
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape != shape:
                raise InvalidInputError(
                    f"FitResult {name} must have shape {shape}, got {arr.shape}"
                )
            object.__setattr__(self, name, frozen(arr))
        if not (isinstance(self.sigma, float) and np.isfinite(self.sigma) and self.sigma >= 0):
            raise InvalidInputError(f"FitResult sigma must be finite and >= 0, got {self.sigma}")
        res = np.array(self.residuals, dtype=float)
        if res.ndim != 1:
            raise InvalidInputError(f"FitResult residuals must be 1-D, got shape {res.shape}")
        object.__setattr__(self, "residuals", frozen(res))
        object.__setattr__(self, "param_names", spec.param_names)

    @property
    def n_points(self) -> int:
        """Number of fitted points."""
        return int(self.residuals.shape[0])

    @property
    def dof(self) -> int:
        """Degrees of freedom of the fitted kind."""
        return kind_spec(self.kind).dof

    @functools.cached_property
    def covariance(self) -> FloatArray:
        """Covariance of ``primitive.to_params()``, shape (n_params, n_params) [m, rad]
        (computed on first access)."""
        cov = natural_covariance(
            self.kind, self.minimal_params, self.reference, self.frame, self.minimal_covariance
        )
        return frozen(cov)

    @property
    def std(self) -> dict[str, float]:
        """Standard deviations of the named dimensions (``primitive.dimensions()``) [m, rad]."""
        idx = kind_spec(self.kind).dimension_index
        cov = self.covariance
        return {name: float(np.sqrt(max(cov[i, i], 0.0))) for name, i in idx.items()}

    @property
    def measures(self) -> dict[str, float]:
        """Everything the kind reads off the primitive (:meth:`PrimitiveKind.measures
        <tactile_opt.kinds.PrimitiveKind.measures>`: the dimensions, an elliptic cylinder's
        ovality and mean radius) [m, rad]."""
        return kind_spec(self.kind).measures(self.primitive)
