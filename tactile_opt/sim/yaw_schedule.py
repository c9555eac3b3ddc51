"""The set point's clock and the yaw's joint-space spring during one motion (numpy only).

Near the yaw axis the Jacobian loses the yaw direction, where the Cartesian spring alone would
lag and push sideways, so the yaw follows the joint-space plan (:mod:`tactile_opt.sim.planning`):
a spring to a rate-limited copy of the planned yaw (a branch flip is a turn at twice the
planned yaw rate, not a step), stiffened near the axis (see
:class:`~tactile_opt.sim.controller.ImpedanceGains`). The set point's clock runs at each plan
segment's rate and slows, down to a stop, while the yaw lags its plan; detection is off
meanwhile.
"""

from __future__ import annotations

import bisect
import math

from tactile_opt._validation import FloatArray
from tactile_opt.sim.controller import ImpedanceGains, SpeedProfile
from tactile_opt.sim.planning import JointPlan

__all__ = ["YawSchedule"]

#: Yaw lag [rad] beyond which the set point slows (and stops at twice this lag).
YAW_LAG = 0.05
#: Time constant of the clock rate's changes [s].
_RATE_TIME = 0.02


class YawSchedule:
    """The per-motion state of the set point's clock and the yaw command.

    Parameters
    ----------
    plan : JointPlan
    rates : list of float
        Clock rate of each plan segment (:meth:`JointPlanner.segment_rates`).
    gains : ImpedanceGains
    yaw0 : float
        Yaw [rad] at the start (the encoders').
    max_yaw_rate : float
        Planned yaw rate [rad/s]; a branch flip turns at twice it.
    period : float
        Control period [s].
    """

    def __init__(
        self,
        plan: JointPlan,
        rates: list[float],
        gains: ImpedanceGains,
        yaw0: float,
        max_yaw_rate: float,
        period: float,
    ) -> None:
        self.plan_s = plan.s.tolist()
        self.plan_yaw = plan.yaw.tolist()
        self.slope = plan.slopes
        self.seg_rate = rates
        self.n_seg = len(self.slope)
        self.gains = gains
        self.axis_r = max(gains.axis_radius, 1e-9)
        self.dt = period
        self.flip_step = 2.0 * max_yaw_rate * period
        self.rate_alpha = min(1.0, period / _RATE_TIME)
        self.t_plan = 0.0  # the set point's clock: it waits while the yaw lags its plan
        self.rate = rates[0]
        self.lag_rate = 1.0
        self.yaw_cmd = yaw0
        self.ramping = False
        self.near = 0.0  # how near the yaw axis the tip is (0 beyond axis_radius, 1 on it)
        self.dp = gains.posture_damping  # this tick's yaw damping
        self._i = 0
        self._yaw_e = 0.0

    def set_point(self, profile: SpeedProfile) -> tuple[float, float]:
        """Arc length [m] and speed [m/s] of the set point at the clock's time."""
        s, v = profile.at(self.t_plan)
        return s, v * self.rate

    @property
    def waiting(self) -> bool:
        """Whether the set point waits for the yaw (a lag or a branch flip): no detection."""
        return self.lag_rate < 1.0 or self.ramping

    def yaw_torque(self, s: float, v: float, yaw: float, jac_yaw: FloatArray) -> float:
        """The yaw spring's torque [N·m] at arc length ``s`` and speed ``v`` for the encoder
        yaw ``yaw``; ``jac_yaw`` is the Jacobian's yaw column (its norm is the tip's distance
        from the yaw axis)."""
        g = self.gains
        i = min(max(bisect.bisect_right(self.plan_s, s) - 1, 0), self.n_seg - 1)
        yaw_d = self.plan_yaw[i] + self.slope[i] * (s - self.plan_s[i])
        self._i, self._yaw_e = i, yaw_d - yaw
        self.near = near = 1.0 - math.sqrt(float(jac_yaw @ jac_yaw)) / self.axis_r
        if near > 0.0:
            kp_i, self.dp = g.posture_stiffness + g.axis_yaw_stiffness * near, (
                g.posture_damping + g.axis_yaw_damping * near
            )
        else:
            kp_i, self.dp = g.posture_stiffness, g.posture_damping
        step = yaw_d - self.yaw_cmd
        self.ramping = abs(step) > self.flip_step
        self.yaw_cmd = self.yaw_cmd + max(-self.flip_step, min(self.flip_step, step))
        return kp_i * (self.yaw_cmd - yaw) + self.dp * self.slope[i] * v

    def advance(self) -> None:
        """Advance the clock by one period at a rate lowered while the yaw lags its plan."""
        self.lag_rate = min(1.0, max(0.0, 1.0 - (abs(self._yaw_e) - YAW_LAG) / YAW_LAG))
        target = min(self.seg_rate[self._i], self.lag_rate)
        self.rate += (target - self.rate) * self.rate_alpha
        self.t_plan += self.rate * self.dt
