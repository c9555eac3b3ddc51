r"""What ``converged`` means for a geometric fit: a minimum consistent with the noise.

A fit is reported converged only if all of these hold:

1. **the solver succeeded** (its own status, kept apart as ``FitResult.solver_success``);
2. **the gradient is small** — the Bates–Watts *relative offset* of the residual vector,

   .. math:: \mathrm{RO} = \frac{\lVert Q_1^T \sqrt{W} r\rVert / \sqrt{p}}{σ_{\mathrm{ref}}}
             \le 10^{-3},

   with ``Q₁`` an orthonormal basis of the columns of ``√W J`` and ``p`` the degrees of freedom:
   the length of the remaining Gauss–Newton step in units of the parameters' standard error
   (scale-free; Bates & Watts, *Nonlinear Regression Analysis*, 1988, §2.2.3).
   ``σ_ref`` is the given noise σ, else the residual estimate, floored at
   :data:`NOISE_FLOOR` (local units) so that exact data keep a finite ratio;
3. **the information matrix is invertible** (the covariance is finite);
4. **with σ given, the χ² test passes** — ``Σ w r² / σ² <= χ²_{N−p}(1 − α)`` at
   :data:`CHI2_ALPHA` = 10⁻⁶. This is a gross-misfit test, not a model-selection test: a
   correct model with Gaussian noise fails it once in a million fits, while a fit of ``N``
   points whose RMS exceeds ``√(χ²_{N−p}(1 − α) / N) σ`` fails it: 2.8σ for a plane of 3
   points, 1.73σ for a torus of 8, 1.47σ for 40 points — every fit with an RMS above 3σ,
   whatever ``N``. Callers that choose models keep their own, stricter levels (the
   segmentation tests consistency at 10⁻³).
"""

from __future__ import annotations

import functools

import numpy as np

from tactile_opt._validation import FloatArray

__all__ = [
    "CHI2_ALPHA",
    "GRADIENT_TOL",
    "NOISE_FLOOR",
    "chi2_bound",
    "relative_offset",
]

#: Level of the χ² misfit test of a fit with a given σ.
CHI2_ALPHA = 1e-6
#: Largest Bates–Watts relative offset of a converged fit.
GRADIENT_TOL = 1e-3
#: Smallest reference noise in the relative offset (local units, ≈ √eps).
NOISE_FLOOR = 1.5e-8


@functools.cache
def chi2_bound(dof: int, alpha: float = CHI2_ALPHA) -> float:
    """Upper ``1 − alpha`` quantile of a χ² with ``max(dof, 1)`` degrees of freedom."""
    from scipy.stats import chi2

    return float(chi2.ppf(1.0 - alpha, max(int(dof), 1)))


def relative_offset(
    jac: FloatArray, weights: FloatArray, residuals: FloatArray, sigma_ref: float
) -> float:
    """The Bates–Watts relative offset (module docstring) of residuals ``r`` (N,) with
    Jacobian ``J`` (N, p), weights (N,) and reference noise ``σ_ref`` (same units as ``r``);
    ``inf`` if anything is not finite."""
    if not (np.all(np.isfinite(jac)) and np.all(np.isfinite(residuals))):
        return float("inf")
    sw = np.sqrt(weights)
    q, _ = np.linalg.qr(jac * sw[:, None])
    projected = q.T @ (residuals * sw)
    p = max(jac.shape[1], 1)
    return float(np.linalg.norm(projected) / np.sqrt(p) / max(sigma_ref, NOISE_FLOOR))
