"""The geometric probe: exact contacts in an environment, with seeded measurement noise.

The tip moves along a straight segment or a circular arc until it touches the wall, leaves the
workspace or reaches its travel limit. Contacts are exact (ray / arc casting over the CSG free
space); the reported point is the true tip centre plus isotropic Gaussian noise (default
σ = 1 mm, the paper's simulations). After a contact the tip backs off along the path it came by
``retract`` so that the next motion starts strictly inside the free space; the retraction is
part of the travelled path. A ball tip of radius ``r`` is modelled exactly by moving its centre
in the free space eroded by ``r`` (:meth:`Environment.eroded`): contacts then report tip
centres, as the MuJoCo arm does.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import (
    FloatArray,
    as_nonnegative,
    as_positive,
    as_rng,
    as_unit_vector3,
    as_vector3,
)
from tactile_opt.environments.environment import Environment
from tactile_opt.environments.workspace import Workspace
from tactile_opt.errors import (
    DegenerateError,
    InvalidInputError,
    OutsideFreeSpaceError,
    OutsideWorkspaceError,
)
from tactile_opt.probing.sliding import follow_wall
from tactile_opt.probing.touch import ProbeResult, ProbeStatus, Touch

logger = logging.getLogger(__name__)

__all__ = ["GeometricProbe"]

#: Angular step [rad] of the polyline drawn for an arc, and of the workspace-exit search.
_ARC_DRAW_STEP = math.radians(2.0)
#: Most samples of the workspace test of one arc (5 mm chords up to an arc of 500 m).
_ARC_SAMPLES = 100_000
#: A motion stopped by the workspace ends this far inside it [m], so the next one can start.
_WORKSPACE_MARGIN = 1e-6


class GeometricProbe:
    """A probe moving in an :class:`~tactile_opt.environments.Environment` by exact geometry.

    Parameters
    ----------
    env : Environment
        Where the probe moves.
    rng : numpy.random.Generator
        Source of the measurement noise (explicit, for reproducibility).
    noise : float
        Standard deviation of the isotropic Gaussian error of reported contacts [m].
    tip_radius : float
        Radius of the ball tip [m] (0: a point probe).
    retract : float
        Back-off along the travelled path after a contact [m] (> 0). When the approach grazes
        the wall, the back-off doubles (still along the path the tip came by, which is free)
        until the tip is at least ``retract / 4`` from the wall.
    start : (3,) array_like, optional
        Initial tip position; default ``env.start``.

    Examples
    --------
    >>> import numpy as np
    >>> from tactile_opt.environments import junction
    >>> probe = GeometricProbe(junction(), rng=np.random.default_rng(0), noise=0.0)
    >>> r = probe.move_line([1.0, 0.0, 0.0])
    >>> r.status, round(float(r.touch.point[0]), 6), r.touch.label
    ('contact', 0.115, 'main_bore')
    """

    def __init__(
        self,
        env: Environment,
        *,
        rng: np.random.Generator,
        noise: float = 0.001,
        tip_radius: float = 0.0,
        retract: float = 0.002,
        start: ArrayLike | None = None,
    ) -> None:
        if not isinstance(env, Environment):
            raise InvalidInputError(f"env must be an Environment, got {type(env).__name__}")
        self.env = env
        self.rng = as_rng(rng)
        self.noise = as_nonnegative(noise, "noise")
        self.tip_radius = as_nonnegative(tip_radius, "tip_radius")
        self.retract = as_positive(retract, "retract")
        self._free = env.eroded(self.tip_radius)
        self._position = np.array(env.start if start is None else as_vector3(start, "start"))
        self._check_start(self._position)

    # -- state ------------------------------------------------------------------------------
    @property
    def position(self) -> FloatArray:
        """Current tip-centre position, shape (3,) [m] (a copy)."""
        return self._position.copy()

    @property
    def workspace(self) -> Workspace:
        """The arm's workspace."""
        return self.env.workspace

    def reset(self, start: ArrayLike | None = None) -> None:
        """Put the tip back at ``start`` (default the environment's start)."""
        p = np.array(self.env.start if start is None else as_vector3(start, "start"))
        self._check_start(p)
        self._position = p

    def _check_start(self, p: FloatArray) -> None:
        if not self._free.contains(p[None, :])[0]:
            raise OutsideFreeSpaceError(
                f"tip position {p.tolist()} is not in the free space of {self.env.name!r}"
                + (f" (eroded by the tip radius {self.tip_radius} m)" if self.tip_radius else "")
            )
        if not self.workspace.contains(p[None, :])[0]:
            raise OutsideWorkspaceError(
                f"tip position {p.tolist()} is outside the workspace of {self.env.name!r}"
            )

    # -- motions ----------------------------------------------------------------------------
    def _touch(
        self, true_point: FloatArray, approach: FloatArray, normal: FloatArray, label: str | None
    ) -> Touch:
        measured = true_point + self.rng.normal(0.0, self.noise, 3) if self.noise else true_point
        return Touch(measured, true_point, approach, label, normal, self.tip_radius)

    def move_line(self, direction: ArrayLike, *, max_travel: float | None = None) -> ProbeResult:
        """Move straight along ``direction`` until contact, the workspace boundary or
        ``max_travel`` [m] (default: no limit but the workspace)."""
        d = np.asarray(as_unit_vector3(direction, "direction"))
        p0 = self._position
        t_ws = float(self.workspace.exit_distance(p0[None, :], d[None, :])[0])
        t_ws = max(t_ws - _WORKSPACE_MARGIN, 0.0)
        limit = t_ws
        status: ProbeStatus = "workspace"
        if max_travel is not None:
            max_travel = as_positive(max_travel, "max_travel")
            if max_travel < t_ws:
                limit, status = max_travel, "max_travel"
        if limit <= 0.0:  # at the workspace boundary, heading out
            return ProbeResult(status, None, np.vstack([p0, p0]), 0.0, p0)
        hits = self._free.cast_rays(p0[None, :], d[None, :], max_distance=limit)
        if bool(hits.hit[0]):
            t_hit = float(hits.t[0])
            contact = np.asarray(hits.points[0], dtype=float)
            back = self._back_off(lambda b: contact - b * d, t_hit)
            end = contact - back * d
            touch = self._touch(contact, d, np.asarray(hits.normals[0]), hits.labels[0])
            end = self._settle(end, p0)
            self._position = end
            return ProbeResult("contact", touch, np.vstack([p0, contact, end]), t_hit + back, end)
        end = p0 + limit * d
        end = self._settle(end, p0)
        self._position = end
        return ProbeResult(status, None, np.vstack([p0, end]), limit, end)

    def move_to(self, target: ArrayLike) -> ProbeResult:
        """Move straight towards ``target``, stopping early on a contact."""
        tgt = np.asarray(as_vector3(target, "target"))
        delta = tgt - self._position
        dist = float(np.linalg.norm(delta))
        if dist < 1e-12:
            return ProbeResult("max_travel", None, self._position[None, :], 0.0, self._position)
        return self.move_line(delta / dist, max_travel=dist)

    def move_arc(
        self, center: ArrayLike, axis: ArrayLike, *, max_angle: float = 2.0 * math.pi
    ) -> ProbeResult:
        """Rotate the tip right-handedly about the line (``center``, ``axis``) until contact,
        the workspace boundary or ``max_angle`` [rad] (at most one turn).

        Raises
        ------
        DegenerateError
            If the tip lies on the rotation axis (the arc has no radius).
        """
        c = np.asarray(as_vector3(center, "center"))
        a = np.asarray(as_unit_vector3(axis, "axis"))
        max_angle = min(as_positive(max_angle, "max_angle"), 2.0 * math.pi)
        p0 = self._position
        q = p0 - c
        h = float(q @ a)
        radial = q - h * a
        rho = float(np.linalg.norm(radial))
        if rho < 1e-9:
            raise DegenerateError("the tip lies on the arc's rotation axis: the arc has no radius")
        e1 = radial / rho
        e2 = np.cross(a, e1)

        def at(theta: FloatArray) -> FloatArray:
            th = np.atleast_1d(theta)
            return c + h * a + rho * (np.cos(th)[:, None] * e1 + np.sin(th)[:, None] * e2)

        limit, status = self._arc_workspace_limit(at, rho, max_angle)
        if status == "workspace":
            limit = max(limit - _WORKSPACE_MARGIN / rho, 0.0)
        if limit <= 0.0:
            return ProbeResult(status, None, np.vstack([p0, p0]), 0.0, p0)
        hits = self._free.cast_arcs(p0[None, :], c, a, max_angle=limit)
        if bool(hits.hit[0]):
            th_hit = float(hits.angle[0])
            back = self._back_off(lambda b: at(np.array([th_hit - b / rho]))[0], th_hit * rho)
            th_end = th_hit - back / rho
            contact = np.asarray(hits.points[0], dtype=float)
            tangent = -math.sin(th_hit) * e1 + math.cos(th_hit) * e2
            touch = self._touch(contact, tangent, np.asarray(hits.normals[0]), hits.labels[0])
            path = np.vstack([at(self._draw_angles(th_hit)), contact, at(np.array([th_end]))])
            end = at(np.array([th_end]))[0]
            end = self._settle(end, p0)
            self._position = end
            return ProbeResult("contact", touch, path, th_hit * rho + back, end)
        end = at(np.array([limit]))[0]
        end = self._settle(end, p0)
        self._position = end
        return ProbeResult(
            status, None, np.vstack([at(self._draw_angles(limit)), end]), limit * rho, end
        )

    def move_slide(
        self, points: ArrayLike, normals: ArrayLike, *, press: float = 0.005, reach: float = 0.03
    ) -> ProbeResult:
        """Press the tip onto the wall along ``normals[0]`` (within ``reach`` [m]) and slide it
        along the commanded tip-centre path ``points`` (K, 3), pushed ``press`` [m] beyond the
        predicted wall along ``normals`` (K, 3, into the wall) — see
        :mod:`~tactile_opt.probing.sliding`.

        Returns
        -------
        ProbeResult
            ``"slid"`` (the path followed), ``"departed"`` (the wall gave way: ``departure``
            is the commanded point where), ``"contact"`` (a wall across the path, the touch
            measured with noise as any other) or ``"workspace"``; ``held`` is the commanded
            path where the tip was held on the wall. No touch is recorded while sliding.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        nrm = np.asarray(normals, dtype=float).reshape(-1, 3)
        press, reach = as_positive(press, "press"), as_positive(reach, "reach")
        p0 = self._position
        into = nrm[0]
        room = float(self.workspace.exit_distance(p0[None, :], into[None, :])[0])
        limit = min(reach, max(room - _WORKSPACE_MARGIN, 0.0))
        hit = self._free.cast_rays(p0[None, :], into[None, :], max_distance=max(limit, 1e-9))
        if not bool(hit.hit[0]):  # no wall where the slide was to begin
            end = self._settle(p0 + limit * into, p0)
            self._position = end
            status: ProbeStatus = "departed" if limit == reach else "workspace"
            return ProbeResult(
                status, None, np.vstack([p0, end]), limit, end,
                departure=end if status == "departed" else None,
            )
        start = np.asarray(hit.points[0], dtype=float)
        trace = follow_wall(self._free, self.workspace, start, pts, nrm, press=press)
        walk = np.vstack([p0, start, trace.wall])
        held = trace.wall  # the encoders' reading of the wall along the slide
        if self.noise and len(held):
            held = held + self.rng.normal(0.0, self.noise, held.shape)
        if trace.status == "contact":
            d = np.asarray(trace.direction)
            contact = np.asarray(trace.stop)
            last = walk[-1]
            back = self._back_off(lambda b: contact - b * d, float(np.linalg.norm(contact - last)))
            end = self._settle(contact - back * d, last)
            touch = self._touch(contact, d, np.asarray(trace.normal), trace.label)
            walk = np.vstack([walk, contact, end])
            result_status: ProbeStatus = "contact"
        elif trace.status == "departed":
            touch = None
            gave = np.asarray(trace.stop)
            end = self._settle(gave - press * nrm[trace.held], walk[-1])
            walk = np.vstack([walk, gave, end])
            result_status = "departed"
        else:
            touch = None
            k = max(trace.held - 1, 0)
            end = walk[-1] - self.retract * nrm[k]
            end = self._settle(end, p0)
            walk = np.vstack([walk, end])
            result_status = "slid" if trace.status == "slid" else "workspace"
        if not self.workspace.contains(end[None, :])[0]:
            # backed off the wall out of the arm's reach: back along the slide to a place
            # inside it (the start always is)
            inside = walk[self.workspace.contains(walk) & self._free.contains(walk)]
            end = inside[-1] if len(inside) else p0
            walk = np.vstack([walk, end])
        self._position = end
        length = float(np.sum(np.linalg.norm(np.diff(walk, axis=0), axis=1)))
        return ProbeResult(
            result_status, touch, walk, length, end, held=held,
            departure=np.asarray(trace.stop) if trace.status == "departed" else None,
        )

    def _settle(self, end: FloatArray, start: FloatArray) -> FloatArray:
        """The end of a motion, guaranteed strictly inside the free space (an end on the wall,
        which only rounding could produce, falls back to the motion's start)."""
        if self._free.contains(end[None, :])[0]:
            return end
        logger.warning("motion ended outside the free space at %s; back to its start", end)
        return start

    def _back_off(self, point_at, travelled: float) -> float:
        """Distance to back off along the path from a contact: ``retract``, doubled until the
        tip is ``retract / 4`` inside the free space, at most the whole path (its start is
        free)."""
        clearance = 0.25 * self.retract
        back = self.retract
        while back < travelled:
            p = point_at(back)
            if self._free.signed_distance(p[None, :])[0] <= -clearance:
                return back
            back *= 2.0
        return travelled

    @staticmethod
    def _draw_angles(theta: float) -> FloatArray:
        n = max(2, math.ceil(theta / _ARC_DRAW_STEP) + 1)
        return np.linspace(0.0, theta, n)[:-1] if theta > 0 else np.zeros(1)

    def _arc_workspace_limit(self, at, rho: float, max_angle: float) -> tuple[float, ProbeStatus]:
        """First angle at which the arc leaves the workspace (sampled at chords of at most
        5 mm — at most ``_ARC_SAMPLES`` samples, so an arc about a far centre stays cheap —
        then bisected to 1e-12 rad), or ``max_angle``."""
        step = max(min(_ARC_DRAW_STEP, 0.005 / rho), max_angle / _ARC_SAMPLES)
        n = math.ceil(max_angle / step) + 1
        thetas = np.linspace(0.0, max_angle, n)
        inside = self.workspace.contains(at(thetas))
        if inside.all():
            return max_angle, "max_travel"
        k = int(np.argmax(~inside))
        lo, hi = thetas[max(k - 1, 0)], thetas[k]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if self.workspace.contains(at(np.array([mid])))[0]:
                lo = mid
            else:
                hi = mid
        return lo, "workspace"
