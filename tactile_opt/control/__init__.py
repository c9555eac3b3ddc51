"""Differentiable approach-and-touch rollouts in JAX, and gradient tuning of the impedance gains.

The only subpackage that imports JAX (``import tactile_opt`` does not import it; importing
``tactile_opt.control`` does). Functions switch JAX to float64 when called
(:func:`~tactile_opt.control._jax.enable_x64`), never at import time. Data flow:
:func:`arm_model` (the MJCF's arm as a pytree) → :func:`sample_scenarios` (a batch of approaches)
→ :func:`rollout` (one ``lax.scan`` motion, pure, ``jax.jit``-able) → :func:`batch_loss`
(vmapped touch metrics) → :class:`TuningProblem` and :func:`tune` (L-BFGS on ``jax.grad`` or a
search baseline) → :func:`validate_gains` (the tuned gains in MuJoCo with the real prober).
"""

from tactile_opt.control.contact import ContactModel, WallPatch, contact_force, wall_gap
from tactile_opt.control.dynamics import (
    ArmModel,
    arm_model,
    bias_forces,
    gravity_torque,
    mass_matrix,
    physics_step,
    simulate_free,
    tip_jacobian,
    tip_position,
)
from tactile_opt.control.loss import (
    LossWeights,
    TouchMetrics,
    batch_loss,
    gains_from_log,
    log_from_gains,
    min_tip_inertia,
    scenario_loss,
    stability_margin,
    touch_metrics,
)
from tactile_opt.control.rollout import (
    Gains,
    RolloutConfig,
    Scenario,
    Trajectory,
    gains_from_impedance,
    impedance_from_gains,
    rollout,
)
from tactile_opt.control.scenarios import sample_scenarios, stack_scenarios
from tactile_opt.control.tuning import (
    LOG_BOUNDS,
    TUNERS,
    TuningProblem,
    TuningResult,
    default_log_gains,
    tune,
)

__all__ = [
    "LOG_BOUNDS",
    "TUNERS",
    "ArmModel",
    "ContactModel",
    "Gains",
    "LossWeights",
    "RolloutConfig",
    "Scenario",
    "TouchMetrics",
    "Trajectory",
    "TuningProblem",
    "TuningResult",
    "WallPatch",
    "arm_model",
    "batch_loss",
    "bias_forces",
    "contact_force",
    "default_log_gains",
    "gains_from_impedance",
    "gains_from_log",
    "gravity_torque",
    "impedance_from_gains",
    "log_from_gains",
    "mass_matrix",
    "min_tip_inertia",
    "physics_step",
    "rollout",
    "sample_scenarios",
    "scenario_loss",
    "simulate_free",
    "stability_margin",
    "stack_scenarios",
    "tip_jacobian",
    "tip_position",
    "touch_metrics",
    "tune",
    "wall_gap",
]
