"""Vectorised polynomial root helpers for exact ray intersection (numpy only)."""

from __future__ import annotations

import numpy as np

from tactile_opt._validation import FloatArray


def quadratic_roots(a: FloatArray, b_half: FloatArray, c: FloatArray) -> FloatArray:
    """Real roots of ``a t² + 2 b_half t + c = 0`` for arrays of coefficients.

    Uses the cancellation-free form ``q = -(b + sign(b)·sqrt(disc))``; when ``a`` vanishes the
    single root of the linear equation is returned. Missing roots are NaN.

    Returns
    -------
    (N, 2) ndarray
        Sorted roots, NaN where absent (a tangent double root is returned twice).
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b_half, dtype=float)
    c = np.asarray(c, dtype=float)
    n = a.shape[0]
    out = np.full((n, 2), np.nan)
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), np.abs(c))
    scale = np.where(scale > 0, scale, 1.0)
    a_s, b_s, c_s = a / scale, b / scale, c / scale
    disc = b_s * b_s - a_s * c_s
    # a discriminant within rounding of zero is a double root (a tangent, or a cone's apex
    # crossed along its axis), not a miss; on either side of zero, since a rounded positive
    # discriminant would split the double root by sqrt(rounding) (1e-8 of the scale: a ray
    # down a cone's axis then stopped 2e-8 m short of the apex)
    rounding = 8.0 * np.finfo(float).eps * (b_s * b_s + np.abs(a_s * c_s))
    disc = np.where(np.abs(disc) <= rounding, 0.0, disc)
    quad = np.abs(a_s) > 1e-14
    ok = quad & (disc >= 0)
    sq = np.sqrt(np.where(ok, disc, 0.0))
    sgn = np.where(b_s >= 0, 1.0, -1.0)
    q = -(b_s + sgn * sq)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r1 = np.where(ok, q / np.where(quad, a_s, 1.0), np.nan)
        r2 = np.where(ok & (q != 0), c_s / np.where(q != 0, q, 1.0), np.where(ok, r1, np.nan))
        lin = ~quad & (np.abs(b_s) > 1e-300)
        r_lin = np.where(lin, -c_s / (2.0 * np.where(lin, b_s, 1.0)), np.nan)
    out[:, 0] = np.where(quad, r1, r_lin)
    out[:, 1] = np.where(quad, r2, np.nan)
    return np.sort(out, axis=1)


def quartic_real_roots(coeffs: FloatArray) -> FloatArray:
    """Real roots of monic quartics ``t⁴ + c3 t³ + c2 t² + c1 t + c0`` (one per row).

    Roots come from the eigenvalues of the batched companion matrix; complex pairs (imaginary
    part above a relative tolerance) are dropped together, and every real root is refined by
    safeguarded Newton steps on the polynomial.

    Parameters
    ----------
    coeffs : (N, 4) ndarray
        ``[c3, c2, c1, c0]`` per row.

    Returns
    -------
    (N, 4) ndarray
        Sorted real roots, NaN-padded.
    """
    coeffs = np.asarray(coeffs, dtype=float)
    n = coeffs.shape[0]
    if n == 0:
        return np.zeros((0, 4))
    comp = np.zeros((n, 4, 4))
    comp[:, 0, :] = -coeffs
    comp[:, 1, 0] = 1.0
    comp[:, 2, 1] = 1.0
    comp[:, 3, 2] = 1.0
    eig = np.linalg.eigvals(comp)
    scale = 1.0 + np.max(np.abs(eig), axis=1, keepdims=True)
    real = np.abs(eig.imag) <= 1e-7 * scale
    t = np.where(real, eig.real, np.nan)
    c3, c2, c1, c0 = (coeffs[:, i : i + 1] for i in range(4))
    for _ in range(4):
        f = (((t + c3) * t + c2) * t + c1) * t + c0
        df = ((4.0 * t + 3.0 * c3) * t + 2.0 * c2) * t + c1
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(np.abs(df) > 1e-300, f / df, 0.0)
        t_new = t - step
        f_new = (((t_new + c3) * t_new + c2) * t_new + c1) * t_new + c0
        better = np.abs(f_new) < np.abs(f)
        t = np.where(better, t_new, t)
    return np.sort(t, axis=1)
