r"""Gaussian-process implicit surface exploration (registry name ``gpis``; numpy + scipy).

The modern baseline of active tactile exploration (Dragiev et al. 2011; Yi et al. 2016): the
wall is the zero level set of a function ``f`` with a Gaussian-process prior
(squared-exponential kernel ``k(x, y) = s² exp(-|x - y|²/(2ℓ²))``, zero mean) observed at

* every touch: ``f = 0`` (noise σ);
* a point ``retract_depth`` behind every touch along its approach: ``f = +retract_depth``
  (rock side);
* points along the travelled paths (free space): ``f = -min(distance to the nearest touch,
  free_value)``.

The next path is a line from the tip along the sampled direction whose ray passes the point of
highest acquisition ``var(x) · exp(-μ(x)²/(2 (free_value/2)²))`` — the predictive variance near
the zero level set — up to where the posterior mean first crosses zero (the predicted wall).
The strategy maps without primitives; the run's map (the same :class:`MapState`) fits
primitives to its touches, so it is judged by the same oracle.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.info_gain import _random_rotation, fibonacci_directions
from tactile_opt.exploration.motions import Line, Motion
from tactile_opt.exploration.options import (
    ANGLE,
    COUNT,
    NONNEGATIVE,
    POSITIVE,
    StrategyOptions,
    option,
)
from tactile_opt.exploration.strategy import Outcome, Strategy, View

__all__ = ["GpisOptions", "GpisSearch", "ImplicitSurfaceGP"]


class ImplicitSurfaceGP:
    """A Gaussian process over 3-D points with a squared-exponential kernel (fit once per
    observation set, queried many times).

    Parameters
    ----------
    points : (N, 3) array_like
        Observation sites [m].
    values : (N,) array_like
        Observed ``f`` [m].
    noise : (N,) array_like
        Observation noise standard deviations [m].
    length_scale : float
        ``ℓ`` [m].
    amplitude : float
        ``s`` [m].
    """

    def __init__(
        self,
        points: FloatArray,
        values: FloatArray,
        noise: FloatArray,
        length_scale: float,
        amplitude: float,
    ) -> None:
        from scipy.linalg import cho_factor, cho_solve

        self.x = np.asarray(points, dtype=float).reshape(-1, 3)
        self.length_scale = float(length_scale)
        self.amplitude = float(amplitude)
        k = self.kernel(self.x, self.x) + np.diag(np.asarray(noise, dtype=float) ** 2 + 1e-10)
        self._factor = cho_factor(k, lower=True)
        self._solve = cho_solve
        self.alpha = cho_solve(self._factor, np.asarray(values, dtype=float))

    def kernel(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """``k(a_i, b_j)``, shape (len(a), len(b)) [m²]."""
        d2 = np.sum((a[:, None, :] - b[None, :, :]) ** 2, axis=2)
        return self.amplitude**2 * np.exp(-0.5 * d2 / self.length_scale**2)

    def predict(self, query: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Posterior mean [m] and variance [m²] at ``query`` (M, 3)."""
        q = np.asarray(query, dtype=float).reshape(-1, 3)
        ks = self.kernel(q, self.x)
        mean = ks @ self.alpha
        v = self._solve(self._factor, ks.T)
        var = self.amplitude**2 - np.einsum("ij,ji->i", ks, v)
        return mean, np.maximum(var, 0.0)


@dataclass(frozen=True)
class GpisOptions(StrategyOptions):
    """Options of ``gpis`` (see the module docstring)."""

    strategy: ClassVar[str] = "gpis"

    length_scale: float = option(0.08, POSITIVE, "kernel length scale [m]")
    free_value: float = option(0.05, POSITIVE, "cap of the free-space values [m]")
    retract_depth: float = option(
        0.01, POSITIVE, "depth of the rock-side observation behind each touch [m]"
    )
    n_directions: int = option(64, COUNT, "sampled line directions per step")
    step: float = option(0.02, POSITIVE, "spacing of the query points along each ray [m]")
    horizon: float = option(0.6, POSITIVE, "longest ray examined [m]")
    free_spacing: float = option(
        0.05, POSITIVE, "spacing of the free-space samples along travelled paths [m]"
    )
    max_free: int = option(300, COUNT, "most free-space samples kept (the most recent)")
    allowed_half_angle: float = option(
        1.3962634015954636,
        ANGLE,
        "lines keep within this angle of the reverse approach of the last touch [rad]",
    )
    min_travel: float = option(0.02, NONNEGATIVE, "lines need this much room in the workspace [m]")


class GpisSearch(Strategy):
    """Touch where the implicit surface is most uncertain (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        The strategy's random stream.
    **options
        See :class:`GpisOptions`.
    """

    name = "gpis"
    Options = GpisOptions
    length_scale: float
    free_value: float
    retract_depth: float
    n_directions: int
    step: float
    horizon: float
    free_spacing: float
    max_free: int
    allowed_half_angle: float
    min_travel: float

    def __init__(self, *, rng: np.random.Generator, **options: Any) -> None:
        super().__init__(rng=rng, **options)
        self.touches: list[FloatArray] = []
        self.behind: list[FloatArray] = []
        self.free: list[FloatArray] = []
        self._last_free: FloatArray | None = None

    def model(self, sigma: float) -> ImplicitSurfaceGP | None:
        """The current GP (None before the first touch)."""
        if not self.touches:
            return None
        t = np.asarray(self.touches)
        b = np.asarray(self.behind)
        f = np.asarray(self.free[-self.max_free :]).reshape(-1, 3)
        if len(f):
            near = np.min(np.linalg.norm(f[:, None, :] - t[None, :, :], axis=2), axis=1)
            keep = near > 0.5 * self.free_spacing
            f, near = f[keep], near[keep]
            fv = -np.minimum(near, self.free_value)
        else:
            fv = np.empty(0)
        x = np.vstack([t, b, f])
        y = np.concatenate([np.zeros(len(t)), np.full(len(b), self.retract_depth), fv])
        noise = np.concatenate(
            [np.full(len(t), sigma), np.full(len(b), sigma), np.full(len(f), 2.0 * sigma)]
        )
        return ImplicitSurfaceGP(x, y, noise, self.length_scale, self.free_value)

    def next_path(self, view: View) -> Sequence[Motion]:
        gp = self.model(view.map.sigma)
        if gp is None:
            return [Line(self.random_direction(view=view))]
        p = np.asarray(view.position, dtype=float)
        d = fibonacci_directions(self.n_directions) @ _random_rotation(self.rng).T
        if self._last_free is not None:
            d = d[d @ self._last_free >= np.cos(self.allowed_half_angle)]
        room = view.workspace.exit_distance(np.broadcast_to(p, d.shape), d)
        d, room = d[room >= self.min_travel], room[room >= self.min_travel]
        if len(d) == 0:
            return [Line(self.random_direction(self._last_free, view=view))]
        s = np.arange(1, int(self.horizon / self.step) + 1) * self.step  # (S,)
        q = p + d[:, None, :] * s[None, :, None]  # (M, S, 3)
        mean, var = gp.predict(q.reshape(-1, 3))
        mean, var = mean.reshape(len(d), len(s)), var.reshape(len(d), len(s))
        valid = s[None, :] <= room[:, None]
        crossed = np.cumsum(mean >= 0.0, axis=1) > 0  # at or beyond the predicted wall
        first = valid & (np.cumsum(crossed, axis=1) <= 1)  # up to the first crossing
        width = 0.5 * self.free_value
        acq = np.where(first, var * np.exp(-0.5 * (mean / width) ** 2), -np.inf)
        i = int(np.unravel_index(np.argmax(acq), acq.shape)[0])
        return [Line(d[i])]

    def observe(self, outcome: Outcome, view: View) -> None:
        for r in outcome.results:
            path = np.asarray(r.path, dtype=float).reshape(-1, 3)
            for a, b in itertools.pairwise(path):
                n = int(np.linalg.norm(b - a) // self.free_spacing)
                for k in range(1, n + 1):
                    self.free.append(a + (b - a) * k / (n + 1))
        hit = outcome.touch_result
        if hit is None:
            return
        point = np.asarray(hit.touch.point, dtype=float)
        approach = np.asarray(hit.touch.approach, dtype=float)
        self.touches.append(point)
        self.behind.append(point + self.retract_depth * approach)
        self._last_free = -approach
