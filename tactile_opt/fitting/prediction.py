r"""What a fit predicts away from its points: distance Jacobians and prediction uncertainty.

A fit has minimal parameters :math:`θ` (local units, see
:mod:`~tactile_opt.fitting.parameterisations`) with covariance
:math:`Σ = σ² (JᵀWJ)^{-1}` (:attr:`~tactile_opt.fitting.FitResult.minimal_covariance`). The
signed distance of a query point :math:`x` to the fitted surface, :math:`d(x; θ)`, has to
first order the variance

.. math::  \operatorname{Var} d(x) = g Σ gᵀ,\qquad g = ∂d/∂θ \text{ at } \hat θ,

and :math:`g` is computed *exactly*, by the compiled CasADi Jacobian the fit itself uses
(:meth:`~tactile_opt.fitting.solvers.CompiledFit.jac`), with the query points packed as the
fit's points. This module is the one place of the toolkit where distance derivatives are
taken:

* :func:`distance_jacobian` and :func:`prediction_std`: exact, in the fit's minimal
  parameters (the map's gates and trial joins);
* :func:`natural_distance_gradients`: :math:`∂d/∂p` in a primitive's natural parameters
  (``to_params()``), by central differences. It serves covariances known only in natural
  parameters: a constrained joint fit
  (:class:`~tactile_opt.fitting.ConstrainedFitResult`) keeps each primitive's natural
  covariance, not its minimal block, frame and reference rotation.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_points
from tactile_opt.errors import TactileOptError
from tactile_opt.fitting.result import FitResult
from tactile_opt.fitting.solvers import bucket_size, compiled_fit
from tactile_opt.geometry import Primitive

__all__ = ["distance_jacobian", "natural_distance_gradients", "prediction_std"]

#: Query points per Jacobian evaluation: larger queries are evaluated in blocks of this many,
#: so only the solver buckets up to this size are ever built for queries.
QUERY_BLOCK = 64
#: Relative step of the central differences of :func:`natural_distance_gradients`.
NATURAL_STEP = 1e-6


def distance_jacobian(result: FitResult, points: ArrayLike) -> FloatArray:
    """Exact ``∂d/∂θ`` of the distance of ``points`` to the fitted surface.

    ``d`` is signed as the fit's residuals (:attr:`~tactile_opt.fitting.FitResult.residuals`:
    along the parameterisation's normal, which may be the opposite of
    ``primitive.signed_distance``, e.g. for a sphere fitted with a negative curvature).

    Parameters
    ----------
    result : FitResult
        The fit (its minimal parameters, reference rotation and local frame are used).
    points : (M, 3) array_like
        Query points [m].

    Returns
    -------
    (M, dof) ndarray
        Row ``i`` is ``∂d(x_i)/∂θ`` [m per local parameter unit], in the parameters of
        :attr:`~tactile_opt.fitting.FitResult.minimal_covariance`.
    """
    pts = as_points(points, "points")
    local = result.frame.to_local(pts)
    out = np.empty((pts.shape[0], result.minimal_params.size))
    for start in range(0, pts.shape[0], QUERY_BLOCK):
        block = local[start : start + QUERY_BLOCK]
        size = bucket_size(block.shape[0])
        cf = compiled_fit(result.kind, size)
        p = cf.pack(block, np.ones(block.shape[0]), result.reference, size)
        out[start : start + block.shape[0]] = cf.jac(result.minimal_params, p, block.shape[0])
    return out * result.frame.scale


def prediction_std(result: FitResult, points: ArrayLike) -> FloatArray:
    """Standard deviation ``√(g Σ gᵀ)`` of the predicted distance of ``points`` to the fitted
    surface (see the module docstring).

    Parameters
    ----------
    result : FitResult
        The fit.
    points : (M, 3) array_like
        Query points [m].

    Returns
    -------
    (M,) ndarray
        Standard deviations [m]; ``inf`` everywhere when the fit's covariance is not finite
        (a singular information matrix).
    """
    pts = as_points(points, "points")
    cov = result.minimal_covariance
    if not np.all(np.isfinite(cov)):
        return np.full(pts.shape[0], np.inf)
    g = distance_jacobian(result, pts)
    var = np.einsum("ij,jk,ik->i", g, cov, g)
    return np.sqrt(np.maximum(var, 0.0))


def natural_distance_gradients(primitive: Primitive, points: ArrayLike) -> FloatArray:
    """``∂d/∂p`` of the signed distance of ``points`` to ``primitive``, ``p`` its natural
    parameters ``primitive.to_params()``, by central differences (step
    ``NATURAL_STEP·max(1, |p_j|)``).

    Parameters
    ----------
    primitive : Primitive
        The surface.
    points : (M, 3) array_like
        Where the distance is differentiated [m].

    Returns
    -------
    (M, n_params) ndarray
        Rows ``g_i`` [m per parameter unit]; a column whose perturbed primitive cannot be
        built is 0.
    """
    pts = as_points(points, "points")
    theta = primitive.to_params()
    out = np.zeros((pts.shape[0], theta.size))
    for j in range(theta.size):
        h = NATURAL_STEP * max(1.0, abs(float(theta[j])))
        up, dn = theta.copy(), theta.copy()
        up[j] += h
        dn[j] -= h
        try:
            out[:, j] = (
                type(primitive).from_params(up).signed_distance(pts)
                - type(primitive).from_params(dn).signed_distance(pts)
            ) / (2.0 * h)
        except TactileOptError:
            out[:, j] = 0.0
    return out
