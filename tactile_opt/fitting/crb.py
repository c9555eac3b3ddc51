r"""The Cramér–Rao bound of a geometric fit.

With isotropic Gaussian noise of standard deviation σ on each point, the distance of a noisy
point to the true surface is, to first order, Gaussian with the same σ along the normal, so
the Fisher information of the surface parameters θ is ``JᵀWJ / σ²`` with ``J = ∂d/∂θ`` at
the true surface. Its inverse bounds the covariance of any unbiased estimator; the
least-squares fit attains it asymptotically. Used to judge where to touch next.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_instance, as_length, frozen
from tactile_opt.errors import DegenerateError
from tactile_opt.fitting.nls import minimal_covariance, prepare_points
from tactile_opt.fitting.parameterisations import kind_spec, minimal_from_primitive
from tactile_opt.fitting.result import natural_covariance
from tactile_opt.fitting.solvers import bucket_size, compiled_fit
from tactile_opt.geometry import Primitive

__all__ = ["CramerRaoBound", "crb"]


@dataclass(frozen=True)
class CramerRaoBound:
    """The bound for one primitive and point set.

    Attributes
    ----------
    kind : str
        Primitive kind.
    covariance : (n_params, n_params) ndarray
        Bound on the covariance of ``primitive.to_params()`` [m, rad].
    minimal_covariance : (dof, dof) ndarray
        Bound on the minimal parameters (local units of the point set's frame).
    std : dict
        Bound on the standard deviation of each named dimension [m, rad].
    """

    kind: str
    covariance: FloatArray
    minimal_covariance: FloatArray
    std: dict[str, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "covariance", frozen(np.array(self.covariance, dtype=float)))
        object.__setattr__(
            self, "minimal_covariance", frozen(np.array(self.minimal_covariance, dtype=float))
        )


def crb(
    primitive: Primitive,
    points: ArrayLike,
    sigma: float,
    *,
    weights: ArrayLike | None = None,
) -> CramerRaoBound:
    """Cramér–Rao bound of fitting ``primitive`` from touches at ``points``.

    Parameters
    ----------
    primitive : Primitive
        The true surface (plane, sphere, cylinder, cone or torus).
    points : (N, 3) array_like
        Touch locations [m]; they are projected onto ``primitive`` first, so noisy or
        nominal touch points may be given.
    sigma : float
        Noise standard deviation per point [m].
    weights : (N,) array_like, optional
        Relative inverse variances (as in :func:`~tactile_opt.fitting.fit`).

    Returns
    -------
    CramerRaoBound

    Raises
    ------
    DegenerateError
        The points do not determine the primitive (singular Fisher information).
    """
    as_instance(primitive, Primitive, "crb primitive", optional=False)
    kind = primitive.kind
    spec = kind_spec(kind)
    sigma = as_length(sigma, "sigma")
    on_surface = primitive.project(points)
    prep = prepare_points(on_surface, kind, weights)
    theta, r0 = minimal_from_primitive(primitive, prep.frame)
    cf = compiled_fit(kind, bucket_size(prep.local.shape[0]))
    p = cf.pack(prep.local, prep.weights, r0, cf.bucket)
    jac = cf.jac(theta, p, prep.local.shape[0])
    cov, ok = minimal_covariance(jac, prep.weights, sigma / prep.frame.scale)
    if not ok:
        raise DegenerateError(
            f"the {prep.local.shape[0]} points do not determine the {kind} "
            "(singular Fisher information)"
        )
    nat = natural_covariance(kind, theta, r0, prep.frame, cov)
    std = {name: float(np.sqrt(max(nat[i, i], 0.0))) for name, i in spec.dimension_index.items()}
    return CramerRaoBound(kind, nat, cov, std)
