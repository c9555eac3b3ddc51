"""The mapping loop: touch → update the map → stop? → choose the next path → move.

:func:`explore` is the toolkit's main job. It reads like the paper's procedure; everything else
(strategies, the map, the probe) sits behind small interfaces, so the MuJoCo arm can replace the
geometric probe without touching the strategies.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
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
from tactile_opt.exploration.motions import can_slide, execute
from tactile_opt.exploration.record import RunRecord, summarise_map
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
    seed, noise, tolerance, sigma = _check_run(env, strategy, stop, seed, noise, tolerance, sigma)
    limits = _check_limits(max_touches, max_path, max_motions)
    options = _check_hooks(prober, timing, callback, strategy_options)
    prober, strat, judge = _setup(
        env, strategy, seed, noise, tolerance, sigma, stop, prober, options
    )
    trace = _Trace(paths=[prober.position[None, :]])
    while trace.motions < limits[2]:
        tic = time.perf_counter()
        path = strat.next_path(judge.view())  # choose the next path
        choose = time.perf_counter() - tic
        results = execute(prober, path)  # move until a touch
        hit = results[-1] if results and results[-1].touch is not None else None
        tic = time.perf_counter()
        update = judge.world.add(hit.touch.point) if hit is not None else None  # update the map
        strat.observe(Outcome(results, update), judge.view())
        trace.log(results, hit, choose + time.perf_counter() - tic)
        judge.approach = trace.approach
        finished = hit is not None and judge.done(strat)  # stop?
        if callback is not None:  # after every path, the last one included
            callback(
                {
                    "touches": len(trace.touches),
                    "path_length": trace.length,
                    "motions": trace.motions,
                }
            )
        if finished:
            trace.reason, trace.first_identified = "identified", len(trace.touches)
            break
        if trace.limit_reached(limits):
            break
    return _record(env, strat, judge, trace, seed, noise, timing or MotionTimeModel())


@dataclass
class _Trace:
    """What a run has done so far: touches, paths, costs and why it ended."""

    paths: list[Any]
    touches: list[Any] = field(default_factory=list)
    true_points: list[Any] = field(default_factory=list)
    labels: list[str | None] = field(default_factory=list)
    approach: list[Any] = field(default_factory=list)
    compute: list[float] = field(default_factory=list)
    length: float = 0.0
    motions: int = 0
    idle: int = 0
    reason: str = "max_motions"
    first_identified: int | None = None

    def log(self, results: list[Any], hit: Any, compute: float) -> None:
        """Book one executed path (``hit``: its touching result, or None)."""
        self.compute.append(compute)
        self.motions += 1
        moved = sum(r.length for r in results)
        self.length += moved
        self.paths.extend(r.path for r in results)
        self.idle = self.idle + 1 if (moved < 1e-9 and hit is None) else 0
        if hit is not None:
            self.touches.append(hit.touch.point)
            self.true_points.append(hit.touch.true_point)
            self.labels.append(hit.touch.label)
            self.approach.append(hit.touch.approach)

    def limit_reached(self, limits: tuple[int, float, int]) -> bool:
        """Whether a limit ends the run (then ``reason`` says which)."""
        if len(self.touches) >= limits[0]:
            self.reason = "max_touches"
        elif self.length >= limits[1]:
            self.reason = "max_path"
        elif self.idle >= _STUCK_AFTER:
            self.reason = "stuck"
            logger.warning("run stuck: %d paths without motion or touch", self.idle)
        else:
            return False
        return True


class _Judge:
    """The map and the verdicts on it: the oracle (the wall map against the true walls) and
    the truth-free rule; a ball tip's map is judged as the wall behind the tip centre."""

    def __init__(
        self, env: Environment, world: Any, prober: Prober, tolerance: float, stop: str
    ) -> None:
        self.world, self.prober, self.tolerance, self.stop = world, prober, tolerance, stop
        self.truth = env.ground_truth
        self.tip_radius = float(getattr(prober, "tip_radius", 0.0) or 0.0)
        self.approach: list[Any] = []
        self._cache: dict[str, Any] = {"n": -1, "ids": frozenset()}

    def walls(self) -> Any:
        """The map seen as walls (:class:`~tactile_opt.maps.wall.WallMap`)."""
        from tactile_opt.maps.wall import WallMap

        app = np.array(self.approach, dtype=float).reshape(-1, 3)
        if len(app) != self.world.n_points:
            app = None
        return WallMap.of(self.world, self.tip_radius, approach=app)

    def judged(self) -> Any:
        """What the verdicts read: the map itself for a point probe, else its walls."""
        return self.world if self.tip_radius == 0.0 else self.walls()

    def oracle(self) -> Any:
        from tactile_opt.segmentation import oracle_status

        return oracle_status(self.judged(), self.truth, self.tolerance)

    def confident(self) -> Any:
        from tactile_opt.segmentation import truth_free_status

        return truth_free_status(self.judged(), self.tolerance)

    def identified(self, pid: int) -> bool:
        if self.stop == "confidence":
            return bool(self.world.is_identified(pid, self.tolerance))
        if self._cache["n"] != self.world.n_points:  # verdicts change only with the map
            status = self.oracle()
            self._cache["n"] = self.world.n_points
            self._cache["ids"] = frozenset(
                d[0]
                for d in status.per_label.values()
                if d[0] is not None and all(abs(e) <= self.tolerance for e in d[1].values())
            )
        return pid in self._cache["ids"]

    def view(self) -> View:
        p = self.prober
        return View(
            self.world, p.position, p.workspace, self.tolerance, self.identified, can_slide(p)
        )

    def done(self, strat: Strategy) -> bool:
        if self.stop == "oracle":
            return bool(self.oracle().identified)
        if not self.confident().identified:
            return False
        return bool(strat.complete(self.view()))


def _setup(
    env: Environment,
    strategy: str | Strategy,
    seed: int,
    noise: float,
    tolerance: float,
    sigma: float | None,
    stop: str,
    prober: Prober | None,
    options: dict[str, Any],
) -> tuple[Prober, Strategy, _Judge]:
    """The probe, the strategy and the map of a run (independent streams spawned from seed)."""
    from tactile_opt.probing.probe import GeometricProbe
    from tactile_opt.segmentation import MapState

    probe_seed, strategy_seed = np.random.SeedSequence(seed).spawn(2)
    if prober is None:
        prober = GeometricProbe(env, rng=np.random.default_rng(probe_seed), noise=noise)
    strat = make_strategy(
        strategy,
        rng=np.random.default_rng(strategy_seed),
        options=options,
        truth_free=stop == "confidence",
    )
    world = MapState(
        sigma=sigma if sigma is not None else max(noise, defaults.MIN_SIGMA), tolerance=tolerance
    )
    return prober, strat, _Judge(env, world, prober, tolerance, stop)


def _verdicts(oracle: Any, tolerance: float) -> tuple[dict[int, str], dict[int, tuple[str, float]]]:
    """matched: the wall a primitive identifies (every error within tolerance); closest: the
    wall the oracle paired it with, and its largest error, whether within tolerance or not."""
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
    return matched, closest


def _record(
    env: Environment,
    strat: Strategy,
    judge: _Judge,
    trace: _Trace,
    seed: int,
    noise: float,
    timing: MotionTimeModel,
) -> RunRecord:
    """The record of a finished run: the final map as walls, with the oracle's verdicts."""
    oracle = judge.oracle()
    matched, closest = _verdicts(oracle, judge.tolerance)
    return RunRecord(
        env=env.name,
        strategy=strat.describe(),
        seed=int(seed),
        noise=float(noise),
        tolerance=float(judge.tolerance),
        stop_rule=judge.stop,
        identified=trace.reason == "identified",
        oracle_identified=bool(oracle.identified),
        confidence_identified=bool(judge.confident().identified),
        stop_reason=trace.reason,
        touch_points=np.array(trace.touches).reshape(-1, 3),
        true_points=np.array(trace.true_points).reshape(-1, 3),
        touch_labels=tuple(trace.labels),
        path=np.vstack(trace.paths),
        path_length=trace.length,
        motion_time=timing.time(trace.length, len(trace.touches)),
        compute_times=np.array(trace.compute),
        primitives=summarise_map(judge.walls(), matched, closest),
        touches_to_identify=trace.first_identified,
        extra={"motions": trace.motions, **({"tip_radius": r} if (r := judge.tip_radius) else {})},
        approach=np.array(trace.approach, dtype=float).reshape(-1, 3),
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
