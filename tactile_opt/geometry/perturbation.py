"""Irregular walls: a seeded, smooth random displacement of a primitive along its normal.

The wall of a :class:`PerturbedSurface` is the zero set of

.. math:: f(x) = d(x) - h(x), \\qquad
          h(x) = σ \\sqrt{2/M} \\sum_{i=1}^{M} \\cos(ω_i · x + φ_i),

with ``d`` the base primitive's signed distance, ``ω_i ~ N(0, I/ℓ²)`` and ``φ_i ~ U(0, 2π)``
drawn once from the seed (random Fourier features of the squared-exponential kernel
``σ² exp(-|x - y|² / 2ℓ²)``). At every point ``E[h²] = σ²`` over seeds; over a patch much
larger than ``ℓ``, the spatial mean of ``h²`` tends to ``σ²`` for each seed, since every mode
has mean square 1/2. The solid (``f < 0``) is the base solid with its wall pushed outwards by
``h``. ``|h| <= σ sqrt(2M)`` everywhere: the :attr:`PerturbedSurface.bound` used to bracket
crossings between two offset copies of the base (:meth:`Primitive.band
<tactile_opt.geometry.Primitive.band>`: radius ± bound for spheres, cylinders and
tori, a shifted plane, a cone with shifted apex, enclosing circular cylinders for an elliptic
base).

Casting (used by :mod:`tactile_opt.geometry.csg`) samples ``f`` along the path only inside
that band, with a step of ``ℓ / 8`` of arc length, and refines every sign change by a
safeguarded Newton–bisection iteration until ``|f| <= 1e-12`` m. Two crossings closer than the
step can be missed only where the path grazes the wall (the two would bound a sliver thinner
than about ``step² · curvature / 8``); for ``ℓ = 0.05`` m and 1 % of a 0.115 m radius that is
a few micrometres.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_points, as_positive
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry.primitive import Primitive

__all__ = ["PerturbedSurface"]

#: Sampling step along paths inside the band, as a fraction of the correlation length.
STEP_FRACTION = 1.0 / 8.0
#: Stop refining a crossing when |f| falls below this [m].
ROOT_TOL = 1e-12
#: Rays that stay inside the band are searched at most this far [m].
RAY_HORIZON = 10.0
_MAX_ITERATIONS = 60
_CHUNK = 2048


@dataclass(frozen=True, eq=False)
class PerturbedSurface:
    """A primitive's wall displaced along its normal by a smooth random field ``h``.

    Parameters
    ----------
    base : Primitive
        The nominal wall.
    sigma : float
        Standard deviation ``σ`` of the displacement [m], > 0.
    correlation_length : float
        Length scale ``ℓ`` of the squared-exponential kernel [m], > 0.
    seed : int or numpy.random.SeedSequence
        Seed of the field (the same seed gives the same wall).
    n_modes : int, optional
        Number ``M`` of random Fourier modes (default 64). More modes make ``h`` closer to a
        Gaussian field but widen the bracketing band ``σ sqrt(2M)``.
    """

    base: Primitive
    sigma: float  # [m]
    correlation_length: float  # [m]
    seed: int | np.random.SeedSequence
    n_modes: int = 64
    frequencies: FloatArray = field(init=False, repr=False)  # (M, 3) [rad/m]
    phases: FloatArray = field(init=False, repr=False)  # (M,) [rad]
    amplitude: float = field(init=False, repr=False)  # σ sqrt(2/M) [m]
    bound: float = field(init=False, repr=False)  # max |h| [m]
    _offsets: tuple[Any, Any] = field(init=False, repr=False)
    _lifted_modes: FloatArray = field(init=False, repr=False)  # (4, M): [ω; φ]

    def __post_init__(self) -> None:
        if not isinstance(self.base, Primitive):
            raise InvalidInputError(
                f"PerturbedSurface base must be a Primitive, got {type(self.base).__name__}"
            )
        sigma = as_positive(self.sigma, "PerturbedSurface sigma")
        ell = as_positive(self.correlation_length, "PerturbedSurface correlation_length")
        if isinstance(self.n_modes, bool) or not isinstance(self.n_modes, int | np.integer):
            raise InvalidInputError(
                f"PerturbedSurface n_modes must be an int, got {self.n_modes!r}"
            )
        if self.n_modes < 1:
            raise InvalidInputError(f"PerturbedSurface n_modes must be >= 1, got {self.n_modes}")
        if not isinstance(self.seed, int | np.integer | np.random.SeedSequence) or isinstance(
            self.seed, bool
        ):
            raise InvalidInputError(
                f"PerturbedSurface seed must be an int or a SeedSequence, got {self.seed!r}"
            )
        m = int(self.n_modes)
        rng = np.random.default_rng(self.seed)
        freqs = rng.normal(size=(m, 3)) / ell
        phases = rng.uniform(0.0, 2.0 * np.pi, m)
        freqs.setflags(write=False)
        phases.setflags(write=False)
        amp = sigma * np.sqrt(2.0 / m)
        object.__setattr__(self, "sigma", sigma)
        object.__setattr__(self, "correlation_length", ell)
        object.__setattr__(self, "n_modes", m)
        object.__setattr__(self, "frequencies", freqs)
        object.__setattr__(self, "phases", phases)
        object.__setattr__(self, "amplitude", float(amp))
        object.__setattr__(self, "bound", float(amp * m))
        object.__setattr__(self, "_offsets", self.base.band(float(amp * m)))
        lifted = np.vstack([freqs.T, phases])
        lifted.setflags(write=False)
        object.__setattr__(self, "_lifted_modes", lifted)

    @classmethod
    def relative(
        cls,
        base: Primitive,
        fraction: float,
        *,
        correlation_length: float,
        seed: int | np.random.SeedSequence,
        reference_size: float | None = None,
        n_modes: int = 64,
    ) -> PerturbedSurface:
        """A perturbation with ``σ = fraction · reference_size``.

        The default reference size is the base's radius (sphere, cylinder; the tube radius of
        a torus; the mean semi-axis of an elliptic cylinder). Planes and cones have none, so
        they need ``reference_size`` [m].
        """
        fraction = as_positive(fraction, "fraction")
        if reference_size is None:
            reference_size = base.characteristic_size
            if reference_size is None:
                raise InvalidInputError(
                    f"reference_size is required for a {base.kind} (it has no radius)"
                )
        size = as_positive(reference_size, "reference_size")
        return cls(base, fraction * size, correlation_length, seed, n_modes)

    # -- the base's identity -----------------------------------------------------------------
    @property
    def kind(self) -> str:
        """The base's kind: the perturbed wall is ground truth for that primitive kind."""
        return self.base.kind

    def dimensions(self) -> dict[str, float]:
        """The base's named dimensions."""
        return self.base.dimensions()

    # -- the field ---------------------------------------------------------------------------
    def _field(self, points: FloatArray, gradient: bool) -> tuple[FloatArray, FloatArray | None]:
        """``h`` (P,) and optionally ``∇h`` (P, 3), evaluated in cache-sized chunks."""
        n = points.shape[0]
        h = np.empty(n)
        grad = np.empty((n, 3)) if gradient else None
        lifted = np.empty((min(n, _CHUNK), 4))
        lifted[:, 3] = 1.0
        for i in range(0, n, _CHUNK):
            chunk = points[i : i + _CHUNK]
            k = chunk.shape[0]
            lifted[:k, :3] = chunk
            phase = lifted[:k] @ self._lifted_modes  # ω·x + φ, (k, M)
            if grad is not None:
                grad[i : i + k] = np.sin(phase) @ self.frequencies
            np.cos(phase, out=phase)
            h[i : i + k] = phase.sum(axis=1)
        h *= self.amplitude
        if grad is not None:
            grad *= -self.amplitude
        return h, grad

    def _displacement(self, points: FloatArray) -> FloatArray:
        return self._field(points, False)[0]

    def displacement(self, points: ArrayLike) -> FloatArray:
        """The outward displacement ``h(x)`` [m] at points (N, 3), shape (N,)."""
        return self._displacement(as_points(points))

    def _signed_distance(self, points: FloatArray) -> FloatArray:
        return self.base._signed_distance(points) - self._displacement(points)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """The implicit function ``f = d - h`` [m], shape (N,): negative inside.

        Close to the wall ``f`` approximates the signed distance to first order in the slope
        of ``h`` (``|∇h| ~ σ/ℓ``); its zero set is exactly the perturbed wall.
        """
        return self._signed_distance(as_points(points))

    def _gradient(self, points: FloatArray) -> FloatArray:
        grad_h = self._field(points, True)[1]
        assert grad_h is not None
        return self.base._normal(points) - grad_h

    def _value_and_gradient(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        h, grad_h = self._field(points, True)
        assert grad_h is not None
        return self.base._signed_distance(points) - h, self.base._normal(points) - grad_h

    def _normal(self, points: FloatArray) -> FloatArray:
        g = self._gradient(points)
        return g / np.linalg.norm(g, axis=1, keepdims=True)

    def normal_at(self, points: ArrayLike) -> FloatArray:
        """Outward unit normal ``∇f / |∇f|`` at points (N, 3), shape (N, 3)."""
        return self._normal(as_points(points))

    # -- casting -----------------------------------------------------------------------------
    def _path_roots(self, path: Any, lo: FloatArray, hi: FloatArray) -> FloatArray:
        """Crossings of ``f = 0`` with parameter in ``(lo, hi]``, sorted, inf-padded (N, M)."""
        n = path.n
        speed = path.speed
        hi = np.minimum(hi, lo + RAY_HORIZON / speed)
        outer, inner = self._offsets
        events = []
        for prim in (outer, inner):
            if prim is None:
                continue
            r = path.primitive_roots(prim)
            events.append(np.where((r > lo[:, None]) & (r < hi[:, None]), r, np.inf))
        ev = np.sort(np.concatenate(events, axis=1), axis=1)
        bounds = np.concatenate([lo[:, None], ev, hi[:, None]], axis=1)
        # segment k spans bounds[k] .. next finite bound; infs after the last event collapse
        a = bounds[:, :-1]
        b = bounds[:, 1:]
        b = np.where(np.isfinite(b), b, hi[:, None])
        valid = np.isfinite(a) & (b > a)
        mid = np.where(valid, 0.5 * (a + np.where(valid, b, 0.0)), 0.0)
        mid = np.where(valid, mid, lo[:, None])
        s_rows = np.repeat(np.arange(n), mid.shape[1])
        pts = path.point(s_rows, mid.ravel())
        in_band = np.ones(pts.shape[0], dtype=bool)
        if outer is not None:
            in_band &= outer._signed_distance(pts) < 0.0
        if inner is not None:
            in_band &= inner._signed_distance(pts) >= 0.0
        band = valid & in_band.reshape(mid.shape)
        seg_rows, seg_cols = np.nonzero(band)
        if seg_rows.size == 0:
            return np.zeros((n, 0))
        sa = a[seg_rows, seg_cols]
        sb = b[seg_rows, seg_cols]
        step = STEP_FRACTION * self.correlation_length / speed[seg_rows]
        count = np.ceil((sb - sa) / step).astype(np.intp) + 1  # samples incl. both ends
        seg_of = np.repeat(np.arange(seg_rows.size), count)
        first = np.cumsum(count) - count
        k = np.arange(seg_of.size) - first[seg_of]
        frac = k / (count[seg_of] - 1)
        t = sa[seg_of] + (sb - sa)[seg_of] * frac
        rows = seg_rows[seg_of]
        f = self._signed_distance(path.point(rows, t))
        inside = f < 0.0
        change = (seg_of[1:] == seg_of[:-1]) & (inside[1:] != inside[:-1])
        i = np.nonzero(change)[0]
        if i.size == 0:
            return np.zeros((n, 0))
        roots = self._refine(path, rows[i], t[i], t[i + 1], f[i], f[i + 1])
        br = rows[i]
        # pack per row: the brackets are already in row-major, increasing-t order
        per_row = np.bincount(br, minlength=n)
        width = int(per_row.max())
        out = np.full((n, width), np.inf)
        start = np.cumsum(per_row) - per_row
        col = np.arange(br.size) - start[br]
        out[br, col] = roots
        return out

    def _refine(
        self,
        path: Any,
        rows: np.ndarray,
        ta: FloatArray,
        tb: FloatArray,
        fa: FloatArray,
        fb: FloatArray,
    ) -> FloatArray:
        """Safeguarded Newton–bisection on brackets ``[ta, tb]`` with ``f(ta) f(tb) <= 0``."""
        ta, tb, fa, fb = ta.copy(), tb.copy(), fa.copy(), fb.copy()
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(fb != fa, ta - fa * (tb - ta) / (fb - fa), 0.5 * (ta + tb))
        x = np.clip(np.nan_to_num(x, nan=0.0), np.minimum(ta, tb), np.maximum(ta, tb))
        result = x.copy()
        active = np.arange(rows.size)
        speed = path.speed[rows]
        for _ in range(_MAX_ITERATIONS):
            if active.size == 0:
                break
            r = rows[active]
            xa = x[active]
            p = path.point(r, xa)
            fx, grad = self._value_and_gradient(p)
            dfx = np.einsum("ij,ij->i", grad, path.velocity(r, xa))
            result[active] = xa
            left = np.sign(fx) == np.sign(fa[active])
            ta[active] = np.where(left, xa, ta[active])
            fa[active] = np.where(left, fx, fa[active])
            tb[active] = np.where(left, tb[active], xa)
            fb[active] = np.where(left, fb[active], fx)
            done = (np.abs(fx) <= ROOT_TOL) | (
                np.abs(tb[active] - ta[active]) * speed[active] <= ROOT_TOL
            )
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = xa - fx / dfx
            lo_b = np.minimum(ta[active], tb[active])
            hi_b = np.maximum(ta[active], tb[active])
            ok = np.isfinite(newton) & (newton > lo_b) & (newton < hi_b)
            x[active] = np.where(ok, newton, 0.5 * (lo_b + hi_b))
            active = active[~done]
        return result
