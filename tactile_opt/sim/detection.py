"""The encoder-only contact detector during one motion (numpy; MuJoCo's inverse dynamics of the
robot's own model).

Per control tick: the applied torques are low-passed like the velocity estimate
(:meth:`MotionDetector.filter_torque`); a sample that looks stalled
(:meth:`~tactile_opt.sim.contact.ContactDetector.stalled`) extends a streak and, with the
confirmation test on, adds the push of the external force that the residual of the robot's
dynamics model infers. The touch is declared once the streak lasts ``hold`` and every push of
the window exceeds ``external_force``. Only encoder-derived quantities and the commanded
torques enter; never the simulated world's state.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.sim.arm import ArmKinematics
from tactile_opt.sim.contact import ContactDetector, external_tip_force

__all__ = ["MotionDetector"]


class MotionDetector:
    """Streak and confirmation state of the detector over one motion.

    Parameters
    ----------
    detector : ContactDetector
    mj : module
        The ``mujoco`` module.
    dyn_model, dyn_data
        The robot's own dynamics model (no walls) and its data.
    arm : ArmKinematics
    yaw_index : int
    tau_max : (n,) ndarray
        Torque saturation [N·m, N].
    tau0, grav0 : (n,) ndarray
        Torques held and gravity compensation at the start.
    period, alpha : float
        Control period [s] and the filter gain of the torque (the velocity filter's).
    """

    def __init__(
        self,
        detector: ContactDetector,
        mj: Any,
        dyn_model: Any,
        dyn_data: Any,
        arm: ArmKinematics,
        yaw_index: int,
        tau_max: FloatArray,
        tau0: FloatArray,
        grav0: FloatArray,
        period: float,
        alpha: float,
    ) -> None:
        self.det = detector
        self.hold_ticks = max(1, math.ceil(detector.hold / period))
        self.use_residual = detector.external_force > 0.0
        self._mj, self._dm, self._dd, self._arm = mj, dyn_model, dyn_data, arm
        self._yaw_i = yaw_index
        self._tau_max = tau_max
        self._dt, self._alpha = period, alpha
        self._tau_prev = np.clip(tau0, -tau_max, tau_max)
        self._tau_lp = self._tau_prev - grav0
        self.streak = 0
        self._pushes: list[float] = []

    def filter_torque(self, tau: FloatArray, grav: FloatArray) -> None:
        """Low-pass the applied (saturated) torque less gravity, like the velocity estimate."""
        tau_app = np.minimum(np.maximum(tau, -self._tau_max), self._tau_max)
        self._tau_lp += self._alpha * (0.5 * (tau_app + self._tau_prev) - grav - self._tau_lp)
        self._tau_prev = tau_app

    def pause(self) -> None:
        """No detection this tick (the set point waits for the yaw): the streak restarts."""
        self.streak = 0

    def update(
        self,
        f: FloatArray,
        tangent: FloatArray,
        v: float,
        jac: FloatArray,
        q_new: FloatArray,
        qd_new: FloatArray,
        qd_old: FloatArray,
        near: float,
    ) -> bool:
        """One sample: commanded force ``f`` [N], path ``tangent``, set-point speed ``v``
        [m/s], the Jacobian, the new encoder state and the last filtered speed, and how near
        the yaw axis the tip is. Returns whether the touch is declared."""
        det = self.det
        xdot_new = jac @ qd_new
        f_along = float(tangent @ f)
        f_across = math.sqrt(max(float(f @ f) - f_along * f_along, 0.0))
        if det.stalled(f_along, f_across, float(tangent @ xdot_new), v):
            self.streak += 1
            if self.use_residual:
                self._pushes.append(self._push(f, jac, q_new, qd_new, qd_old, near))
        else:
            self.streak = 0
            self._pushes.clear()
        hold = self.hold_ticks
        return self.streak >= hold and (
            not self.use_residual or min(self._pushes[-hold:]) > det.external_force
        )

    def _push(
        self, f: FloatArray, jac: FloatArray, q_new: FloatArray, qd_new: FloatArray,
        qd_old: FloatArray, near: float,
    ) -> float:  # fmt: skip
        """The external force's push against the commanded force [N].

        The residual of the robot's model at the encoder state, ``M q̈ + c + g − τ`` with ``q̈``
        the derivative of the filtered velocity (the torque side is filtered alike, so fast
        yaw turns cancel out): the external force that the wall (and nothing in free space)
        exerts on the tip. The wall balances the commanded force.
        """
        dd = self._dd
        dd.qpos[:] = q_new
        dd.qvel[:] = qd_new
        dd.qacc[:] = (qd_new - qd_old) / self._dt
        self._mj.mj_inverse(self._dm, dd)
        _, _, g_new = self._arm.state(q_new)
        tau_ext = dd.qfrc_inverse - g_new - self._tau_lp
        if near > 0.0:
            # near the yaw axis a tip force has almost no lever on the yaw, while the yaw's
            # fast turns leave model error there: its residual is faded out like the stiff
            # yaw gains are faded in
            tau_ext[self._yaw_i] *= 1.0 - near
        f_ext = external_tip_force(jac, tau_ext)
        return -float(f @ f_ext) / max(math.sqrt(float(f @ f)), 1e-12)
