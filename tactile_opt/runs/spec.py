"""What a run is: :class:`RunSpec`, a frozen, validated value with its parts.

A spec says everything a run needs except its seed: the environment (a built-in or a TOML file,
with irregular walls or an elliptic bore), the strategy and its options, the prober and its
options, the touch noise, the tolerance, the stop rule and the limits. The command line builds
one from its arguments; a study case is a spec plus its study, trial and seed. A spec converts
to a nested dict (TOML, JSON: :mod:`tactile_opt.runs.serialise`) and to the flat dict a study
stores per case (:meth:`RunSpec.to_flat`); both convert back to an equal spec.

>>> spec = RunSpec.from_flat({"env": "generic", "eccentricity": 0.5})
>>> spec.environment.eccentricity, spec.strategy.name, spec.tolerance
(0.5, 'best-cone', 0.01)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from tactile_opt.errors import ConfigError, InvalidInputError
from tactile_opt.runs import defaults as d

__all__ = ["EnvironmentSpec", "Limits", "ProberSpec", "RunSpec", "StrategySpec"]


def _name(value: Any, what: str) -> str:
    if not isinstance(value, str) or not value:
        raise ConfigError(f"{what} must be a non-empty string, got {value!r}")
    return value


def _frozen_options(value: Any, what: str) -> Mapping[str, Any]:
    if value is None:
        return MappingProxyType({})
    if not isinstance(value, Mapping):
        raise ConfigError(
            f"{what} must be a mapping of option names to values, got "
            f"{type(value).__name__} {value!r}"
        )
    bad = [k for k in value if not isinstance(k, str)]
    if bad:
        raise ConfigError(f"{what}: option names must be strings, got {bad[0]!r}")
    return MappingProxyType(dict(sorted(value.items())))


class _Options:
    """Mixin: equality and hashing of a spec part with a frozen ``options`` mapping."""

    name: str
    options: Mapping[str, Any]

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (self.name, dict(self.options)) == (other.name, dict(other.options))  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((type(self).__name__, self.name, tuple(self.options.items())))

    def __reduce__(self) -> tuple[Any, tuple[str, dict[str, Any]]]:  # a mappingproxy cannot pickle
        return (type(self), (self.name, dict(self.options)))


@dataclass(frozen=True)
class EnvironmentSpec:
    """Where a run explores.

    Parameters
    ----------
    name : str
        A built-in environment (``junction``, ``generic``, ``lab_tank``; ``lab-tank`` is
        accepted and stored as ``lab_tank``) or a path to an environment ``.toml`` file.
    irregularity : float
        Wall irregularity, standard deviation as a fraction of each curved wall's radius
        (0 = ideal walls), in [0, 0.5).
    correlation_length : float
        Correlation length of irregular walls [m].
    eccentricity : float
        Eccentricity of the elliptic bore (0 = circular), in [0, 1); the run is judged against
        the circle of the ellipse's mean radius (the original bore).
    elliptic_wall : str
        The wall made elliptic (``"auto"``: ``main_bore`` if present, else the first cylinder).
    """

    name: str = d.ENVIRONMENT
    irregularity: float = 0.0
    correlation_length: float = d.CORRELATION_LENGTH
    eccentricity: float = 0.0
    elliptic_wall: str = d.ELLIPTIC_WALL

    def __post_init__(self) -> None:
        from tactile_opt.environments import ENVIRONMENTS, FITTING_FAMILIES
        from tactile_opt.environments.fittings import parse_fitting

        name = _name(self.name, "environment")
        if name.endswith(".toml"):
            if not Path(name).is_file():
                raise ConfigError(f"no such environment file {name!r}")
        elif name.replace("-", "_") in ENVIRONMENTS:
            name = name.replace("-", "_")
        elif (drawn := parse_fitting(name)) is not None:  # a fitting family: drawn by the seed
            name = drawn[0] if drawn[1] is None else f"{drawn[0]}@{drawn[1]}"
        else:
            raise ConfigError(
                f"unknown environment {name!r}; valid: {', '.join(ENVIRONMENTS)}, "
                f"{', '.join(FITTING_FAMILIES)} (drawn by the run's seed), FAMILY@DRAW, FILE.toml"
            )
        set_ = object.__setattr__
        set_(self, "name", name)
        set_(
            self,
            "irregularity",
            d.IRREGULARITY_RANGE.check(self.irregularity, "irregularity", ConfigError),
        )
        set_(
            self,
            "correlation_length",
            d.CORRELATION_LENGTH_RANGE.check(
                self.correlation_length, "correlation_length", ConfigError
            ),
        )
        set_(
            self,
            "eccentricity",
            d.ECCENTRICITY_RANGE.check(self.eccentricity, "eccentricity", ConfigError),
        )
        set_(self, "elliptic_wall", _name(self.elliptic_wall, "elliptic_wall"))


@dataclass(frozen=True, eq=False)
class StrategySpec(_Options):
    """The strategy of a run and the options that differ from its defaults.

    Parameters
    ----------
    name : str
        Registry name (see :data:`~tactile_opt.exploration.STRATEGIES`; ``_`` is accepted for
        ``-``).
    options : mapping
        Option names to values, checked by the strategy's options dataclass; options equal to
        their defaults are dropped, so equal runs have equal specs. An option the truth-free
        stop gives another default (the strategy's ``truth_free_options``) is kept when
        given: ``coverage_mode=False`` under ``stop="confidence"`` must not become that
        stop's True.
    """

    name: str = d.STRATEGY
    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from tactile_opt.exploration.registry import strategy_class

        options = _frozen_options(self.options, "strategy options")
        cls = strategy_class(_name(self.name, "strategy"))
        object.__setattr__(self, "name", cls.name)
        checked = cls.Options.from_mapping(options)
        changed = checked.changed()
        values = checked.to_dict()
        changed.update({k: values[k] for k in options if k in cls.truth_free_options})
        object.__setattr__(self, "options", MappingProxyType(dict(sorted(changed.items()))))


@dataclass(frozen=True, eq=False)
class ProberSpec(_Options):
    """What touches the walls (see :data:`~tactile_opt.runs.PROBERS`).

    Parameters
    ----------
    name : str
        ``"geometric"`` (exact contacts plus noise) or ``"arm"`` (the MuJoCo arm).
    options : mapping
        The prober's options that differ from its defaults (the arm: ``medium``).
    """

    name: str = d.PROBER
    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from tactile_opt.runs.build import prober_kind

        options = _frozen_options(self.options, "prober options")
        kind = prober_kind(_name(self.name, "prober"))
        object.__setattr__(self, "options", MappingProxyType(kind.check(options)))


@dataclass(frozen=True)
class Limits:
    """Limits that end a run which does not converge.

    Parameters
    ----------
    max_touches : int
        Touches (>= 1).
    max_path : float
        Path length [m] (> 0).
    max_motions : int
        Paths (>= 1).
    """

    max_touches: int = d.MAX_TOUCHES
    max_path: float = d.MAX_PATH
    max_motions: int = d.MAX_MOTIONS

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "max_touches", d.COUNT_RANGE.check(self.max_touches, "max_touches", ConfigError))
        set_(self, "max_path", d.LENGTH_RANGE.check(self.max_path, "max_path", ConfigError))
        set_(self, "max_motions", d.COUNT_RANGE.check(self.max_motions, "max_motions", ConfigError))


#: Keys of the flat form, by part (the study store's columns of a case config).
_FLAT_ENV = {
    "env": "name",
    "irregularity": "irregularity",
    "correlation_length": "correlation_length",
    "eccentricity": "eccentricity",
    "elliptic_wall": "elliptic_wall",
}
_FLAT_LIMITS = ("max_touches", "max_path", "max_motions")
_FLAT_TOP = ("noise", "tolerance", "stop")
FLAT_KEYS = (
    *_FLAT_ENV,
    "strategy",
    "strategy_options",
    "prober",
    "prober_options",
    *_FLAT_TOP,
    *_FLAT_LIMITS,
)


@dataclass(frozen=True)
class RunSpec:
    """Everything a run needs but its seed.

    Parameters
    ----------
    environment : EnvironmentSpec
    strategy : StrategySpec
    prober : ProberSpec
    noise : float
        Touch noise, standard deviation [m], in [0, 0.05].
    tolerance : float
        Relative identification tolerance, in (0, 1) (0.01: every dimension within 1 %).
    stop : str
        Stop rule (see :data:`~tactile_opt.exploration.STOP_RULES`).
    limits : Limits

    Raises
    ------
    ConfigError
        Naming the field, for any value out of its range (see :mod:`tactile_opt.runs.defaults`).
    """

    environment: EnvironmentSpec = field(default_factory=EnvironmentSpec)
    strategy: StrategySpec = field(default_factory=StrategySpec)
    prober: ProberSpec = field(default_factory=ProberSpec)
    noise: float = d.NOISE
    tolerance: float = d.TOLERANCE
    stop: str = d.STOP
    limits: Limits = field(default_factory=Limits)

    def __post_init__(self) -> None:
        from tactile_opt.exploration.stop_rules import check_stop_rule

        for name, cls in (
            ("environment", EnvironmentSpec),
            ("strategy", StrategySpec),
            ("prober", ProberSpec),
            ("limits", Limits),
        ):
            if not isinstance(getattr(self, name), cls):
                raise ConfigError(
                    f"RunSpec.{name} must be a {cls.__name__}, got {getattr(self, name)!r}"
                )
        set_ = object.__setattr__
        set_(self, "noise", d.NOISE_RANGE.check(self.noise, "noise", ConfigError))
        set_(self, "tolerance", d.TOLERANCE_RANGE.check(self.tolerance, "tolerance", ConfigError))
        set_(self, "stop", check_stop_rule(self.stop))

    def replace(self, **flat: Any) -> RunSpec:
        """A copy with fields of the flat form changed (e.g. ``eccentricity=0.0``)."""
        return RunSpec.from_flat({**self.to_flat(), **flat})

    # -- conversions -----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The nested form (TOML and JSON): top-level settings and one table per part."""
        return {
            "noise": self.noise,
            "tolerance": self.tolerance,
            "stop": self.stop,
            "environment": dataclasses.asdict(self.environment),
            "strategy": {"name": self.strategy.name, "options": dict(self.strategy.options)},
            "prober": {"name": self.prober.name, "options": dict(self.prober.options)},
            "limits": dataclasses.asdict(self.limits),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str = "run spec") -> RunSpec:
        """Inverse of :meth:`to_dict`; missing keys take their defaults.

        Raises
        ------
        ConfigError
            For an unknown key (the message lists the valid ones) or a bad value.
        """
        data = _table(
            data,
            source,
            {"noise", "tolerance", "stop", "environment", "strategy", "prober", "limits"},
        )
        parts: dict[str, Any] = {k: data[k] for k in ("noise", "tolerance", "stop") if k in data}
        env_keys = {f.name for f in dataclasses.fields(EnvironmentSpec)}
        lim_keys = {f.name for f in dataclasses.fields(Limits)}
        part_classes = {
            "environment": (EnvironmentSpec, env_keys),
            "strategy": (StrategySpec, {"name", "options"}),
            "prober": (ProberSpec, {"name", "options"}),
            "limits": (Limits, lim_keys),
        }
        for key, (part, keys) in part_classes.items():
            if key in data:
                parts[key] = part(**_table(data[key], f"{source}: [{key}]", keys))
        return cls(**parts)

    def to_flat(self) -> dict[str, Any]:
        """The flat form: one key per setting (:data:`FLAT_KEYS`), as a study stores a case."""
        env = self.environment
        return {
            **{key: getattr(env, attr) for key, attr in _FLAT_ENV.items()},
            "strategy": self.strategy.name,
            "strategy_options": dict(self.strategy.options),
            "prober": self.prober.name,
            "prober_options": dict(self.prober.options),
            **{key: getattr(self, key) for key in _FLAT_TOP},
            **{key: getattr(self.limits, key) for key in _FLAT_LIMITS},
        }

    @classmethod
    def from_flat(cls, data: Mapping[str, Any], *, source: str = "run spec") -> RunSpec:
        """Inverse of :meth:`to_flat`; missing keys take their defaults.

        Raises
        ------
        ConfigError
            For an unknown key (the message lists the valid ones) or a bad value.
        """
        data = _table(data, source, set(FLAT_KEYS))
        env = {attr: data[key] for key, attr in _FLAT_ENV.items() if key in data}
        limits = {key: data[key] for key in _FLAT_LIMITS if key in data}
        return cls(
            environment=EnvironmentSpec(**env),
            strategy=StrategySpec(data.get("strategy", d.STRATEGY), data.get("strategy_options")),
            prober=ProberSpec(data.get("prober", d.PROBER), data.get("prober_options")),
            **{key: data[key] for key in _FLAT_TOP if key in data},
            limits=Limits(**limits),
        )


def _table(data: Any, source: str, valid: set[str]) -> dict[str, Any]:
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: expected a table of fields, got {type(data).__name__}")
    unknown = sorted(str(k) for k in data if k not in valid)
    if unknown:
        raise ConfigError(
            f"{source}: unknown field(s) {', '.join(unknown)}; valid: {', '.join(sorted(valid))}"
        )
    return dict(data)


def check_spec(value: Any) -> RunSpec:
    """``value`` if it is a :class:`RunSpec` (else :class:`InvalidInputError`)."""
    if not isinstance(value, RunSpec):
        raise InvalidInputError(f"expected a RunSpec, got {type(value).__name__}")
    return value
