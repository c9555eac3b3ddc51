"""The reachable workspace of the probing arm (numpy only).

The paper's arm is a 3-DOF anthropomorphic manipulator (shoulder yaw, shoulder pitch, elbow)
with links ``L1 = 0.2032 m`` and ``L2 = 0.1524 m``. Its tip reaches the spherical shell
``|L1 - L2| <= |x - shoulder| <= L1 + L2`` around the shoulder. In the field the arm rides a
prismatic link along the bore (the 4-DOF system): the shoulder then slides on the segment
``shoulder + s·stroke_axis``, ``s ∈ [0, stroke]``, and the workspace is the union of the shells.

With ``d(x, s) = |x - c(s)|``, the distances ``{d(x, s) : s ∈ [0, stroke]}`` form the interval
``[d_min, d_max]`` (``d_min`` the distance to the segment, ``d_max`` the larger end-point
distance), so ``x`` is reachable iff ``d_min <= r_out`` and ``d_max >= r_in``. Joint limits are
not modelled here (the MuJoCo arm has them).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import (
    FloatArray,
    as_directions,
    as_points,
    as_unit_vector3,
    as_vector3,
)
from tactile_opt.errors import DegenerateError, InvalidInputError

__all__ = ["LINK_LENGTHS", "Workspace"]

#: Link lengths of the paper's arm (upper arm, forearm + probe) [m].
LINK_LENGTHS: tuple[float, float] = (0.2032, 0.1524)


def _sphere_interval(o: FloatArray, d: FloatArray, c: FloatArray, r: float) -> FloatArray:
    """(N, 2) parameter interval of unit rays inside the ball (c, r); NaN where missed."""
    p = o - c
    b = np.einsum("ij,ij->i", p, d)
    q = p - b[:, None] * d
    disc = r * r - np.einsum("ij,ij->i", q, q)
    sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
    return np.column_stack([-b - sq, -b + sq])


@dataclass(frozen=True)
class Workspace:
    """Reachable set of the arm tip: a spherical shell, optionally swept along a stroke.

    Parameters
    ----------
    shoulder : (3,) array_like
        Shoulder position at ``s = 0`` [m].
    link_lengths : tuple of float
        ``(L1, L2)`` [m]; the shell radii are ``|L1 - L2|`` and ``L1 + L2``.
    stroke_axis : (3,) array_like
        Direction of the prismatic link (normalised); ignored when ``stroke == 0``.
    stroke : float
        Length of the prismatic travel [m] (0 for the fixed 3-DOF arm).
    yaw_axis : (3,) array_like
        Axis of the shoulder yaw joint (the base orientation; normalised). Together with
        ``shoulder`` it is the robot base pose.
    min_reach, max_reach : float, optional
        Inner and outer radii of the shell [m], when the elbow's joint limits or its
        conditioning keep the tip within a thinner shell than ``|L1 - L2|`` .. ``L1 + L2``
        (the simulated arm); default those.
    """

    shoulder: FloatArray  # (3,) [m]
    link_lengths: tuple[float, float] = LINK_LENGTHS  # [m]
    stroke_axis: FloatArray = (0.0, 0.0, -1.0)  # type: ignore[assignment]
    stroke: float = 0.0  # [m]
    yaw_axis: FloatArray = (0.0, 0.0, 1.0)  # type: ignore[assignment]
    min_reach: float | None = None  # [m]
    max_reach: float | None = None  # [m]

    def __post_init__(self) -> None:
        object.__setattr__(self, "yaw_axis", as_unit_vector3(self.yaw_axis, "Workspace yaw_axis"))
        object.__setattr__(self, "shoulder", as_vector3(self.shoulder, "Workspace shoulder"))
        object.__setattr__(
            self, "stroke_axis", as_unit_vector3(self.stroke_axis, "Workspace stroke_axis")
        )
        lengths = tuple(float(x) for x in self.link_lengths)
        if len(lengths) != 2 or not all(np.isfinite(x) and x > 0 for x in lengths):
            raise InvalidInputError(
                f"Workspace link_lengths must be two positive lengths, got {self.link_lengths}"
            )
        object.__setattr__(self, "link_lengths", lengths)
        stroke = float(self.stroke)
        if not np.isfinite(stroke) or stroke < 0:
            raise InvalidInputError(f"Workspace stroke must be finite and >= 0, got {stroke}")
        object.__setattr__(self, "stroke", stroke)
        lo, hi = abs(lengths[0] - lengths[1]), sum(lengths)
        for name in ("min_reach", "max_reach"):
            v = getattr(self, name)
            if v is not None:
                r = float(v)
                if not (np.isfinite(r) and lo <= r <= hi):
                    raise InvalidInputError(
                        f"Workspace {name} must be in [|L1 - L2|, L1 + L2] = [{lo:.4g}, "
                        f"{hi:.4g}] m, got {v}"
                    )
                object.__setattr__(self, name, r)
        if not self.inner_radius < self.outer_radius:
            raise InvalidInputError(
                f"Workspace min_reach {self.inner_radius} must be < max_reach {self.outer_radius}"
            )

    @property
    def outer_radius(self) -> float:
        """``L1 + L2`` [m], or ``max_reach`` when given."""
        if self.max_reach is not None:
            return self.max_reach
        return self.link_lengths[0] + self.link_lengths[1]

    @property
    def inner_radius(self) -> float:
        """``|L1 - L2|`` [m], or ``min_reach`` when given."""
        if self.min_reach is not None:
            return self.min_reach
        return abs(self.link_lengths[0] - self.link_lengths[1])

    @property
    def shoulder_end(self) -> FloatArray:
        """Shoulder position at the end of the stroke [m]."""
        return self.shoulder + self.stroke * self.stroke_axis

    def shoulder_for(self, points: ArrayLike) -> FloatArray:
        """Stroke positions ``s`` [m] that bring the shoulder nearest each point, shape (N,)."""
        p = as_points(points)
        s = (p - self.shoulder) @ self.stroke_axis
        return np.clip(s, 0.0, self.stroke)

    def _distance_range(self, p: FloatArray) -> tuple[FloatArray, FloatArray]:
        s = np.clip((p - self.shoulder) @ self.stroke_axis, 0.0, self.stroke)
        d_min = np.linalg.norm(p - (self.shoulder + s[:, None] * self.stroke_axis), axis=1)
        d_max = np.maximum(
            np.linalg.norm(p - self.shoulder, axis=1),
            np.linalg.norm(p - self.shoulder_end, axis=1),
        )
        return d_min, d_max

    def contains(self, points: ArrayLike) -> np.ndarray:
        """Boolean mask of reachable points, shape (N,)."""
        d_min, d_max = self._distance_range(as_points(points))
        return (d_min <= self.outer_radius) & (d_max >= self.inner_radius)

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """Axis-aligned bounding box of the workspace, ``(lower (3,), upper (3,))`` [m]."""
        ends = np.vstack([self.shoulder, self.shoulder_end])
        r = self.outer_radius
        return ends.min(axis=0) - r, ends.max(axis=0) + r

    def sample(
        self,
        rng: np.random.Generator,
        n: int,
        *,
        within: Callable[[FloatArray], np.ndarray] | None = None,
        max_rounds: int = 64,
    ) -> FloatArray:
        """``n`` points drawn uniformly in the workspace (and in ``within``, a mask function
        such as ``env.contains``), by rejection from the bounding box; shape (n, 3) [m].

        Raises
        ------
        DegenerateError
            If fewer than ``n`` points are accepted after ``max_rounds`` rounds of ``4 n``
            draws (the region is a tiny part of the box, or empty).
        """
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy Generator, got {type(rng).__name__}")
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise InvalidInputError(f"n must be a positive integer, got {n!r}")
        lo, hi = self.bounds()
        kept: list[FloatArray] = []
        count = 0
        for _ in range(max_rounds):
            p = rng.uniform(lo, hi, (4 * int(n), 3))
            ok = self.contains(p)
            if within is not None:
                ok &= np.asarray(within(p), dtype=bool)
            kept.append(p[ok])
            count += int(ok.sum())
            if count >= n:
                return np.vstack(kept)[: int(n)]
        raise DegenerateError(
            f"only {count} of {n} points accepted in {max_rounds} rounds: the region to sample "
            "is empty or a tiny part of the workspace"
        )

    def exit_distance(self, origins: ArrayLike, directions: ArrayLike) -> FloatArray:
        """Distance along each ray at which it first leaves the workspace [m], shape (N,).

        Exact: the outer boundary is a capsule (a finite cylinder and two balls of radius
        ``L1 + L2``), the forbidden inner region the lens where both end balls of radius
        ``|L1 - L2|`` overlap. Rays starting outside the workspace give 0.
        """
        o = as_points(origins, "origins")
        d = as_directions(directions, "directions")
        r_out, r_in = self.outer_radius, self.inner_radius
        c0, c1 = self.shoulder, self.shoulder_end
        # outer: last parameter still inside the capsule = max over its convex pieces
        candidates = [_sphere_interval(o, d, c0, r_out)[:, 1]]
        if self.stroke > 0:
            candidates.append(_sphere_interval(o, d, c1, r_out)[:, 1])
            a = self.stroke_axis
            p = o - c0
            p_perp = p - (p @ a)[:, None] * a
            d_perp = d - (d @ a)[:, None] * a
            qa = np.einsum("ij,ij->i", d_perp, d_perp)
            qb = np.einsum("ij,ij->i", p_perp, d_perp)
            qc = np.einsum("ij,ij->i", p_perp, p_perp) - r_out * r_out
            with np.errstate(divide="ignore", invalid="ignore"):
                disc = qb * qb - qa * qc
                sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
                lo_c = np.where(qa > 1e-18, (-qb - sq) / qa, np.where(qc <= 0, -np.inf, np.nan))
                hi_c = np.where(qa > 1e-18, (-qb + sq) / qa, np.where(qc <= 0, np.inf, np.nan))
                pa, da = p @ a, d @ a
                moving = np.abs(da) > 1e-15  # else parallel to the end planes
                safe = np.where(moving, da, 1.0)
                t_a = (0.0 - pa) / safe
                t_b = (self.stroke - pa) / safe
            within = (pa >= 0) & (pa <= self.stroke)
            lo_s = np.where(moving, np.minimum(t_a, t_b), np.where(within, -np.inf, np.nan))
            hi_s = np.where(moving, np.maximum(t_a, t_b), np.where(within, np.inf, np.nan))
            lo = np.maximum(lo_c, lo_s)
            hi = np.minimum(hi_c, hi_s)
            candidates.append(np.where(lo <= hi, hi, np.nan))
        t_out = np.nanmax(np.column_stack(candidates), axis=1)
        # inner: first entry into the lens of the two inner balls
        i0 = _sphere_interval(o, d, c0, r_in)
        i1 = _sphere_interval(o, d, c1, r_in) if self.stroke > 0 else i0
        lo = np.maximum(i0[:, 0], i1[:, 0])
        hi = np.minimum(i0[:, 1], i1[:, 1])
        t_in = np.where((lo <= hi) & (hi > 0), np.maximum(lo, 0.0), np.inf)
        t_in = np.where(np.isnan(t_in), np.inf, t_in)
        out = np.minimum(np.where(np.isnan(t_out), 0.0, t_out), t_in)
        inside = self.contains(o)
        return np.where(inside, np.maximum(out, 0.0), 0.0)
