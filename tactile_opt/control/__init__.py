"""Differentiable approach-and-touch rollouts in JAX, and gradient tuning of the impedance gains.

The only subpackage that imports JAX, and only when a name of it is first used: ``import
tactile_opt.control`` itself loads no JAX (the names below are resolved lazily from their
modules, PEP 562), so a study that never tunes gains never pays JAX's import. Functions switch
JAX to float64 when called
(:func:`~tactile_opt.control._jax.enable_x64`), never at import time. Data flow:
:func:`arm_model` (the MJCF's arm as a pytree) → :func:`sample_scenarios` (a batch of approaches)
→ :func:`rollout` (one ``lax.scan`` motion, pure, ``jax.jit``-able) → :func:`batch_loss`
(vmapped touch metrics) → :class:`TuningProblem` and :func:`tune` (L-BFGS on ``jax.grad`` or a
search baseline) → :func:`validate_gains` (the tuned gains in MuJoCo with the real prober).
"""
from __future__ import annotations

import importlib
import sys
import types
from typing import Any

#: Module of every public name (imported on first use).
_MODULES: dict[str, str] = {
    "ContactModel": "wall_contact",
    "WallPatch": "wall_contact",
    "contact_force": "wall_contact",
    "wall_gap": "wall_contact",
    "ArmModel": "dynamics",
    "arm_model": "dynamics",
    "bias_forces": "dynamics",
    "gravity_torque": "dynamics",
    "mass_matrix": "dynamics",
    "physics_step": "dynamics",
    "simulate_free": "dynamics",
    "tip_jacobian": "dynamics",
    "tip_position": "dynamics",
    "LossWeights": "loss",
    "TouchMetrics": "loss",
    "batch_loss": "loss",
    "gains_from_log": "loss",
    "log_from_gains": "loss",
    "min_tip_inertia": "loss",
    "scenario_loss": "loss",
    "stability_margin": "loss",
    "touch_metrics": "loss",
    "Gains": "rollout",
    "RolloutConfig": "rollout",
    "Scenario": "rollout",
    "Trajectory": "rollout",
    "gains_from_impedance": "rollout",
    "impedance_from_gains": "rollout",
    "rollout": "rollout",
    "sample_scenarios": "scenarios",
    "stack_scenarios": "scenarios",
    "LOG_BOUNDS": "tuning",
    "TUNERS": "tuning",
    "TuningProblem": "tuning",
    "TuningResult": "tuning",
    "default_log_gains": "tuning",
    "tune": "tuning",
    "validate_gains": "mujoco_check",
}

__all__ = sorted(_MODULES)



def __getattr__(name: str) -> Any:
    module = _MODULES.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_MODULES})


class _Package(types.ModuleType):
    """Keeps a public name that is also a submodule's name (``rollout``) bound to the function:
    the import system binds each submodule to its package's attribute once it is loaded."""

    def __setattr__(self, name: str, value: Any) -> None:
        if isinstance(value, types.ModuleType) and _MODULES.get(name) == name:
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
