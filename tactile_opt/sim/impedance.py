"""The impedance law and the control tick, written once for numpy and JAX.

Both closed loops — :class:`~tactile_opt.sim.prober.MujocoProber` (numpy, MuJoCo physics) and
:func:`~tactile_opt.control.rollout.rollout` (JAX, a differentiable surrogate) — run the same
tick every control period ``T``:

1. read the encoders, ``\\hat q_k`` (compensated for backlash);
2. filter the joint speeds, ``\\dot{\\hat q}_k = (1 - α)\\dot{\\hat q}_{k-1} + α(\\hat q_k -
   \\hat q_{k-1})/T`` with ``α = min(1, T / τ_f)`` (:func:`filter_velocity`);
3. forward kinematics, ``\\hat x = FK(\\hat q)``, ``\\dot{\\hat x} = J(\\hat q)\\dot{\\hat q}``;
4. the set point ``(x_d, v_d)`` from a trapezoidal speed profile along the path;
5. the commanded tip force ``f = K_x (x_d - \\hat x) + D_x (v_d - \\dot{\\hat x})``
   (:func:`impedance_force`) and the torques ``τ = Jᵀ f + τ_g`` (:func:`joint_torque`), plus
   each loop's yaw posture term;
6. hold ``τ`` over the physics substeps;
7. the encoder-only detector: the tip pushes (``f`` along the path) or is pushed sideways
   while it stalls, for ``hold`` seconds (:meth:`~tactile_opt.sim.contact.ContactDetector.stalled`,
   a smooth surrogate of it in the rollout).

The functions use only arithmetic operators and ``@``, so they take numpy arrays and JAX
arrays (traced under ``jax.jit`` / ``jax.grad``) alike; this module imports neither JAX nor
MuJoCo. ``gains`` is anything with ``stiffness`` and ``damping`` attributes
(:class:`~tactile_opt.sim.controller.ImpedanceGains`, :class:`~tactile_opt.control.rollout.Gains`).

>>> import numpy as np
>>> from tactile_opt.sim.controller import ImpedanceGains
>>> impedance_force(np.zeros(3), np.zeros(3), np.array([0.01, 0, 0]), np.zeros(3),
...                 ImpedanceGains(stiffness=300.0)).tolist()
[3.0, 0.0, 0.0]
"""

from __future__ import annotations

from typing import Any, Protocol, TypeVar

__all__ = ["filter_gain", "filter_velocity", "impedance_force", "joint_torque"]

A = TypeVar("A")


class _CartesianGains(Protocol):
    stiffness: Any  # K_x [N/m]
    damping: Any  # D_x [N·s/m]


def impedance_force(x: A, xdot: A, x_d: A, v_d: A, gains: _CartesianGains) -> A:
    """Commanded tip force ``K_x (x_d - x) + D_x (v_d - ẋ)`` [N].

    Parameters
    ----------
    x, xdot : (3,) arrays
        Tip position [m] and velocity [m/s] as the robot knows them (encoders).
    x_d, v_d : (3,) arrays
        Set point position [m] and velocity [m/s].
    gains
        ``stiffness`` ``K_x`` [N/m] and ``damping`` ``D_x`` [N·s/m].

    Returns
    -------
    (3,) array
        The force [N] (numpy in, numpy out; JAX in, JAX out).
    """
    return gains.stiffness * (x_d - x) + gains.damping * (v_d - xdot)  # type: ignore[operator]


def joint_torque(jac: A, force: A, gravity: A) -> A:
    """Joint torques ``Jᵀ f + τ_g`` that exert the tip force ``force`` and hold the arm's weight.

    Parameters
    ----------
    jac : (3, n) array
        Tip Jacobian [m/rad, 1 for a prismatic joint].
    force : (3,) array
        Tip force [N].
    gravity : (n,) array
        Gravity compensation torque [N·m, N].

    Returns
    -------
    (n,) array
    """
    return jac.T @ force + gravity  # type: ignore[attr-defined]


def filter_gain(period: float, time_constant: float) -> float:
    """Gain ``α = min(1, T / τ_f)`` of the first-order joint-speed filter.

    >>> filter_gain(0.004, 0.008)
    0.5
    """
    return min(1.0, period / time_constant)


def filter_velocity(qd_hat: A, q_new: A, q_old: A, alpha: Any, period: float) -> A:
    """One step of the joint-speed filter, ``(1 - α) q̇ + α (q_new - q_old) / T`` [rad/s]."""
    return (1 - alpha) * qd_hat + alpha * (q_new - q_old) / period  # type: ignore[operator]
