"""Joint-space plans of the prober's paths: reach and joint limits checked along the path, the
yaw along it, and the set point's clock rates near the yaw axis (numpy only).

Near the shoulder's yaw axis the Jacobian loses the yaw direction, so the yaw follows the plan
made here (see :mod:`tactile_opt.sim.yaw_schedule`); where the tip passes within a hair of the
axis the plan's yaw flips branch (~π), farther out a yaw jump is the yaw's joint limit and the
plan ends there.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import OutsideWorkspaceError
from tactile_opt.probing.workspace import Workspace
from tactile_opt.sim.arm import ArmKinematics
from tactile_opt.sim.controller import ArcPath, LinePath

__all__ = ["JointPlan", "JointPlanner"]

#: Step [m] at which a path is checked for reach and joint limits.
CHECK_STEP = 0.004
#: Margin kept from the joint limits when planning [rad].
LIMIT_MARGIN = 0.02
#: Yaw change [rad] between fine plan samples that is a branch flip near the axis (the set
#: point waits for it rather than slowing the whole motion).
FLIP = 0.3
#: Largest distance of the tip from the yaw axis [m] at which a yaw jump in the plan is a
#: branch flip (the set point waits while the yaw turns), not a joint limit.
FLIP_RADIUS = 0.003
#: Yaw change [rad] between coarse plan samples above which they are refined.
FAST_YAW = 0.05
#: Slowest clock rate of the set point near the yaw axis (fraction of the cruise speed).
MIN_RATE = 0.002
#: How far ahead the set point looks for fast yaw turns to slow down for [m].
LOOKAHEAD = 0.002
#: Largest change of the pitch or elbow [rad] between plan samples: more is an elbow flip.
_ELBOW_FLIP = 0.5


@dataclass(frozen=True, eq=False)
class JointPlan:
    """A motion planned in joint space: yaw [rad] at arc lengths ``s`` [m] (increasing, from 0),
    the reachable ``length`` [m] and whether it is the whole path."""

    s: FloatArray
    yaw: FloatArray
    length: float
    whole: bool

    @property
    def slopes(self) -> list[float]:
        """``d yaw / d s`` of each segment [rad/m] (one 0 for a single-sample plan)."""
        return (np.diff(self.yaw) / np.maximum(np.diff(self.s), 1e-12)).tolist() or [0.0]


@dataclass(frozen=True, eq=False)
class JointPlanner:
    """Plans paths for ``arm`` within ``workspace``.

    Parameters
    ----------
    arm : ArmKinematics
    workspace : Workspace
        Where the tip may go (the prober's thinned workspace).
    reach_offset : float
        The 4-DOF arm keeps its shoulder this far behind the set point along the stroke [m].
    speed : float
        Cruise speed of the set point [m/s].
    max_yaw_rate : float
        Fastest planned yaw rate [rad/s].
    """

    arm: ArmKinematics
    workspace: Workspace
    reach_offset: float
    speed: float
    max_yaw_rate: float

    @property
    def yaw_index(self) -> int:
        """Index of the yaw joint (after the prismatic link of the 4-DOF arm)."""
        return 1 if self.arm.prismatic else 0

    def stroke_for(self, x: FloatArray) -> float:
        """Stroke [m] that keeps the shoulder ``reach_offset`` behind ``x`` (0 for 3 DOF)."""
        if not self.arm.prismatic:
            return 0.0
        axial = float((x - self.arm.shoulder) @ self.arm.stroke_axis)
        return min(max(axial - self.reach_offset, 0.0), self.arm.stroke)

    def ik(self, x: FloatArray, q_ref: FloatArray | None) -> FloatArray:
        """Joints that put the tip at ``x``, nearest ``q_ref``, within the planning margin."""
        return self.arm.inverse(x, s=self.stroke_for(x), q_ref=q_ref, margin=LIMIT_MARGIN)

    def plan(
        self, path: LinePath | ArcPath, q_start: FloatArray, *, in_workspace: bool = True
    ) -> JointPlan:
        """Joint-space plan of ``path`` from the joints ``q_start``: the longest prefix
        reachable within the workspace and the joint limits without an elbow flip, and the yaw
        along it.

        The path is sampled every ``CHECK_STEP``; where the yaw turns fast (the tip passes
        near the yaw axis) the samples are refined tenfold, so the yaw rate is resolved.
        """
        q = q_start.copy()
        yaw_i = self.yaw_index
        n = max(1, math.ceil(path.length / CHECK_STEP))
        s_list, yaw_list = [0.0], [float(q[yaw_i])]
        whole = True
        coarse = np.linspace(0.0, path.length, n + 1)
        for a, b in itertools.pairwise(coarse):
            q_b = self.point(path, float(b), q, flips=False, in_workspace=in_workspace)
            if q_b is not None and abs(q_b[yaw_i] - q[yaw_i]) > FAST_YAW:
                fine = np.linspace(a, b, 11)[1:]
            else:
                fine = (b,)
            for s in fine:
                if len(fine) == 1:
                    q_new = q_b
                else:
                    q_new = self.point(path, float(s), q, in_workspace=in_workspace)
                if q_new is None:
                    whole = False
                    break
                q = q_new
                s_list.append(float(s))
                yaw_list.append(float(q[yaw_i]))
            if not whole:
                break
        return JointPlan(np.array(s_list), np.array(yaw_list),
                         s_list[-1] if not whole else path.length, whole)  # fmt: skip

    def point(
        self,
        path: LinePath | ArcPath,
        s: float,
        q: FloatArray,
        *,
        flips: bool = True,
        in_workspace: bool = True,
    ) -> FloatArray | None:
        """Joints at arc length ``s`` continuing from ``q``, or None where the plan ends."""
        x = path.point(s)
        if in_workspace and not self.workspace.contains(x[None, :])[0]:
            return None
        try:
            q_new = self.ik(x, q)
        except OutsideWorkspaceError:
            return None
        if np.max(np.abs(q_new - q)[-2:]) > _ELBOW_FLIP:  # not a continuous motion
            return None
        yaw_i = self.yaw_index
        if flips and abs(float(q_new[yaw_i] - q[yaw_i])) > FLIP:
            # a yaw jump is a branch flip only at the axis (the tip barely moves while the yaw
            # turns); farther out it is the yaw's joint limit (the continuous solution left
            # the range and the nearest one is a turn away): the reach of the arm
            sh = self.arm.shoulder_at(float(q_new[0]) if self.arm.prismatic else 0.0)
            rho = float(np.linalg.norm(np.cross(x - sh, self.arm.yaw_axis)))
            if rho > FLIP_RADIUS:
                return None
        return q_new

    def segment_rates(self, plan: JointPlan) -> list[float]:
        """Clock rate of each plan segment (1: the cruise speed): lowered so the planned yaw
        turns at most ``max_yaw_rate``, looking ``LOOKAHEAD`` ahead so the set point slows
        before it reaches a fast turn."""
        ds = np.diff(plan.s)
        if ds.size == 0:
            return [1.0]
        dyaw = np.abs(np.diff(plan.yaw))
        slope = dyaw / np.maximum(ds, 1e-12)
        rate = np.clip(self.max_yaw_rate / np.maximum(slope * self.speed, 1e-12), MIN_RATE, 1.0)
        # a branch flip (the tip passes within a hair of the axis) is not slowed for: the set
        # point stops and waits while the yaw turns (the stiff near-axis yaw gains)
        rate[dyaw > FLIP] = 1.0
        out = rate.copy()
        for i in range(rate.size):
            j = int(np.searchsorted(plan.s, plan.s[i] + LOOKAHEAD, side="right"))
            out[i] = rate[i : max(j, i + 1)].min()
        return out.tolist()
