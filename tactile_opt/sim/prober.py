"""The MuJoCo arm as a probe: the :class:`~tactile_opt.probing.protocol.Prober` protocol on a
simulated arm with impedance control and encoder-only contact detection.

Each motion is planned (reach and joint limits checked along the path; where it fails the
motion ends with status ``"workspace"``), the wall tiles are moved onto the wall within a
corridor around the path (:func:`~tactile_opt.sim.walls.corridor_tiles`), and the closed loop
runs: encoders → backlash compensation → forward kinematics → impedance torques → MuJoCo steps.
The detector sees only encoder-derived quantities and the commanded torques (a stall confirmed
by the residual of the robot's own dynamics model, see :mod:`tactile_opt.sim.contact`).

Near the shoulder's yaw axis the Jacobian loses the yaw direction: the yaw follows a
joint-space plan with gains that stiffen towards the axis; where the tip passes within a hair
of the axis the plan's yaw flips branch (~π), and the set point waits while the yaw turns at a
limited rate. A yaw jump away from the axis is the yaw's joint limit: the motion ends there
with status ``"workspace"``. Only the wall tiles near the tip collide (the set is renewed as
the tip moves), so a physics step costs what a step of a few tiles does. On a touch the tip
backs off by ``retract`` along the path. MuJoCo's own contacts are recorded only for evaluation
(:attr:`MujocoProber.evaluations`), and give the touch's ground-truth fields. Motion time is
simulated time (:attr:`MujocoProber.elapsed`).
"""

from __future__ import annotations

import bisect
import itertools
import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_positive, as_unit_vector3, as_vector3
from tactile_opt.errors import (
    InvalidInputError,
    OutsideFreeSpaceError,
    OutsideWorkspaceError,
    SimulationError,
)
from tactile_opt.probing.touch import ProbeResult, ProbeStatus, Touch
from tactile_opt.probing.workspace import Workspace
from tactile_opt.sim.arm import GRAVITY, ArmKinematics
from tactile_opt.sim.contact import ContactDetector, EncoderModel, external_tip_force
from tactile_opt.sim.controller import (
    ArcPath,
    ImpedanceGains,
    LinePath,
    SpeedProfile,
)
from tactile_opt.sim.medium import Medium, medium_from_name
from tactile_opt.sim.mjcf import ModelOptions, arm_mjcf, parked_positions
from tactile_opt.sim.walls import corridor_tiles, quaternion_from_matrix

if TYPE_CHECKING:
    from tactile_opt.environments.environment import Environment

__all__ = ["ContactEvaluation", "MujocoProber"]

_log = logging.getLogger(__name__)

#: Joint speeds above this [rad/s or m/s] are treated as a numerical blow-up.
_MAX_JOINT_SPEED = 50.0
#: Step [m] at which a path is checked for reach and joint limits.
_CHECK_STEP = 0.004
#: Margin kept from the joint limits when planning [rad].
_LIMIT_MARGIN = 0.02
#: Elbow bends [rad] that bound the reported workspace: farther from the stretched (0) and
#: folded (π) singularities the tip's radial stiffness and speed stay usable (sin >= 0.34).
_MIN_BEND = 0.35
_MAX_BEND = 2.79
#: Yaw change [rad] between fine plan samples that is a branch flip near the axis (the set
#: point waits for it rather than slowing the whole motion).
_FLIP = 0.3
#: Largest distance of the tip from the yaw axis [m] at which a yaw jump in the plan is a
#: branch flip (the set point waits while the yaw turns), not a joint limit.
_FLIP_RADIUS = 0.003
#: Yaw change [rad] between coarse plan samples above which they are refined.
_FAST_YAW = 0.05
#: A motion stopped by the reach of the arm ends this far inside it [m], so that the tracking
#: error never leaves the tip outside (where every motion would have zero length).
_END_MARGIN = 0.003
#: Largest joint acceleration fed forward [rad/s²].
_MAX_FF_ACC = 100.0
#: Yaw lag [rad] beyond which the set point slows (and stops at twice this lag).
_YAW_LAG = 0.05
#: Extra time a motion may spend waiting for the yaw [s].
_YAW_WAIT_BUDGET = 5.0
#: Slowest clock rate of the set point near the yaw axis (fraction of the cruise speed).
_MIN_RATE = 0.002
#: Tiles within this distance [m] of the tip's reach collide; the set is renewed every
#: ``_ACTIVE_EVERY`` control ticks or when the tip has moved ``_ACTIVE_RADIUS / 2``.
_ACTIVE_RADIUS = 0.01
_ACTIVE_EVERY = 10
#: How far ahead the set point looks for fast yaw turns to slow down for [m].
_LOOKAHEAD = 0.002


@dataclass(frozen=True, eq=False)
class _Plan:
    """A motion planned in joint space: yaw [rad] at arc lengths ``s`` [m] (increasing, from 0),
    the reachable ``length`` [m] and whether it is the whole path."""

    s: FloatArray
    yaw: FloatArray
    length: float
    whole: bool


@dataclass(frozen=True, eq=False)
class ContactEvaluation:
    """Ground truth of one motion's contact, for evaluation only (never seen by a strategy).

    Parameters
    ----------
    detected : bool
        Whether the encoder-only detector declared a touch.
    estimate : (3,) ndarray or None
        Encoder-only tip-centre estimate at detection [m].
    true_center : (3,) ndarray or None
        True tip centre at detection, when MuJoCo has the tip in contact then [m].
    first_center : (3,) ndarray or None
        True tip centre at MuJoCo's first contact of the motion [m] (None: no contact).
    first_contact_time : float
        Simulated time from the motion's start to the first true contact [s] (NaN if none).
    detection_delay : float
        Detection time minus first-contact time [s] (NaN if either is missing).
    error : float
        Encoder-only error ``|estimate - true_center|`` [m] (NaN if either is missing).
    slide : float
        How far the tip moved on the wall between first contact and detection,
        ``|true_center - first_center|`` [m].
    wall_distance : float
        Distance of the estimate from the tip-centre surface of the geometric wall
        (the environment eroded by the tip radius) [m]: what a map fitted to the touches sees.
    """

    detected: bool
    estimate: FloatArray | None
    true_center: FloatArray | None
    first_center: FloatArray | None
    first_contact_time: float
    detection_delay: float
    error: float
    slide: float
    wall_distance: float


class MujocoProber:
    """A probe driven by the simulated arm (see the module docstring).

    Parameters
    ----------
    env : Environment
        The walls to touch and the arm's workspace (base pose, links, stroke).
    rng : numpy.random.Generator
        Source of the encoder noise.
    tip_radius : float
        Radius of the ball tip [m]; touches report the tip *centre*.
    speed, accel : float
        Cruise speed [m/s] and acceleration [m/s²] of the set point.
    gains : ImpedanceGains, optional
    encoder : EncoderModel, optional
    detector : ContactDetector, optional
    options : ModelOptions, optional
        Physics options (``tip_radius`` is taken from the argument above).
    control_period : float
        Controller period [s], a multiple of the physics step.
    retract : float
        Back-off after a touch [m].
    corridor : float
        Wall tiles are placed within ``tip_radius + corridor`` of the path [m].
    reach_offset : float
        The 4-DOF arm keeps its shoulder this far behind the set point along the stroke [m].
    settle : float
        Time the set point rests at the end of a motion before it is declared contact-free [s].
    start : (3,) array_like, optional
        Initial tip position; default ``env.start``.
    limits : (n, 2) array_like, optional
        Joint limits of the arm (see :class:`~tactile_opt.sim.arm.ArmKinematics`).
    max_yaw_rate : float
        Fastest planned yaw rate [rad/s]: where a motion passes near the yaw axis the set point
        slows so that the yaw, which follows a joint-space plan, keeps up.
    medium : str or Medium, optional
        The fluid around the arm: a preset name of :data:`~tactile_opt.sim.medium.MEDIA`
        (``"vacuum"``, ``"air"``, ``"water"``, ``"sucrose"``) or a :class:`Medium`; default
        ``options.medium`` (vacuum). Drag is MuJoCo's ellipsoid fluid model; buoyancy, which
        MuJoCo lacks, is applied to the links (see :mod:`tactile_opt.sim.medium`).
    compensate_buoyancy : bool
        Whether the gravity compensation subtracts the displaced fluid's weight (the fluid's
        density is known). ``False`` only to measure what ignoring it costs.
    """

    def __init__(
        self,
        env: Environment,
        *,
        rng: np.random.Generator,
        tip_radius: float = 0.005,
        speed: float = 0.03,
        accel: float = 0.3,
        gains: ImpedanceGains | None = None,
        encoder: EncoderModel | None = None,
        detector: ContactDetector | None = None,
        options: ModelOptions | None = None,
        control_period: float = 0.004,
        retract: float = 0.002,
        corridor: float = 0.01,
        reach_offset: float = 0.2,
        settle: float = 0.05,
        start: ArrayLike | None = None,
        limits: ArrayLike | None = None,
        max_yaw_rate: float = 2.0,
        medium: str | Medium | None = None,
        compensate_buoyancy: bool = True,
    ) -> None:
        import dataclasses

        import mujoco

        from tactile_opt.environments.environment import Environment

        if not isinstance(env, Environment):
            raise InvalidInputError(f"env must be an Environment, got {type(env).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(
                f"rng must be a numpy.random.Generator, got {type(rng).__name__}"
            )
        self.env = env
        self.rng = rng
        self.tip_radius = as_positive(tip_radius, "tip_radius")
        self.speed = as_positive(speed, "speed")
        self.accel = as_positive(accel, "accel")
        self.gains = gains or ImpedanceGains()
        self.encoder = encoder or EncoderModel()
        self.detector = detector or ContactDetector()
        opt = options or ModelOptions()
        if not isinstance(opt, ModelOptions):
            raise InvalidInputError(f"options must be ModelOptions, got {type(opt).__name__}")
        opt = dataclasses.replace(
            opt,
            tip_radius=self.tip_radius,
            medium=opt.medium if medium is None else medium_from_name(medium),
        )
        if not isinstance(compensate_buoyancy, bool):
            raise InvalidInputError(
                f"compensate_buoyancy must be a bool, got {compensate_buoyancy!r}"
            )
        self.options = opt
        self.retract = as_positive(retract, "retract")
        self.corridor = as_positive(corridor, "corridor")
        self.reach_offset = float(reach_offset)
        self.settle = as_positive(settle, "settle")
        self.max_yaw_rate = as_positive(max_yaw_rate, "max_yaw_rate")
        ratio = as_positive(control_period, "control_period") / opt.timestep
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise InvalidInputError(
                f"control_period {control_period} s must be a multiple of the timestep "
                f"{opt.timestep} s"
            )
        self._substeps = round(ratio)
        self.control_period = self._substeps * opt.timestep
        self.arm = ArmKinematics.from_workspace(
            env.workspace, limits=None if limits is None else np.asarray(limits, dtype=float)
        )
        self._free = env.eroded(self.tip_radius)
        self._workspace = self._arm_workspace()
        self._mj = mujoco
        self.model = mujoco.MjModel.from_xml_string(arm_mjcf(self.arm, opt))
        self.data = mujoco.MjData(self.model)
        # the robot's own dynamics model (no walls), evaluated at the encoder state by the
        # detector's residual test: never the simulated world's state
        self._dyn_model = mujoco.MjModel.from_xml_string(
            arm_mjcf(self.arm, dataclasses.replace(opt, n_tiles=1))
        )
        self._dyn_model.geom_conaffinity[:] = 0
        self._dyn_data = mujoco.MjData(self._dyn_model)
        m = self.model
        self._tile_ids = np.array([m.geom(f"tile{i}").id for i in range(opt.n_tiles)])
        self._tip_geom = m.geom("tip").id
        self._tip_site = m.site("tip").id
        self._parked = parked_positions(opt.n_tiles)
        m.geom_sameframe[self._tile_ids] = 0  # poses are set at run time
        self._tile_labels: tuple[str, ...] = ()
        self._tile_normals = np.zeros((0, 3))
        self._tile_centers = np.zeros((0, 3))
        self._body_ids = [m.body(b).id for b in ("upper", "fore", "tip")]
        self._buoyancy = self._displaced_masses()
        self._buoy_arm = None
        self._buoy_stroke = 0.0
        if compensate_buoyancy and opt.medium.density > 0.0:
            v1, v2, vt = self._buoyancy
            self._buoy_arm = dataclasses.replace(
                self.arm, link_masses=(v1, v2), tip_mass=vt, carriage_mass=1.0
            )
            # the stroke's share without the placeholder carriage mass
            self._buoy_stroke = -float(sum(self._buoyancy)) * float(
                np.asarray(GRAVITY) @ self.arm.stroke_axis
            )
        self.compensate_buoyancy = compensate_buoyancy
        self._check_gains()
        self.elapsed = 0.0  # simulated motion time [s]
        self.evaluations: list[ContactEvaluation] = []
        self._lost_plan = False
        self._tau = np.zeros(self.arm.n_joints)
        self.reset(start)

    # -- set-up ------------------------------------------------------------------------------
    @property
    def medium(self) -> Medium:
        """The fluid around the arm."""
        return self.options.medium

    def _displaced_masses(self) -> tuple[float, float, float]:
        """Masses of fluid displaced by the upper arm, the forearm (tube and stylus) and the
        tip ball [kg]: the weight each link loses, applied at its centre (the link midpoint,
        the tip centre), where the point-mass model puts its mass."""
        opt, rho = self.options, self.options.medium.density
        l1, l2 = self.arm.link_lengths
        stylus = min(opt.stylus_length, 0.5 * l2)
        r, rs, rt = opt.link_radius, 0.3 * opt.tip_radius, opt.tip_radius
        v1 = math.pi * r * r * l1
        v2 = math.pi * r * r * (l2 - stylus) + math.pi * rs * rs * (stylus - rt)
        vt = 4.0 / 3.0 * math.pi * rt**3
        return (rho * v1, rho * v2, rho * vt)

    def _apply_buoyancy(self) -> None:
        g = np.asarray(GRAVITY)
        for body, mass in zip(self._body_ids, self._buoyancy, strict=True):
            self.data.xfrc_applied[body, :3] = -mass * g

    def _gravity(self, q: FloatArray) -> FloatArray:
        """The controller's gravity torque at ``q``: the arm's weight less the displaced
        fluid's (when compensated), (n,) [N·m, N]."""
        g = self.arm.gravity_torque(q)
        if self._buoy_arm is not None:
            b = self._buoy_arm.state(q)[2]
            if self.arm.prismatic:
                b[0] = self._buoy_stroke
            g = g - b
        return g

    def _check_gains(self) -> None:
        """Reject gains that the explicit control loop cannot hold stable.

        A discrete PD on an inertia ``m`` sampled every ``T`` is stable only for
        ``K T² / m < 1`` (well inside the ``< 4`` limit of the undamped case) and
        ``D T / m < 1``; ``m`` is the smallest tip inertia over a few poses.
        """
        mj, m = self._mj, self.model
        d = mj.MjData(m)
        t = self.control_period
        m_eff = np.inf
        for q2, q3 in ((0.3, 0.5), (1.2, 1.0), (0.6, 2.0)):
            q = np.zeros(self.arm.n_joints)
            q[-2:] = (q2, q3)
            d.qpos[:] = q
            mj.mj_forward(m, d)
            full = np.zeros((m.nv, m.nv))
            mj.mj_fullM(m, d, full)
            j = self.arm.jacobian(q)
            lam = np.linalg.inv(j @ np.linalg.solve(full, j.T))  # tip inertia
            m_eff = min(m_eff, float(np.linalg.eigvalsh(lam)[0]))
        k, c = self.gains.stiffness, self.gains.damping
        if k * t * t / m_eff >= 1.0 or c * t / m_eff >= 1.0:
            raise InvalidInputError(
                f"unstable gains: stiffness {k} N/m and damping {c} N·s/m at a "
                f"{t * 1e3:g} ms control period need K·T²/m < 1 and D·T/m < 1 for the tip "
                f"inertia m = {m_eff:.3g} kg (got {k * t * t / m_eff:.3g} and {c * t / m_eff:.3g})"
            )

    def _stroke_for(self, x: FloatArray) -> float:
        if not self.arm.prismatic:
            return 0.0
        axial = float((x - self.arm.shoulder) @ self.arm.stroke_axis)
        return min(max(axial - self.reach_offset, 0.0), self.arm.stroke)

    def _ik(self, x: FloatArray, q_ref: FloatArray | None) -> FloatArray:
        return self.arm.inverse(x, s=self._stroke_for(x), q_ref=q_ref, margin=_LIMIT_MARGIN)

    def reset(self, start: ArrayLike | None = None) -> None:
        """Put the arm at rest with the tip at ``start`` (default the environment's start)."""
        p = np.array(self.env.start if start is None else as_vector3(start, "start"))
        if not self._free.contains(p[None, :])[0]:
            raise OutsideFreeSpaceError(
                f"tip position {p.tolist()} is not in the free space of {self.env.name!r} "
                f"(eroded by the tip radius {self.tip_radius} m)"
            )
        if not self.workspace.contains(p[None, :])[0]:
            raise OutsideWorkspaceError(
                f"tip position {p.tolist()} is outside the workspace of {self.env.name!r}"
            )
        q = self._ik(p, None)
        d = self.data
        self._mj.mj_resetData(self.model, d)
        d.qpos[:] = q
        self._mj.mj_forward(self.model, d)
        self._apply_buoyancy()
        self._park_tiles()
        self._tau = self._gravity(q)
        self._q_hat = self._read_encoders()
        self._qd_hat = np.zeros(self.arm.n_joints)

    # -- state -------------------------------------------------------------------------------
    @property
    def workspace(self) -> Workspace:
        """The arm's workspace: the environment's shell thinned to elbow bends in
        ``[_MIN_BEND, _MAX_BEND]`` (and the elbow's limits less the planning margin), where the
        Cartesian controller can move the tip radially; nearer the folded or stretched
        singularity the tip stalls in free space and the detector would declare a touch."""
        return self._workspace

    def _arm_workspace(self) -> Workspace:
        import dataclasses

        ws = self.env.workspace
        l1, l2 = self.arm.link_lengths
        lo, hi = self.arm.limits[-1]
        fold = min(max(abs(lo), abs(hi)) - _LIMIT_MARGIN, _MAX_BEND)

        def reach(bend: float) -> float:
            return math.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * math.cos(bend))

        return dataclasses.replace(
            ws,
            min_reach=max(reach(fold), ws.inner_radius),
            max_reach=min(reach(_MIN_BEND), ws.outer_radius),
        )

    @property
    def position(self) -> FloatArray:
        """Tip-centre position as the robot knows it: forward kinematics of the compensated
        encoder angles, shape (3,) [m]."""
        return self.arm.forward(self._q_hat)

    @property
    def true_position(self) -> FloatArray:
        """The simulator's tip-centre position (ground truth), shape (3,) [m]."""
        return self.data.site_xpos[self._tip_site].copy()

    def _read_encoders(self) -> FloatArray:
        d = self.data
        q = d.qpos.copy()
        transmitted = self._tau - self.options.armature * d.qacc
        reading = self.encoder.measure(
            q, transmitted, prismatic=self.arm.prismatic, rng=self.rng
        )
        return self.encoder.compensate(reading, self._tau, prismatic=self.arm.prismatic)

    def _encoder_constants(self) -> tuple[FloatArray, FloatArray, FloatArray, float, float]:
        enc, n = self.encoder, self.arm.n_joints
        steps = np.full(n, enc.resolution)
        mask = np.ones(n)
        if self.arm.prismatic:
            steps[0] = enc.linear_resolution
            mask[0] = 0.0
        return (steps, 0.5 * enc.backlash * mask, 0.5 * enc.backlash_estimate * mask,  # type: ignore[operator]
                1.0 / enc.torque_scale, self.options.armature)  # fmt: skip

    def _fast_encoders(
        self, tau: FloatArray, consts: tuple[FloatArray, FloatArray, FloatArray, float, float]
    ) -> FloatArray:
        """:meth:`_read_encoders` without noise (the same arithmetic as
        :meth:`EncoderModel.measure` and :meth:`EncoderModel.compensate`)."""
        steps, play, comp, inv_scale, armature = consts
        d = self.data
        transmitted = tau - armature * d.qacc
        counts = np.round((d.qpos - play * np.tanh(transmitted * inv_scale)) / steps)
        return counts * steps + comp * np.tanh(tau * inv_scale)

    # -- tiles -------------------------------------------------------------------------------
    def _park_tiles(self) -> None:
        self.model.geom_pos[self._tile_ids] = self._parked
        self.model.geom_quat[self._tile_ids] = (0.0, 1.0, 0.0, 0.0)
        self.model.geom_conaffinity[self._tile_ids] = 0  # parked tiles leave the broad phase
        self._tile_labels = ()
        self._tile_normals = np.zeros((0, 3))
        self._tile_centers = np.zeros((0, 3))

    def _activate_tiles(self, x: FloatArray) -> None:
        """Let only the placed tiles within ``_ACTIVE_RADIUS`` (plus the tip and a tile's
        reach) of the true tip position ``x`` collide: the others stay placed but leave the
        broad phase, so a step costs what a step of a few tiles does (physics culling by the
        simulator, not information for the robot)."""
        n = len(self._tile_labels)
        if n == 0:
            return
        h, th = self.options.tile_half_size, self.options.tile_half_thickness
        reach = self.tip_radius + math.sqrt(2.0 * h * h + th * th) + _ACTIVE_RADIUS
        dist2 = np.einsum("ij,ij->i", self._tile_centers - x, self._tile_centers - x)
        self.model.geom_conaffinity[self._tile_ids[:n]] = dist2 <= reach * reach

    def _place_tiles(self, path_points: FloatArray, focus: FloatArray) -> int:
        walls = tuple(s.label for s in self.env.walls)
        tiles = corridor_tiles(
            self.env.solid,
            walls,
            path_points,
            reach=self.tip_radius + self.corridor,
            spacing=self.options.tile_half_size,
            half_thickness=self.options.tile_half_thickness,
        )
        n = len(tiles)
        order = np.arange(n)
        pool = self.options.n_tiles
        if n > pool:
            _log.warning("corridor needs %d tiles, pool has %d: keeping the nearest", n, pool)
            order = np.argsort(np.linalg.norm(tiles.wall_points - focus, axis=1))[:pool]
        self._park_tiles()
        ids = self._tile_ids[: order.size]
        self.model.geom_pos[ids] = tiles.centers[order]
        self.model.geom_quat[ids] = quaternion_from_matrix(tiles.rotations[order])
        self.model.geom_conaffinity[ids] = 1
        self._tile_labels = tuple(tiles.labels[i] for i in order)
        self._tile_normals = tiles.normals[order]
        self._tile_centers = np.asarray(tiles.centers[order])
        return int(order.size)

    # -- planning ------------------------------------------------------------------------------
    def _plan(self, path: LinePath | ArcPath, *, in_workspace: bool = True) -> _Plan:
        """Joint-space plan of ``path``: the longest prefix reachable within the workspace and
        the joint limits without an elbow flip, and the yaw along it.

        The path is sampled every ``_CHECK_STEP``; where the yaw turns fast (the tip passes
        near the yaw axis) the samples are refined tenfold, so the yaw rate is resolved.
        """
        q = self._q_hat.copy()
        yaw_i = 1 if self.arm.prismatic else 0
        n = max(1, math.ceil(path.length / _CHECK_STEP))
        s_list, yaw_list = [0.0], [float(q[yaw_i])]
        whole = True
        coarse = np.linspace(0.0, path.length, n + 1)
        for a, b in itertools.pairwise(coarse):
            q_b = self._plan_point(path, float(b), q, flips=False, in_workspace=in_workspace)
            if q_b is not None and abs(q_b[yaw_i] - q[yaw_i]) > _FAST_YAW:
                fine = np.linspace(a, b, 11)[1:]
            else:
                fine = (b,)
            for s in fine:
                if len(fine) == 1:
                    q_new = q_b
                else:
                    q_new = self._plan_point(path, float(s), q, in_workspace=in_workspace)
                if q_new is None:
                    whole = False
                    break
                q = q_new
                s_list.append(float(s))
                yaw_list.append(float(q[yaw_i]))
            if not whole:
                break
        return _Plan(np.array(s_list), np.array(yaw_list), s_list[-1] if not whole else path.length,
                     whole)  # fmt: skip

    def _plan_point(
        self,
        path: LinePath | ArcPath,
        s: float,
        q: FloatArray,
        *,
        flips: bool = True,
        in_workspace: bool = True,
    ) -> FloatArray | None:
        x = path.point(s)
        if in_workspace and not self.workspace.contains(x[None, :])[0]:
            return None
        try:
            q_new = self._ik(x, q)
        except OutsideWorkspaceError:
            return None
        if np.max(np.abs(q_new - q)[-2:]) > 0.5:  # an elbow flip: not a continuous motion
            return None
        yaw_i = 1 if self.arm.prismatic else 0
        if flips and abs(float(q_new[yaw_i] - q[yaw_i])) > _FLIP:
            # a yaw jump is a branch flip only at the axis (the tip barely moves while the yaw
            # turns); farther out it is the yaw's joint limit (the continuous solution left
            # the range and the nearest one is a turn away): the reach of the arm
            sh = self.arm.shoulder_at(float(q_new[0]) if self.arm.prismatic else 0.0)
            rho = float(np.linalg.norm(np.cross(x - sh, self.arm.yaw_axis)))
            if rho > _FLIP_RADIUS:
                return None
        return q_new

    def _segment_rates(self, plan: _Plan) -> list[float]:
        """Clock rate of each plan segment (1: the cruise speed): lowered so the planned yaw
        turns at most ``max_yaw_rate``, looking ``_LOOKAHEAD`` ahead so the set point slows
        before it reaches a fast turn."""
        ds = np.diff(plan.s)
        if ds.size == 0:
            return [1.0]
        dyaw = np.abs(np.diff(plan.yaw))
        slope = dyaw / np.maximum(ds, 1e-12)
        rate = np.clip(self.max_yaw_rate / np.maximum(slope * self.speed, 1e-12), _MIN_RATE, 1.0)
        # a branch flip (the tip passes within a hair of the axis) is not slowed for: the set
        # point stops and waits while the yaw turns (the stiff near-axis yaw gains)
        rate[dyaw > _FLIP] = 1.0
        out = rate.copy()
        for i in range(rate.size):
            j = int(np.searchsorted(plan.s, plan.s[i] + _LOOKAHEAD, side="right"))
            out[i] = rate[i : max(j, i + 1)].min()
        return out.tolist()

    # -- the closed loop -----------------------------------------------------------------------
    def _run(
        self, path: LinePath | ArcPath, plan: _Plan, *, detect: bool
    ) -> tuple[bool, list[FloatArray], ContactEvaluation | None, Any]:
        mj, m, d = self._mj, self.model, self.data
        arm, gains, det, _enc = self.arm, self.gains, self.detector, self.encoder
        prof = SpeedProfile(path.length, self.speed, self.accel)
        seg_rate = self._segment_rates(plan)
        plan_s = plan.s.tolist()
        plan_yaw = plan.yaw.tolist()
        plan_slope = (np.diff(plan.yaw) / np.maximum(np.diff(plan.s), 1e-12)).tolist() or [0.0]
        n_seg = len(plan_slope)
        dt = self.control_period
        total = prof.duration + self.settle
        # the time budget: the profile, the planned slow-downs near the yaw axis and the
        # waits for branch flips (each at the planned yaw rate), twice over, plus a margin
        rates = np.asarray(seg_rate)
        ds = np.diff(plan.s)
        slow = float(np.sum(ds * (1.0 / rates - 1.0))) / self.speed if ds.size else 0.0
        turn = float(np.sum(np.abs(np.diff(plan.yaw)))) / self.max_yaw_rate
        max_ticks = math.ceil((2.0 * (total + slow + turn) + _YAW_WAIT_BUDGET) / dt)
        hold_ticks = max(1, math.ceil(det.hold / dt))
        alpha = min(1.0, dt / 0.008)  # velocity filter, 8 ms time constant
        prismatic = arm.prismatic
        off = 1 if prismatic else 0
        trace = [self.position]
        first_contact_t, first_center, true_center = math.nan, None, None
        label, normal = None, None
        streak = 0
        estimate = None
        detected_t = math.nan
        t = 0.0
        t_plan = 0.0  # the set point's clock: it waits while the yaw lags its plan
        rate, lag_rate = seg_rate[0], 1.0
        rate_alpha = min(1.0, dt / 0.02)  # the clock rate changes with a 20 ms time constant
        ticks = 0
        gear = self.options.gear
        kx, dx = gains.stiffness, gains.damping
        kp, dp = gains.posture_stiffness, gains.posture_damping
        k_axis, d_axis = gains.axis_yaw_stiffness, gains.axis_yaw_damping
        axis_r = max(gains.axis_radius, 1e-9)
        friction = self.options.joint_damping
        armature = self.options.armature
        stroke_axis = arm.stroke_axis
        v_prev = 0.0
        yaw_i = off
        tip_geom, tile_ids, n_tiles = self._tip_geom, self._tile_ids, len(self._tile_labels)
        dm, dd = self._dyn_model, self._dyn_data
        use_residual = det.external_force > 0.0
        tau_max = np.array([self.options.max_torque * (20.0 if prismatic and k == 0 else 1.0)
                            for k in range(arm.n_joints)])  # fmt: skip
        pushes: list[float] = []
        # the encoder chain of _read_encoders, with its constants hoisted out of the loop
        # (the noisy model keeps the general path: it draws from the generator)
        read_encoders = self._read_encoders
        slow_encoders = bool(_enc.noise_counts)
        enc_consts = self._encoder_constants()
        tip_xpos = d.site_xpos[self._tip_site]  # a view: always the current true tip
        x_act, tick_act = [math.inf] * 3, -_ACTIVE_EVERY
        act_move2 = (0.5 * _ACTIVE_RADIUS) ** 2
        yaw_cmd = float(self._q_hat[yaw_i])
        flip_step = 2.0 * self.max_yaw_rate * dt
        ramping = False
        tau_prev = np.clip(self._tau, -tau_max, tau_max)
        tau_lp = tau_prev - self._gravity(self._q_hat)
        buoy_arm, buoy_stroke = self._buoy_arm, self._buoy_stroke
        while t_plan < total:
            if ticks >= max_ticks:
                _log.warning("the yaw did not follow its plan: motion ended after %.2f s", t)
                self._lost_plan = True
                break
            ticks += 1
            q_hat, qd_hat = self._q_hat, self._qd_hat
            x, jac, grav = arm.state(q_hat)
            if buoy_arm is not None:  # the displaced fluid's weight, known to the robot
                b = buoy_arm.state(q_hat)[2]
                if prismatic:
                    b[0] = buoy_stroke
                grav = grav - b
            xdot = jac @ qd_hat
            s, v = prof.at(t_plan)
            v *= rate
            x_d = path.point(s)
            tangent = path.tangent(s)
            f = kx * (x_d - x) + dx * (v * tangent - xdot)
            tau = jac.T @ f + grav
            # the rotors' inertia (armature) is fed forward in the ramps: near the stretched or
            # folded arm, accelerating the tip needs fast pitch and elbow, and the lag would
            # show as a commanded force
            acc = rate * (v - v_prev) / dt if ticks > 1 else 0.0
            v_prev = v
            if acc != 0.0:
                a_d = acc * tangent
                if prismatic:
                    a_d = a_d - float(a_d @ stroke_axis) * stroke_axis
                try:
                    qdd = np.linalg.solve(jac[:, off:], a_d)
                except np.linalg.LinAlgError:
                    qdd = np.zeros(3)
                tau[off + 1 :] += armature * np.clip(qdd[1:], -_MAX_FF_ACC, _MAX_FF_ACC)
            # the yaw follows the joint-space plan (J loses the yaw direction near the yaw axis,
            # where the Cartesian spring alone would lag and push sideways): a spring to the
            # planned yaw, damping about its planned rate
            i = min(max(bisect.bisect_right(plan_s, s) - 1, 0), n_seg - 1)
            yaw_d = plan_yaw[i] + plan_slope[i] * (s - plan_s[i])
            yaw_e = yaw_d - q_hat[yaw_i]
            # near the yaw axis the yaw is held stiffly in joint space (see ImpedanceGains)
            jy = jac[:, yaw_i]
            near = 1.0 - math.sqrt(float(jy @ jy)) / axis_r
            if near > 0.0:
                kp_i, dp_i = kp + k_axis * near, dp + d_axis * near
            else:
                kp_i, dp_i = kp, dp
            # the spring pulls towards a rate-limited copy of the planned yaw, so a branch flip
            # is a turn at 2 × max_yaw_rate, not a step (the set point waits meanwhile)
            step = yaw_d - yaw_cmd
            ramping = abs(step) > flip_step
            yaw_cmd = yaw_cmd + max(-flip_step, min(flip_step, step))
            tau[yaw_i] += kp_i * (yaw_cmd - q_hat[yaw_i]) + dp_i * plan_slope[i] * v
            # where the yaw lags (a fast turn near the axis) the set point slows, down to a
            # stop, and waits for it; detection is off meanwhile (the tip is near the axis)
            lag_rate = min(1.0, max(0.0, 1.0 - (abs(yaw_e) - _YAW_LAG) / _YAW_LAG))
            target = min(seg_rate[i], lag_rate)
            rate += (target - rate) * rate_alpha
            t_plan += rate * dt
            # damping on the yaw only (pitch and elbow are damped by D_x through J); the
            # gears' viscous friction is compensated (mapped through J⁻ᵀ, a joint drag becomes a
            # large tip force near the stretched or folded arm, which the detector would see)
            tau[yaw_i] -= dp_i * qd_hat[yaw_i]
            tau[off:] += friction * qd_hat[off:]
            if prismatic:
                tau[0] = (
                    gains.stroke_stiffness * (self._stroke_for(x_d) - q_hat[0])
                    - gains.stroke_damping * qd_hat[0]
                    + grav[0]
                )
            self._tau = tau
            d.ctrl[:] = tau / gear
            # applied minus gravity torque, low-passed like the velocity estimate
            tau_app = np.minimum(np.maximum(tau, -tau_max), tau_max)
            tau_lp += alpha * (0.5 * (tau_app + tau_prev) - grav - tau_lp)
            tau_prev = tau_app
            if n_tiles:
                xt = tip_xpos.tolist()
                moved = (xt[0] - x_act[0]) ** 2 + (xt[1] - x_act[1]) ** 2 + (xt[2] - x_act[2]) ** 2
                if ticks - tick_act >= _ACTIVE_EVERY or moved > act_move2:
                    self._activate_tiles(tip_xpos)
                    x_act, tick_act = xt, ticks
            mj.mj_step(m, d, nstep=self._substeps)
            t += dt
            qv = d.qvel.tolist()
            if not (max(map(abs, qv)) < _MAX_JOINT_SPEED and math.isfinite(sum(d.qpos.tolist()))):
                raise SimulationError(
                    f"simulation unstable at t = {self.elapsed + t:.3f} s (joint speeds "
                    f"{qv}); lower the gains or the timestep"
                )
            q_new = read_encoders() if slow_encoders else self._fast_encoders(tau, enc_consts)
            self._qd_hat = (1 - alpha) * qd_hat + alpha * (q_new - q_hat) / dt
            self._q_hat = q_new
            # ground truth, evaluation only: never used by the controller or the detector
            in_contact = False
            for c in d.contact[: d.ncon] if d.ncon else ():
                g0, g1 = int(c.geom[0]), int(c.geom[1])
                if tip_geom in (g0, g1) and c.dist < 0.0:
                    k = int(np.searchsorted(tile_ids, g1 if g0 == tip_geom else g0))
                    if k < n_tiles:
                        label, normal = self._tile_labels[k], self._tile_normals[k]
                    in_contact = True
                    break
            if in_contact and first_center is None:
                first_center = self.true_position
                first_contact_t = t
            if len(trace) < 1 + int(t / 0.02):
                trace.append(self.position)
            if not detect or lag_rate < 1.0 or ramping:
                streak = 0
                continue
            xdot_new = jac @ self._qd_hat
            f_along = float(tangent @ f)
            f_across = math.sqrt(max(float(f @ f) - f_along * f_along, 0.0))
            if det.stalled(f_along, f_across, float(tangent @ xdot_new), v):
                streak += 1
                if use_residual:
                    # the residual of the robot's model at the encoder state: the external
                    # force that the wall (and nothing in free space) exerts on the tip
                    # M q̈ + c + g − τ with q̈ the derivative of the filtered velocity: the
                    # torque side is filtered alike (tau_lp), so fast yaw turns cancel out
                    dd.qpos[:] = q_new
                    dd.qvel[:] = self._qd_hat
                    dd.qacc[:] = (self._qd_hat - qd_hat) / dt
                    mj.mj_inverse(dm, dd)
                    _, _, g_new = arm.state(q_new)
                    tau_ext = dd.qfrc_inverse - g_new - tau_lp
                    if near > 0.0:
                        # near the yaw axis a tip force has almost no lever on the yaw, while
                        # the yaw's fast turns leave model error there: its residual is
                        # faded out like the stiff yaw gains are faded in
                        tau_ext[yaw_i] *= 1.0 - near
                    f_ext = external_tip_force(jac, tau_ext)
                    # the wall balances the commanded force: its push is the external
                    # force against the commanded one
                    pushes.append(-float(f @ f_ext) / max(math.sqrt(float(f @ f)), 1e-12))
            else:
                streak = 0
                pushes.clear()
            if streak >= hold_ticks and (
                not use_residual
                or min(pushes[-hold_ticks:]) > det.external_force
            ):
                estimate = self.position
                true_center = self.true_position
                detected_t = t
                break
        self.elapsed += t
        trace.append(self.position)
        detected = estimate is not None
        evaluation = None
        if detect:
            err = (
                float(np.linalg.norm(estimate - true_center))
                if detected and true_center is not None
                else math.nan
            )
            slide = (
                float(np.linalg.norm(true_center - first_center))
                if true_center is not None and first_center is not None
                else math.nan
            )
            wall = (
                abs(float(self._free.signed_distance(estimate[None, :])[0]))
                if detected
                else math.nan
            )
            evaluation = ContactEvaluation(
                detected, estimate, true_center, first_center, first_contact_t,
                detected_t - first_contact_t, err, slide, wall,
            )  # fmt: skip
        return detected, trace, evaluation, (label, normal, true_center, estimate)

    def _motion(self, path: LinePath | ArcPath, plan: _Plan, status: ProbeStatus) -> ProbeResult:
        if path.length <= 0.0:
            p = self.position
            trace = [p, p]
            self._recover(trace)  # a tip left outside the workspace: nothing else can move
            pts = np.vstack(trace)
            length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
            return ProbeResult(status, None, pts, length, self.position)
        focus = self._focus(path)
        self._place_tiles(path.polyline(0.004), focus)
        self._lost_plan = False
        detected, trace, evaluation, truth = self._run(path, plan, detect=True)
        if self._lost_plan and not detected:
            status = "workspace"  # the arm could not follow the path: its reach, in effect
        assert evaluation is not None
        self.evaluations.append(evaluation)
        touch = None
        if detected:
            label, normal, true_center, estimate = truth
            tangent = path.tangent(0.0) if isinstance(path, LinePath) else None
            approach = tangent if tangent is not None else self._arc_tangent_at(path, estimate)
            if normal is None:  # a false detection: MuJoCo had no contact in this motion
                _log.warning("touch detected without a true contact at %s", estimate.tolist())
                normal = approach
            touch = Touch(estimate, true_center, approach, label, normal, self.tip_radius)
            back = LinePath(self.position, -approach, self.retract)
            _, trace_back, _, _ = self._run(back, self._plan(back), detect=False)
            trace += trace_back[1:]
            status = "contact"
        self._recover(trace)
        pts = np.vstack(trace)
        length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
        self._park_tiles()
        return ProbeResult(status, touch, pts, length, self.position)

    def _recover(self, trace: list[FloatArray]) -> None:
        """Bring the tip back inside the workspace if a motion left it just outside (the
        tracking error of a nearly stretched or folded arm can exceed the end margin): a short
        detection-free move towards (beyond the reach) or away from (too near the shoulder)
        the stroke segment, appended to ``trace``. Without it every later path would start
        outside the workspace and have zero length (measured: runs ended "stuck")."""
        p = self.position
        ws = self.workspace
        if ws.contains(p[None, :])[0]:
            return
        a = ws.stroke_axis
        t = min(max(float((p - ws.shoulder) @ a), 0.0), ws.stroke) if ws.stroke > 0 else 0.0
        v = p - (ws.shoulder + t * a)
        r = float(np.linalg.norm(v))
        if r < 1e-9:
            _log.warning("tip at %s is on the stroke axis: cannot recover", p.tolist())
            return
        if r > ws.outer_radius:  # beyond the reach: towards the segment
            path = LinePath(p, -v / r, r - ws.outer_radius + _END_MARGIN)
        else:  # nearer both shoulder ends than the inner radius: away from the segment
            far = max(float(np.linalg.norm(p - ws.shoulder)),
                      float(np.linalg.norm(p - ws.shoulder_end)))  # fmt: skip
            path = LinePath(p, v / r, max(ws.inner_radius - far, 0.0) + _END_MARGIN)
        plan = self._plan(path, in_workspace=False)
        if not plan.whole:
            _log.warning("cannot bring the tip at %s back inside the reach", p.tolist())
            return
        _, trace_back, _, _ = self._run(path, plan, detect=False)
        trace += trace_back[1:]

    def _focus(self, path: LinePath | ArcPath) -> FloatArray:
        """Where the wall is expected along the path (for tile priority when the pool is
        short): the geometric first contact, else the path's end."""
        if isinstance(path, LinePath):
            hits = self._free.cast_rays(path.start[None, :], path.direction[None, :],
                                        max_distance=path.length + 0.01)  # fmt: skip
        else:
            hits = self._free.cast_arcs(path.start[None, :], path.center, path.axis,
                                        max_angle=min(path.angle + 0.1, 2 * math.pi))  # fmt: skip
        if bool(hits.hit[0]):
            return np.asarray(hits.points[0])
        return path.point(path.length)

    @staticmethod
    def _arc_tangent_at(path: ArcPath, x: FloatArray) -> FloatArray:
        q = x - path._foot  # type: ignore[attr-defined]
        th = math.atan2(float(q @ path._e2), float(q @ path._e1))  # type: ignore[attr-defined]
        return path.tangent((th % (2 * math.pi)) * path.radius)  # type: ignore[attr-defined]

    # -- the protocol ----------------------------------------------------------------------------
    def move_line(self, direction: ArrayLike, *, max_travel: float | None = None) -> ProbeResult:
        """Move straight along ``direction`` until a touch, the reach of the arm (workspace or
        joint limits) or ``max_travel`` [m]."""
        dvec = np.asarray(as_unit_vector3(direction, "direction"))
        p0 = self.position
        inside = bool(self.workspace.contains(p0[None, :])[0])  # else: recover first
        t_ws = float(self.workspace.exit_distance(p0[None, :], dvec[None, :])[0]) if inside else 0.0
        limit, status = max(t_ws - _END_MARGIN, 0.0), "workspace"
        if max_travel is not None:
            max_travel = as_positive(max_travel, "max_travel")
            if max_travel < limit:
                limit, status = max_travel, "max_travel"
        path = LinePath(p0, dvec, limit)
        # stop planning a little past the geometric wall: the tip cannot go further
        hits = self._free.cast_rays(p0[None, :], dvec[None, :], max_distance=max(limit, 1e-9))
        plan = LinePath(p0, dvec, min(limit, float(hits.t[0]) + 0.02)) if hits.hit[0] else path
        jplan = self._plan(plan)
        if not jplan.whole:
            cut = max(jplan.length - _END_MARGIN, 0.0)
            return self._motion(LinePath(p0, dvec, cut), jplan, "workspace")
        if not hits.hit[0] and path is not plan:
            jplan = self._plan(path)
        return self._motion(path if not hits.hit[0] else plan, jplan, status)  # type: ignore[arg-type]

    def move_to(self, target: ArrayLike) -> ProbeResult:
        """Move straight towards ``target``, stopping early on a touch."""
        tgt = np.asarray(as_vector3(target, "target"))
        delta = tgt - self.position
        dist = float(np.linalg.norm(delta))
        if dist < 1e-9:
            p = self.position
            return ProbeResult("max_travel", None, np.vstack([p, p]), 0.0, p)
        return self.move_line(delta / dist, max_travel=dist)

    def move_arc(
        self, center: ArrayLike, axis: ArrayLike, *, max_angle: float = 2.0 * math.pi
    ) -> ProbeResult:
        """Rotate the tip right-handedly about (``center``, ``axis``) until a touch, the reach
        of the arm or ``max_angle`` [rad] (at most one turn)."""
        max_angle = min(as_positive(max_angle, "max_angle"), 2.0 * math.pi)
        full = ArcPath(self.position, as_vector3(center, "center"), axis, max_angle)
        hits = self._free.cast_arcs(full.start[None, :], full.center, full.axis,
                                    max_angle=max_angle)  # fmt: skip
        angle, status = max_angle, "max_travel"
        if bool(hits.hit[0]):
            angle = min(max_angle, float(hits.angle[0]) + 0.02 / full.radius)  # type: ignore[attr-defined]
        plan = ArcPath(full.start, full.center, full.axis, angle)
        jplan = self._plan(plan)
        if not jplan.whole:
            reach = max(jplan.length - _END_MARGIN, 0.0)
            cut = ArcPath(full.start, full.center, full.axis, reach / full.radius)  # type: ignore[attr-defined]
            return self._motion(cut, jplan, "workspace")
        return self._motion(plan, jplan, status)  # type: ignore[arg-type]
