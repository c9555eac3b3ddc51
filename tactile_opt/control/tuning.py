"""Tuning the impedance gains: a problem built once, gradient and search solvers at one budget.

:class:`TuningProblem` compiles the batch loss and its gradient once (``jax.jit`` of
``jax.value_and_grad`` of the vmapped rollouts) and evaluates them at numpy log gains,
counting evaluations. Solvers (``TUNERS``):

* ``"lbfgs"``: scipy's L-BFGS-B in log space on the JAX gradient, within :data:`LOG_BOUNDS`;
* ``"random"``: log-uniform random search within the same bounds;
* ``"grid"``: a square grid over ``(K_x, D_x)`` (posture gains at their start values).

Every solver stops after ``budget`` loss evaluations (a gradient evaluation counts as one; its
cost is measured and reported by the study).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import jax
import jax.numpy as jnp
import numpy as np

from tactile_opt.control._jax import enable_x64
from tactile_opt.control.dynamics import ArmModel
from tactile_opt.control.loss import LossWeights, batch_loss, log_from_gains, min_tip_inertia
from tactile_opt.control.rollout import (
    Gains,
    RolloutConfig,
    Scenario,
    gains_from_impedance,
    impedance_from_gains,
)
from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.sim.controller import ImpedanceGains

__all__ = ["LOG_BOUNDS", "TUNERS", "TuningProblem", "TuningResult", "default_log_gains", "tune"]

#: Bounds of the tuned gains (stiffness, damping, posture stiffness, posture damping), as
#: natural logarithms of [N/m], [N·s/m], [N·m/rad], [N·m·s/rad].
_BOUNDS = ((30.0, 5000.0), (1.0, 60.0), (0.03, 3.0), (0.005, 0.5))
LOG_BOUNDS = tuple((math.log(lo), math.log(hi)) for lo, hi in _BOUNDS)


@functools.lru_cache(maxsize=8)
def _compiled(config: RolloutConfig, weights: LossWeights) -> tuple[Callable, Callable]:
    f = functools.partial(batch_loss, config=config, weights=weights)
    return jax.jit(jax.value_and_grad(f, has_aux=True)), jax.jit(f)


class _BudgetSpent(Exception):
    pass


@dataclass(frozen=True)
class TuningResult:
    """Outcome of one tuning run.

    Parameters
    ----------
    method : str
    log_gains : (4,) ndarray
        Best log gains found.
    loss : float
        Their loss.
    history : (E,) ndarray
        Loss of each evaluation in order.
    best_history : (E,) ndarray
        Best loss after each evaluation.
    seconds : float
        Wall-clock time of the run (compilation excluded).
    """

    method: str
    log_gains: np.ndarray
    loss: float
    history: np.ndarray
    best_history: np.ndarray
    seconds: float
    evaluated: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 4)))

    @property
    def gains(self) -> ImpedanceGains:
        """The best gains as the simulator's :class:`ImpedanceGains`."""
        return impedance_from_gains(Gains(*np.exp(self.log_gains)))

    @property
    def n_evaluations(self) -> int:
        """Loss evaluations used."""
        return int(self.history.size)


class TuningProblem:
    """The batch loss of ``scenarios`` as a function of numpy log gains (built once).

    Parameters
    ----------
    model : ArmModel
    scenarios : Scenario
        A batch (leading axis ``B``).
    key : jax.Array
        PRNG key; split into one encoder-noise key per scenario.
    config : RolloutConfig
    weights : LossWeights
    """

    def __init__(
        self,
        model: ArmModel,
        scenarios: Scenario,
        *,
        key: jax.Array,
        config: RolloutConfig | None = None,
        weights: LossWeights | None = None,
    ) -> None:
        enable_x64()
        self.model = model
        self.scenarios = scenarios
        self.config = config or RolloutConfig()
        self.weights = weights or LossWeights()
        n = int(scenarios.q0.shape[0])
        self.keys = jax.random.split(key, n)
        self.tip_inertia = min_tip_inertia(model)
        self._vg, self._v = _compiled(self.config, self.weights)
        self.evaluations = 0

    def _check(self, log_gains: np.ndarray) -> jnp.ndarray:
        x = np.asarray(log_gains, dtype=float)
        if x.shape != (4,) or not np.all(np.isfinite(x)):
            raise InvalidInputError(f"log gains must be finite with shape (4,), got {x.shape}")
        return jnp.asarray(x)

    def value_and_grad(self, log_gains: np.ndarray) -> tuple[float, np.ndarray]:
        """Loss and its gradient (4,) at ``log_gains`` (4,)."""
        (val, _), grad = self._vg(
            self._check(log_gains), self.model, self.scenarios, self.keys, self.tip_inertia
        )
        self.evaluations += 1
        return float(val), np.asarray(grad)

    def value(self, log_gains: np.ndarray) -> float:
        """Loss at ``log_gains`` (4,) (no gradient)."""
        val, _ = self._v(
            self._check(log_gains), self.model, self.scenarios, self.keys, self.tip_inertia
        )
        self.evaluations += 1
        return float(val)

    def metrics(self, log_gains: np.ndarray) -> dict[str, float]:
        """Batch means of the touch metrics at ``log_gains`` (not counted as an evaluation)."""
        val, m = self._v(
            self._check(log_gains), self.model, self.scenarios, self.keys, self.tip_inertia
        )
        out = {k: float(jnp.mean(v)) for k, v in m._asdict().items()}
        out["loss"] = float(val)
        return out

    def per_scenario(self, log_gains: np.ndarray) -> dict[str, np.ndarray]:
        """Per-scenario touch metrics (B,) at ``log_gains``."""
        _, m = self._v(
            self._check(log_gains), self.model, self.scenarios, self.keys, self.tip_inertia
        )
        return {k: np.asarray(v) for k, v in m._asdict().items()}


def default_log_gains() -> np.ndarray:
    """Log of the simulator's hand-chosen :class:`ImpedanceGains` (4,)."""
    enable_x64()
    return np.asarray(log_from_gains(gains_from_impedance(ImpedanceGains())))


def _lbfgs(problem: TuningProblem, x0: np.ndarray, budget: int, rng: np.random.Generator):
    from scipy.optimize import minimize

    del rng
    seen: list[tuple[float, np.ndarray]] = []

    def fun(x: np.ndarray) -> tuple[float, np.ndarray]:
        if len(seen) >= budget:
            raise _BudgetSpent
        val, grad = problem.value_and_grad(x)
        seen.append((val, np.array(x)))
        return val, grad

    try:
        minimize(fun, x0, jac=True, method="L-BFGS-B", bounds=LOG_BOUNDS,
                 options={"maxfun": budget, "maxiter": budget})  # fmt: skip
    except _BudgetSpent:
        pass
    return seen


def _random(problem: TuningProblem, x0: np.ndarray, budget: int, rng: np.random.Generator):
    lo, hi = np.array(LOG_BOUNDS).T
    seen = [(problem.value(x0), np.array(x0))]
    for _ in range(budget - 1):
        x = rng.uniform(lo, hi)
        seen.append((problem.value(x), x))
    return seen


def _grid(problem: TuningProblem, x0: np.ndarray, budget: int, rng: np.random.Generator):
    del rng
    n = max(1, math.isqrt(budget))
    (k_lo, k_hi), (d_lo, d_hi) = LOG_BOUNDS[0], LOG_BOUNDS[1]
    seen = []
    for k in np.linspace(k_lo, k_hi, n):
        for d in np.linspace(d_lo, d_hi, n):
            x = np.array(x0, dtype=float)
            x[:2] = (k, d)
            seen.append((problem.value(x), x))
    return seen


#: The tuning methods by name.
TUNERS: dict[str, Callable] = {"lbfgs": _lbfgs, "random": _random, "grid": _grid}


def tune(
    problem: TuningProblem,
    method: str = "lbfgs",
    *,
    budget: int,
    rng: np.random.Generator,
    x0: np.ndarray | None = None,
) -> TuningResult:
    """Minimise the batch loss with ``method`` in at most ``budget`` evaluations.

    Parameters
    ----------
    problem : TuningProblem
    method : {"lbfgs", "random", "grid"}
    budget : int
        Loss evaluations allowed (a value-and-gradient counts as one).
    rng : numpy.random.Generator
        Samples of the random search.
    x0 : (4,) ndarray, optional
        Start (log gains); default the hand-chosen gains. The random search evaluates it first.
    """
    if method not in TUNERS:
        raise UnknownNameError("tuning method", method, TUNERS)
    if not isinstance(budget, int) or budget < 1:
        raise InvalidInputError(f"budget must be a positive int, got {budget!r}")
    start = default_log_gains() if x0 is None else np.asarray(x0, dtype=float)
    t0 = time.perf_counter()
    seen = TUNERS[method](problem, start, budget, rng)
    seconds = time.perf_counter() - t0
    losses = np.array([v for v, _ in seen])
    xs = np.array([x for _, x in seen])
    finite = np.where(np.isfinite(losses), losses, np.inf)
    best = int(np.argmin(finite))
    return TuningResult(
        method=method,
        log_gains=xs[best],
        loss=float(losses[best]),
        history=losses,
        best_history=np.minimum.accumulate(finite),
        seconds=seconds,
        evaluated=xs,
    )
