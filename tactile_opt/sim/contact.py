r"""Encoder-only contact detection: encoders, backlash and its compensation, a stall detector
confirmed by a model residual.

Nothing here reads the simulator's contact forces or touch sensors. The robot knows its joint
encoders, the torques it commands and its own kinematics; the detector watches

* the *commanded tip force* along the approach,
  ``f_a = d · (K_x (x_d - x̂) + D_x (v_d - \\dot{\\hat x}))``
  (a quasi-static residual of the commanded torques: near zero in steady free motion, equal to
  the wall's reaction when the tip is held against it), and
* the *progress* of the measured tip along the approach, ``d · \\dot{\\hat x}``, which stalls on
  contact while the set point runs on, and
* the commanded force *across* the path, ``|f - (f·d) d|``, which builds when the tip slides on
  a wall met at a grazing angle (there the progress need not stall).

A *stall* is, for ``hold`` seconds, either ``f_a > force_threshold`` with the progress below
``stall_fraction`` × the commanded speed, or the cross force above ``force_threshold``. A stall
alone also happens in free space (the tip lags its set point near the folded or stretched arm,
during a fast yaw turn near the yaw axis, in the discrete loop's chatter with high damping), so
a touch needs a second, dynamic test: the residual of the robot's own rigid-body model at the
encoder state,

.. math:: \hat τ_e = M(\hat q)\,\ddot{\hat q} + c(\hat q, \dot{\hat q}) + g(\hat q) - τ,

(``\ddot{\hat q}`` the derivative of the filtered encoder velocity, the torque side filtered
alike), mapped to a tip force ``\hat F_e`` (:func:`external_tip_force`), must push against
the commanded force by more than ``external_force`` at *every* sample of the hold window. In
free space ``\hat F_e ≈ 0`` whatever the tracking error; against a wall it balances the
commanded force. The touch point is the forward kinematics of the backlash-compensated encoder
angles.

The encoder sits on the motor, before a gear with play ``backlash`` [rad at the joint]: the
motor-side angle is the link angle shifted by half the play against the transmitted torque,
``q_m = q - (b/2) tanh(τ_t / τ_b)``, then quantised to ``resolution``. The compensation adds
``(b̂/2) tanh(τ_c / τ_b)`` using the *commanded* torque ``τ_c`` and the calibrated play ``b̂``;
the transmitted torque differs from the commanded one by the rotor's inertial torque, so the
compensation is exact only at rest and when ``b̂ = b``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray, as_positive
from tactile_opt.errors import InvalidInputError

__all__ = ["ContactDetector", "EncoderModel", "external_tip_force"]


@dataclass(frozen=True)
class EncoderModel:
    """Joint encoders behind geared motors.

    Parameters
    ----------
    resolution : float
        Joint-side angular resolution [rad/count] (default: 4096 lines × 4 quadrature at the
        motor, gear 100).
    linear_resolution : float
        Resolution of the prismatic link [m/count].
    backlash : float
        Total play of each revolute gear, joint side [rad].
    backlash_estimate : float or None
        Calibrated play used by the compensation [rad]; default ``backlash`` (perfect
        calibration); 0 switches the compensation off.
    torque_scale : float
        Torque over which the gear crosses its play [N·m].
    noise_counts : float
        Standard deviation of electrical noise before quantisation [counts].
    """

    resolution: float = 2 * math.pi / (4096 * 4 * 100)  # [rad]
    linear_resolution: float = 1e-5  # [m]
    backlash: float = math.radians(0.1)  # [rad]
    backlash_estimate: float | None = None  # [rad]
    torque_scale: float = 0.02  # [N·m]
    noise_counts: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "resolution", as_positive(self.resolution, "resolution"))
        object.__setattr__(
            self, "linear_resolution", as_positive(self.linear_resolution, "linear_resolution")
        )
        object.__setattr__(self, "torque_scale", as_positive(self.torque_scale, "torque_scale"))
        for name in ("backlash", "noise_counts"):
            v = float(getattr(self, name))
            if not math.isfinite(v) or v < 0:
                raise InvalidInputError(f"EncoderModel {name} must be finite and >= 0, got {v}")
            object.__setattr__(self, name, v)
        est = self.backlash if self.backlash_estimate is None else float(self.backlash_estimate)
        if not math.isfinite(est) or est < 0:
            raise InvalidInputError(f"backlash_estimate must be finite and >= 0, got {est}")
        object.__setattr__(self, "backlash_estimate", est)

    def _steps(self, prismatic: bool, n: int) -> FloatArray:
        steps = np.full(n, self.resolution)
        if prismatic:
            steps[0] = self.linear_resolution
        return steps

    def measure(
        self,
        q: FloatArray,
        transmitted_torque: FloatArray,
        *,
        prismatic: bool,
        rng: np.random.Generator | None = None,
    ) -> FloatArray:
        """Encoder readings (joint units) of the true joint positions ``q``, shape (n,)."""
        q = np.asarray(q, dtype=float)
        play = 0.5 * self.backlash * np.tanh(np.asarray(transmitted_torque) / self.torque_scale)
        if prismatic:
            play[0] = 0.0
        steps = self._steps(prismatic, q.shape[0])
        counts = (q - play) / steps
        if self.noise_counts and rng is not None:
            counts = counts + rng.normal(0.0, self.noise_counts, q.shape[0])
        return np.round(counts) * steps

    def compensate(
        self, reading: FloatArray, commanded_torque: FloatArray, *, prismatic: bool
    ) -> FloatArray:
        """Backlash-compensated joint positions from readings and commanded torques."""
        shift = 0.5 * self.backlash_estimate * np.tanh(  # type: ignore[operator]
            np.asarray(commanded_torque) / self.torque_scale
        )
        if prismatic:
            shift[0] = 0.0
        return np.asarray(reading) + shift


@dataclass(frozen=True)
class ContactDetector:
    """Thresholds of the stall detector (see the module docstring).

    Parameters
    ----------
    force_threshold : float
        Commanded tip force along the approach that signals a contact [N].
    stall_fraction : float
        Progress speed below this fraction of the commanded speed counts as stalled.
    hold : float
        How long both conditions must hold [s].
    min_speed : float
        Commanded speeds below this [m/s] (start and end of a motion) never count as a stall
        by themselves; the force condition alone then decides.
    external_force : float
        The confirmation test [N]: at every sample of the ``hold`` window the external tip
        force that the robot's dynamics model infers from the encoders and the commanded
        torques (:func:`external_tip_force`) must push against the commanded tip force by more
        than this
        (a consistent push: a tick-to-tick chatter of the discrete loop averages to a
        spurious mean over an odd window, but changes sign). A stall
        of the tracking alone (the arm lagging near a singularity, a fast yaw turn, the start
        of a motion) has no external force and is not a touch. 0 switches the test off.
    """

    force_threshold: float = 0.5  # [N]
    stall_fraction: float = 0.3
    hold: float = 0.01  # [s]
    min_speed: float = 0.002  # [m/s]
    external_force: float = 0.3  # [N]

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "force_threshold", as_positive(self.force_threshold, "force_threshold")
        )
        frac = float(self.stall_fraction)
        if not (0.0 < frac < 1.0):
            raise InvalidInputError(f"stall_fraction must be in (0, 1), got {frac}")
        object.__setattr__(self, "hold", as_positive(self.hold, "hold"))
        object.__setattr__(self, "min_speed", as_positive(self.min_speed, "min_speed"))
        ext = float(self.external_force)
        if not math.isfinite(ext) or ext < 0:
            raise InvalidInputError(f"external_force must be finite and >= 0, got {ext}")
        object.__setattr__(self, "external_force", ext)

    def stalled(
        self, force_along: float, force_across: float, progress: float, commanded_speed: float
    ) -> bool:
        """Whether one sample looks like a contact (before the ``hold`` filter).

        Parameters
        ----------
        force_along, force_across : float
            Commanded tip force along the path and the magnitude across it [N].
        progress : float
            Measured tip speed along the path [m/s].
        commanded_speed : float
            Set-point speed [m/s].
        """
        if force_across > self.force_threshold:
            return True
        if force_along <= self.force_threshold:
            return False
        if commanded_speed < self.min_speed:
            return True
        return progress < self.stall_fraction * commanded_speed


def external_tip_force(
    jacobian: FloatArray, external_torque: FloatArray, damping: float = 0.02
) -> FloatArray:
    """Tip force [N], shape (3,), that explains joint torques ``τ_e`` (n,) through ``Jᵀ``.

    The damped least-squares solution ``F = (J Jᵀ + λ² I)⁻¹ J τ_e`` (``λ = damping`` [m]):
    near a singular direction a force there moves no joint, so it is underestimated rather
    than amplified from noise — the test errs towards a missed, never a false, touch.

    ``τ_e = M(q) q̈ + c(q, q̇) - τ`` is the residual of the robot's rigid-body model at the
    encoder state (``q̈`` from differences of the filtered encoder velocity, ``τ`` the
    commanded motor torques after saturation).
    """
    jac = np.asarray(jacobian, dtype=float)
    a = jac @ jac.T + (damping * damping) * np.eye(3)
    return np.linalg.solve(a, jac @ np.asarray(external_torque, dtype=float))
