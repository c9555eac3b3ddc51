"""The mapping loop: touch → update the map → stop? → choose the next path → move.

:func:`explore` is the toolkit's main job. It reads like the paper's procedure; everything else
(strategies, the map, the probe) sits behind small interfaces, so the MuJoCo arm can replace the
geometric probe without touching the strategies.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._validation import (
    as_callable,
    as_count,
    as_instance,
    as_length,
    as_noise,
    as_options,
    as_seed,
    as_tolerance,
)
from tactile_opt.errors import ConfigError, InvalidInputError
from tactile_opt.exploration.motions import execute
from tactile_opt.exploration.record import MappedSummary, RunRecord
from tactile_opt.exploration.registry import make_strategy
from tactile_opt.exploration.stop_rules import STOP_RULES
from tactile_opt.exploration.strategy import Outcome, Strategy, View
from tactile_opt.probing.motion import MotionTimeModel
from tactile_opt.probing.protocol import Prober
from tactile_opt.runs import defaults

if TYPE_CHECKING:
    from tactile_opt.environments import Environment

__all__ = ["STOP_RULES", "explore"]

logger = logging.getLogger(__name__)


#: Consecutive paths that neither move nor touch before a run is declared stuck.
_STUCK_AFTER = 25


def explore(
    env: Environment,
    strategy: str | Strategy = defaults.STRATEGY,
    *,
    seed: int = defaults.SEED,
    noise: float = defaults.NOISE,
    tolerance: float = defaults.TOLERANCE,
    stop: str = defaults.STOP,
    prober: Prober | None = None,
    strategy_options: Mapping[str, Any] | None = None,
    sigma: float | None = None,
    max_touches: int = defaults.MAX_TOUCHES,
    max_path: float = defaults.MAX_PATH,
    max_motions: int = defaults.MAX_MOTIONS,
    timing: MotionTimeModel | None = None,
    callback: Callable[[dict[str, Any]], None] | None = None,
) -> RunRecord:
    """Map ``env`` by touch with ``strategy`` until it is identified.

    Parameters
    ----------
    env : Environment
        Where to explore (its ground truth is used only by the ``"oracle"`` stop rule and for
        evaluation).
    strategy : str or Strategy
        ``"usd"``, ``"random"``, ``"semi-random"``, ``"best-cone"`` (see
        :data:`~tactile_opt.exploration.registry.STRATEGIES`), or an instance.
    seed : int
        Seeds the probe noise and the strategy (independent streams spawned from it); an
        integer >= 0 (``None`` is refused: every run is reproducible from its record).
    noise : float
        Standard deviation of the touch error [m] (for the default geometric probe), in
        ``[0, 0.05]`` (:data:`~tactile_opt._validation.NOISE_RANGE`).
    tolerance : float
        Relative tolerance of identification (0.01: every dimension within 1 %), in ``(0, 1)``.
    stop : {"oracle", "confidence"}
        ``"oracle"``: every ground-truth wall matched within ``tolerance`` (the paper's rule);
        ``"confidence"``: every mapped primitive's simultaneous 95 % intervals within
        ``tolerance`` and the strategy judges nothing is left to explore
        (:meth:`Strategy.complete`) — what a robot without ground truth can use.
    prober : Prober, optional
        The probe (default: a :class:`~tactile_opt.probing.GeometricProbe` of ``env``).
    strategy_options : mapping, optional
        Keyword options of the strategy (e.g. ``{"spacing": 0.04}``).
    sigma : float, optional
        Noise level the map assumes [m] (default ``noise``, at least 0.1 mm).
    max_touches, max_path, max_motions : int, float, int
        Limits that end a run that does not converge [touches, m, paths].
    timing : MotionTimeModel, optional
        Converts the path into time (default 2.6 cm/s, no dwell).
    callback : callable, optional
        Called after every path with a dict of progress figures (for progress bars).

    Returns
    -------
    RunRecord

    Raises
    ------
    InvalidInputError, ConfigError, UnknownNameError
        Before any work: an argument of the wrong type (strings and booleans are never taken
        for numbers), out of its range, NaN or infinite; an unknown stop rule or strategy.
    """
    from tactile_opt.probing.probe import GeometricProbe
    from tactile_opt.segmentation import MapState, oracle_status, truth_free_status

    seed, noise, tolerance, sigma = _check_run(env, strategy, stop, seed, noise, tolerance, sigma)
    max_touches, max_path, max_motions = _check_limits(max_touches, max_path, max_motions)
    options = _check_hooks(prober, timing, callback, strategy_options)
    timing = timing or MotionTimeModel()
    probe_seed, strategy_seed = np.random.SeedSequence(seed).spawn(2)
    if prober is None:
        prober = GeometricProbe(env, rng=np.random.default_rng(probe_seed), noise=noise)
    strat = make_strategy(strategy, rng=np.random.default_rng(strategy_seed), options=options)
    world = MapState(
        sigma=sigma if sigma is not None else max(noise, defaults.MIN_SIGMA), tolerance=tolerance
    )
    truth = env.ground_truth

    cache: dict[str, Any] = {"n": -1, "ids": frozenset()}

    def identified(pid: int) -> bool:
        if stop == "confidence":
            return bool(world.is_identified(pid, tolerance))
        if cache["n"] != world.n_points:  # the oracle's verdicts change only with the map
            status = oracle_status(world, truth, tolerance)
            cache["n"] = world.n_points
            cache["ids"] = frozenset(
                d[0]
                for d in status.per_label.values()
                if d[0] is not None and all(abs(e) <= tolerance for e in d[1].values())
            )
        return pid in cache["ids"]

    def view() -> View:
        return View(world, prober.position, prober.workspace, tolerance, identified)

    def done() -> bool:
        if stop == "oracle":
            return bool(oracle_status(world, truth, tolerance).identified)
        if not truth_free_status(world, tolerance).identified:
            return False
        return bool(strat.complete(view()))

    touches, paths, compute, labels, true_points = [], [prober.position[None, :]], [], [], []
    length, motions, idle, reason, first_identified = 0.0, 0, 0, "max_motions", None
    while motions < max_motions:
        tic = time.perf_counter()
        path = strat.next_path(view())  # choose the next path
        choose = time.perf_counter() - tic
        results = execute(prober, path)  # move until a touch
        hit = results[-1] if results and results[-1].touch is not None else None
        tic = time.perf_counter()
        update = world.add(hit.touch.point) if hit is not None else None  # update the map
        strat.observe(Outcome(results, update), view())
        compute.append(choose + time.perf_counter() - tic)
        motions += 1
        moved = sum(r.length for r in results)
        length += moved
        paths.extend(r.path for r in results)
        idle = idle + 1 if (moved < 1e-9 and hit is None) else 0
        if hit is not None:
            touches.append(hit.touch.point)
            true_points.append(hit.touch.true_point)
            labels.append(hit.touch.label)
        finished = hit is not None and done()  # stop?
        if callback is not None:  # after every path, the last one included
            callback({"touches": len(touches), "path_length": length, "motions": motions})
        if finished:
            reason = "identified"
            first_identified = len(touches)
            break
        if len(touches) >= max_touches:
            reason = "max_touches"
            break
        if length >= max_path:
            reason = "max_path"
            break
        if idle >= _STUCK_AFTER:
            reason = "stuck"
            logger.warning("run stuck: %d paths without motion or touch", idle)
            break
    oracle = oracle_status(world, truth, tolerance)
    confident = truth_free_status(world, tolerance)
    # matched: the wall a primitive identifies (every error within tolerance); closest: the
    # wall the oracle paired it with, and its largest error, whether within tolerance or not
    matched: dict[int, str] = {}
    closest: dict[int, tuple[str, float]] = {}
    for label, detail in oracle.per_label.items():
        pid = detail[0] if isinstance(detail, tuple) else getattr(detail, "primitive_id", None)
        errors = detail[1] if isinstance(detail, tuple) else getattr(detail, "errors", {})
        if pid is None:
            continue
        closest[pid] = (label, max((float(e) for e in errors.values()), default=0.0))
        if all(e <= tolerance for e in errors.values()):
            matched[pid] = label
    prims = tuple(
        MappedSummary(
            id=p.id,
            kind=p.kind,
            params=p.primitive.to_params(),
            dimensions=p.primitive.dimensions(),
            std=dict(p.std),
            n_points=len(p.indices),
            covariance=None if p.covariance is None else np.asarray(p.covariance),
            relations=tuple(p.relations),
            matched_label=matched.get(p.id),
            closest_label=closest.get(p.id, (None, None))[0],
            closest_error=closest.get(p.id, (None, None))[1],
            point_indices=tuple(int(i) for i in p.indices),
        )
        for p in world.primitives
    )
    return RunRecord(
        env=env.name,
        strategy=strat.describe(),
        seed=int(seed),
        noise=float(noise),
        tolerance=float(tolerance),
        stop_rule=stop,
        identified=reason == "identified",
        oracle_identified=bool(oracle.identified),
        confidence_identified=bool(confident.identified),
        stop_reason=reason,
        touch_points=np.array(touches).reshape(-1, 3),
        true_points=np.array(true_points).reshape(-1, 3),
        touch_labels=tuple(labels),
        path=np.vstack(paths),
        path_length=length,
        motion_time=timing.time(length, len(touches)),
        compute_times=np.array(compute),
        primitives=prims,
        touches_to_identify=first_identified,
        extra={"motions": motions},
    )


def _check_run(
    env: Any, strategy: Any, stop: Any, seed: Any, noise: Any, tolerance: Any, sigma: Any
) -> tuple[int, float, float, float | None]:
    """The run's settings, checked before any work (typed errors; nothing is coerced)."""
    from tactile_opt.environments import Environment

    as_instance(env, Environment, "env", optional=False)
    if not isinstance(strategy, str | Strategy):
        raise InvalidInputError(
            f"strategy must be a strategy name or a Strategy, got {type(strategy).__name__}"
        )
    if not isinstance(stop, str) or stop not in STOP_RULES:
        raise ConfigError(f"unknown stop rule {stop!r}; valid: {', '.join(STOP_RULES)}")
    sigma = None if sigma is None else as_length(sigma, "sigma")
    return int(as_seed(seed)), as_noise(noise), as_tolerance(tolerance), sigma


def _check_limits(max_touches: Any, max_path: Any, max_motions: Any) -> tuple[int, float, int]:
    """The limits that end a run: positive integer counts and a positive length."""
    return (
        as_count(max_touches, "max_touches"),
        as_length(max_path, "max_path"),
        as_count(max_motions, "max_motions"),
    )


def _check_hooks(prober: Any, timing: Any, callback: Any, options: Any) -> dict[str, Any]:
    """The probe, timing model, callback and strategy options (returned as a dict)."""
    as_instance(prober, Prober, "prober")
    as_instance(timing, MotionTimeModel, "timing")
    as_callable(callback, "callback")
    return as_options(options, "strategy_options")
