"""The configuration of a study: which cases to run, with which run settings.

A :class:`StudyConfig` is a frozen value validated as a whole when it is built, so a sweep with a
bad setting fails before any case runs, with a :class:`~tactile_opt.errors.ConfigError` that
names the field. It is built in Python or read from TOML (:func:`load_config`); its keys are
the field names::

    name = "fig5"
    environments = ["junction", "generic"]
    strategies = ["usd", "random", "semi-random", "best-cone"]
    noises = [0.001]
    trials = 20
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tactile_opt.errors import ConfigError, TactileOptError
from tactile_opt.runs import defaults
from tactile_opt.runs.defaults import Range
from tactile_opt.runs.spec import RunSpec

__all__ = ["StudyConfig", "load_config"]

#: A strategy and one set of its options: one entry of :meth:`StudyConfig.strategy_variants`.
StrategyVariant = tuple[str, Mapping[str, Any]]


def _names(value: Any, field: str) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, list | tuple):
        raise ConfigError(f"StudyConfig.{field} must be a list of names, got {value!r}")
    if not value:
        raise ConfigError(f"StudyConfig.{field} must not be empty")
    out = []
    for v in value:
        if not isinstance(v, str) or not v:
            raise ConfigError(f"StudyConfig.{field} entries must be non-empty strings, got {v!r}")
        out.append(v)
    if len(set(out)) != len(out):
        raise ConfigError(f"StudyConfig.{field} has duplicates: {out}")
    return tuple(out)


def _levels(value: Any, field: str, valid: Range) -> tuple:
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list | tuple) or not value:
        raise ConfigError(f"StudyConfig.{field} must be a non-empty list of numbers, got {value!r}")
    out = [valid.check(v, f"StudyConfig.{field} entries", ConfigError) for v in value]
    if len(set(out)) != len(out):
        raise ConfigError(f"StudyConfig.{field} has duplicates: {out}")
    return tuple(out)


def _option_sets(value: Any, strategies: tuple[str, ...]) -> dict[str, tuple[dict, ...]]:
    """``strategy_options`` checked: per strategy a tuple of option sets (a single mapping is
    one set), each checked by the strategy's options dataclass."""
    from tactile_opt.runs.spec import StrategySpec

    if not isinstance(value, Mapping):
        raise ConfigError(
            "StudyConfig.strategy_options must map strategy names to option tables (or lists "
            f"of them), got {type(value).__name__} {value!r}"
        )
    out = {}
    for name, sets in value.items():
        if name not in strategies:
            raise ConfigError(
                f"StudyConfig.strategy_options names {name!r}, which is not in strategies "
                f"({', '.join(strategies)})"
            )
        sets = [sets] if isinstance(sets, Mapping) else sets
        if not isinstance(sets, list | tuple) or not sets:
            raise ConfigError(
                f"StudyConfig.strategy_options[{name!r}] must be an option table or a "
                f"non-empty list of them, got {sets!r}"
            )
        try:
            specs = [StrategySpec(name, options) for options in sets]
        except TactileOptError as exc:
            raise ConfigError(f"StudyConfig.strategy_options[{name!r}]: {exc}") from None
        canonical = tuple(dict(spec.options) for spec in specs)
        if len({tuple(sorted(c.items())) for c in canonical}) != len(canonical):
            raise ConfigError(f"StudyConfig.strategy_options[{name!r}] has duplicates: {sets}")
        out[name] = canonical
    return out


@dataclass(frozen=True)
class StudyConfig:
    """A study: the product of its parameter lists × ``trials``, and the settings of every run.

    Parameters
    ----------
    name : str
        Study name; the first part of every case id (letters, digits, ``-``, ``_``).
    environments : tuple of str
        Environment names (``junction``, ``generic``, ``lab_tank``) or ``.toml`` paths.
    strategies : tuple of str
        Strategy names (see :data:`~tactile_opt.exploration.STRATEGIES`).
    noises : tuple of float
        Touch noise standard deviations [m].
    irregularities : tuple of float
        Wall irregularity, standard deviation as a fraction of each curved wall's radius
        (0.01 = 1 %); 0 = ideal walls.
    eccentricities : tuple of float
        Eccentricity of the elliptic bore (0 = circular), in [0, 1).
    trials : int
        Repetitions of every parameter combination (independent seeds).
    seed : int
        Base seed: case seeds are spawned from ``numpy.random.SeedSequence(seed)``.
    tolerance : float
        Relative identification tolerance (0.01 = 1 %).
    stop : {"oracle", "confidence"}
        Stop rule of :func:`~tactile_opt.exploration.explore`.
    max_touches : int
        Touches after which a run that has not converged ends.
    max_path : float
        Path length after which a run that has not converged ends [m].
    correlation_length : float
        Correlation length of irregular walls [m].
    elliptic_wall : str
        The wall made elliptic when an eccentricity is > 0 (``"auto"``: ``main_bore`` if the
        environment has one, else its first wall, e.g. the generic shape's ``body``). A run on an
        elliptic wall is judged against the ellipse (an elliptic cylinder within tolerance, or
        the circular cylinder of its mean radius).
    prober : {"geometric", "arm"}
        What touches the walls (:data:`~tactile_opt.runs.PROBERS`): the geometric probe
        (default; fast) or the MuJoCo arm (:class:`~tactile_opt.sim.MujocoProber`:
        encoder-only touches of the ball tip's centre; the map, offset by the tip radius to the
        wall, is judged against the true walls; much slower).
    strategy_options : mapping of str to mapping or list of mappings
        Options swept per strategy: ``{"best-cone": [{"spacing": 0.06}, {"spacing": 0.1}]}``
        runs every other combination once with each option set (one set: a mapping). A
        strategy not named runs with its defaults. Options appear in the case ids
        (``best-cone[spacing=0.06]``).
    prober_options : mapping
        Options of the prober (the arm: ``medium``), the same for every case.
    max_motions : int
        Paths after which a run that has not converged ends.
    description : str
        What the study reproduces.
    """

    name: str
    environments: tuple[str, ...]
    strategies: tuple[str, ...]
    noises: tuple[float, ...] = (defaults.NOISE,)
    irregularities: tuple[float, ...] = (0.0,)
    eccentricities: tuple[float, ...] = (0.0,)
    trials: int = 20
    seed: int = defaults.SEED
    tolerance: float = defaults.TOLERANCE
    stop: str = defaults.STOP
    max_touches: int = defaults.MAX_TOUCHES
    max_path: float = defaults.MAX_PATH
    correlation_length: float = defaults.CORRELATION_LENGTH
    elliptic_wall: str = defaults.ELLIPTIC_WALL
    prober: str = defaults.PROBER
    description: str = ""
    strategy_options: Mapping[str, Any] = field(default_factory=dict)
    prober_options: Mapping[str, Any] = field(default_factory=dict)
    max_motions: int = defaults.MAX_MOTIONS

    def __post_init__(self) -> None:
        name = self.name
        if not isinstance(name, str) or not name or not all(c.isalnum() or c in "-_" for c in name):
            raise ConfigError(
                f"StudyConfig.name must be a non-empty name of letters, digits, '-' and '_', "
                f"got {name!r}"
            )
        set_ = object.__setattr__
        set_(self, "environments", self._environments())
        set_(self, "strategies", self._strategies())
        set_(self, "noises", _levels(self.noises, "noises", defaults.NOISE_RANGE))
        set_(
            self,
            "irregularities",
            _levels(self.irregularities, "irregularities", defaults.IRREGULARITY_RANGE),
        )
        set_(
            self,
            "eccentricities",
            _levels(self.eccentricities, "eccentricities", defaults.ECCENTRICITY_RANGE),
        )
        for key, valid in (
            ("trials", defaults.COUNT_RANGE),
            ("seed", defaults.SEED_RANGE),
            ("tolerance", defaults.TOLERANCE_RANGE),
            ("max_touches", defaults.COUNT_RANGE),
            ("max_motions", defaults.COUNT_RANGE),
            ("max_path", defaults.LENGTH_RANGE),
            ("correlation_length", defaults.CORRELATION_LENGTH_RANGE),
        ):
            set_(self, key, valid.check(getattr(self, key), f"StudyConfig.{key}", ConfigError))
        set_(self, "strategy_options", _option_sets(self.strategy_options, self.strategies))
        self._check_run_settings()

    def _check_run_settings(self) -> None:
        from tactile_opt.exploration.stop_rules import check_stop_rule
        from tactile_opt.runs.build import PROBERS

        try:
            check_stop_rule(self.stop)
        except ConfigError as exc:
            raise ConfigError(f"StudyConfig.stop: {exc}") from None
        if not isinstance(self.prober, str) or self.prober not in PROBERS:
            raise ConfigError(
                f"StudyConfig.prober: unknown prober {self.prober!r}; valid: {', '.join(PROBERS)}"
            )
        if not isinstance(self.elliptic_wall, str) or not self.elliptic_wall:
            raise ConfigError(
                f"StudyConfig.elliptic_wall must be a wall label or 'auto', "
                f"got {self.elliptic_wall!r}"
            )
        if not isinstance(self.description, str):
            raise ConfigError("StudyConfig.description must be a string")
        try:  # the prober's options, and the rest, checked as a run's spec
            spec = self.spec(self.environments[0], (self.strategies[0], {}), self.noises[0], 0, 0)
        except TactileOptError as exc:
            raise ConfigError(f"StudyConfig.prober_options: {exc}") from None
        object.__setattr__(self, "prober_options", dict(spec.prober.options))

    def _environments(self) -> tuple[str, ...]:
        from tactile_opt.runs.spec import EnvironmentSpec

        envs = _names(self.environments, "environments")
        try:
            return tuple(EnvironmentSpec(env).name for env in envs)
        except TactileOptError as exc:
            raise ConfigError(f"StudyConfig.environments: {exc}") from None

    def _strategies(self) -> tuple[str, ...]:
        from tactile_opt.exploration.registry import STRATEGIES

        strategies = _names(self.strategies, "strategies")
        for s in strategies:
            if s not in STRATEGIES:
                raise ConfigError(
                    f"StudyConfig.strategies: unknown strategy {s!r}; valid: "
                    f"{', '.join(sorted(STRATEGIES))}"
                )
        return strategies

    def strategy_variants(self) -> list[StrategyVariant]:
        """``(strategy, options)`` for every strategy and each of its option sets, in order
        (a strategy without ``strategy_options`` once, with ``{}``)."""
        return [
            (name, options)
            for name in self.strategies
            for options in self.strategy_options.get(name, ({},))
        ]

    def spec(
        self,
        env: str,
        strategy: StrategyVariant,
        noise: float,
        irregularity: float,
        eccentricity: float,
    ) -> RunSpec:
        """The run spec of one parameter combination of the study."""
        from tactile_opt.runs.spec import EnvironmentSpec, Limits, ProberSpec, StrategySpec

        return RunSpec(
            environment=EnvironmentSpec(
                env, irregularity, self.correlation_length, eccentricity, self.elliptic_wall
            ),
            strategy=StrategySpec(strategy[0], strategy[1]),
            prober=ProberSpec(self.prober, self.prober_options),
            noise=noise,
            tolerance=self.tolerance,
            stop=self.stop,
            limits=Limits(self.max_touches, self.max_path, self.max_motions),
        )

    @property
    def n_cases(self) -> int:
        """Number of cases of the full product."""
        return (
            len(self.environments)
            * len(self.strategy_variants())
            * len(self.noises)
            * len(self.irregularities)
            * len(self.eccentricities)
            * self.trials
        )

    def replace(self, **changes: Any) -> StudyConfig:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON/TOML-ready form (lists for tuples; option tables and ``max_motions`` only when
        they differ from their defaults)."""
        out = {
            f.name: list(v) if isinstance(v := getattr(self, f.name), tuple) else v
            for f in dataclasses.fields(self)
        }
        out["strategy_options"] = {k: list(v) for k, v in self.strategy_options.items()}
        out["prober_options"] = dict(self.prober_options)
        for key, default in (
            ("strategy_options", {}),
            ("prober_options", {}),
            ("max_motions", defaults.MAX_MOTIONS),
        ):
            if out[key] == default:
                del out[key]
        return out

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, source: str = "study config") -> StudyConfig:
        """Build from a mapping of field names (unknown or missing fields raise ConfigError)."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"{source}: expected a table of fields, got {type(data).__name__}")
        valid = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(data) - set(valid))
        if unknown:
            raise ConfigError(
                f"{source}: unknown field(s) {', '.join(unknown)}; valid: {', '.join(valid)}"
            )
        missing = [k for k in ("name", "environments", "strategies") if k not in data]
        if missing:
            raise ConfigError(f"{source}: missing field(s) {', '.join(missing)}")
        return cls(**dict(data))


def load_config(path: str | Path) -> StudyConfig:
    """Read a :class:`StudyConfig` from a TOML file (keys are the field names).

    Raises
    ------
    ConfigError
        For a missing file, a TOML syntax error or an invalid field (named in the message).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read study config: {exc.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    try:
        return StudyConfig.from_mapping(data, source=str(p))
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(str(p)) else f"{p}: {msg}") from None
