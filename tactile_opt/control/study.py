"""The gain-tuning study behind ``tactile-opt tune-gains``: tune, compare, validate, store.

Plan: a batch of approach scenarios for the junction's arm → the hand-chosen gains' loss →
L-BFGS on the JAX gradient, random search and grid search at the same evaluation budget →
the default and tuned gains in MuJoCo with the real prober → ``results.json`` and
``gains.json`` in the output folder; the figures are drawn from ``results.json`` only
(:func:`tactile_opt.plotting.gains.plot_gain_study`).
"""

from __future__ import annotations

import json
import platform
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tactile_opt._io import write_text
from tactile_opt.control._jax import enable_x64

__all__ = ["GainStudyConfig", "run_gain_study"]

#: Touches of the paper's Table I (junction, USD and Best Cone) for the time estimate.
TABLE_I_TOUCHES = {"usd": (68, 311.0), "best-cone": (29, 180.0)}


@dataclass(frozen=True)
class GainStudyConfig:
    """Size of the study.

    Parameters
    ----------
    n_scenarios : int
        Approaches in the tuning batch.
    n_ticks : int
        Control ticks per rollout (4 ms each).
    budget : int
        Loss evaluations per tuning method.
    n_touches : int
        MuJoCo validation touches per gain set.
    seed : int
    """

    n_scenarios: int = 32
    n_ticks: int = 90
    budget: int = 40
    n_touches: int = 40
    seed: int = 0

    @classmethod
    def quick(cls, seed: int = 0) -> GainStudyConfig:
        """A run of a couple of minutes."""
        return cls(n_scenarios=8, n_ticks=90, budget=12, n_touches=10, seed=seed)


def run_gain_study(out_dir: Path, config: GainStudyConfig) -> dict[str, Any]:
    """Run the study and write ``results.json``, ``gains.json`` and the figures to
    ``out_dir``; returns the results."""
    import jax

    from tactile_opt.control.dynamics import arm_model
    from tactile_opt.control.mujoco_check import validate_gains
    from tactile_opt.control.rollout import RolloutConfig
    from tactile_opt.control.scenarios import sample_scenarios
    from tactile_opt.control.tuning import TuningProblem, default_log_gains
    from tactile_opt.environments import junction
    from tactile_opt.sim.arm import ArmKinematics
    from tactile_opt.sim.controller import ImpedanceGains

    enable_x64()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    env = junction()
    arm = ArmKinematics.from_workspace(env.workspace)
    rng = np.random.default_rng(config.seed)
    scenarios = sample_scenarios(arm, config.n_scenarios, rng=rng)
    problem = TuningProblem(
        arm_model(arm), scenarios, key=jax.random.key(config.seed),
        config=RolloutConfig(n_ticks=config.n_ticks),
    )  # fmt: skip
    x0 = default_log_gains()
    cost = _compile_and_cost(problem, x0)
    runs = {method: _tuning_run(problem, method, config) for method in ("lbfgs", "random", "grid")}
    tuned = runs["lbfgs"]
    from tactile_opt.control.tuning import TuningResult

    tuned_gains = TuningResult(
        "lbfgs", np.array(tuned["log_gains"]), tuned["loss"], np.zeros(0), np.zeros(0), 0.0
    ).gains
    mujoco = validate_gains(
        {"default": ImpedanceGains(), "tuned": tuned_gains},
        n_touches=config.n_touches, seed=config.seed, env=env,
    )  # fmt: skip
    # per real touch (declared and touched in MuJoCo); false touches are counted separately
    saved = mujoco["default"]["time_true_median"] - mujoco["tuned"]["time_true_median"]
    table = {
        name: {"touches": n, "paper_time_s": t, "saved_s": n * saved}
        for name, (n, t) in TABLE_I_TOUCHES.items()
    }
    results = {
        "config": config.__dict__,
        "machine": f"{platform.machine()}, Python {platform.python_version()}",
        "jax": jax.__version__,
        "cost": cost,
        "default": {"log_gains": x0.tolist(), **problem.metrics(x0)},
        "runs": runs,
        "mujoco": mujoco,
        "table_i": table,
    }
    _write_results(out_dir, results, tuned, mujoco)
    from tactile_opt.plotting.gains import plot_gain_study

    results["figures"] = [str(p) for p in plot_gain_study(out_dir / "results.json", out_dir)]
    return results


def _compile_and_cost(problem: Any, x0: np.ndarray) -> dict[str, float]:
    """Compile times and the cost of one loss (and gradient) evaluation [s]."""
    out = {}
    for key, fn in (("compile_value_and_grad_s", problem.value_and_grad),
                    ("compile_value_s", problem.value), ("value_and_grad_s",
                    problem.value_and_grad), ("value_s", problem.value)):  # fmt: skip
        t0 = time.perf_counter()
        fn(x0)
        out[key] = time.perf_counter() - t0
    return out


def _tuning_run(problem: Any, method: str, config: GainStudyConfig) -> dict[str, Any]:
    """One tuning method's result, every evaluated point with its metrics."""
    from tactile_opt.control.tuning import tune

    res = tune(problem, method, budget=config.budget, rng=np.random.default_rng(config.seed))
    points = [{"log_gains": x.tolist(), **problem.metrics(x)} for x in res.evaluated]
    return {
        "loss": res.loss,
        "log_gains": res.log_gains.tolist(),
        "gains": {k: float(v) for k, v in zip(
            ("stiffness", "damping", "posture_stiffness", "posture_damping"),
            np.exp(res.log_gains), strict=True)},
        "history": res.history.tolist(),
        "best_history": res.best_history.tolist(),
        "seconds": res.seconds,
        "n_evaluations": res.n_evaluations,
        "points": points,
        "metrics": problem.metrics(res.log_gains),
    }  # fmt: skip


def _write_results(
    out_dir: Path, results: dict[str, Any], tuned: dict[str, Any], mujoco: dict[str, Any]
) -> None:
    """``results.json`` and ``gains.json`` (the tuned and default gains, for ``--gains``)."""
    write_text(out_dir / "results.json", json.dumps(results, indent=1))
    gains_json = {
        "method": "lbfgs",
        "tuned": tuned["gains"],
        "default": mujoco["default"]["gains"],
        "loss_tuned": tuned["loss"],
        "loss_default": results["default"]["loss"],
    }
    write_text(out_dir / "gains.json", json.dumps(gains_json, indent=1))
