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
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tactile_opt.errors import ConfigError

__all__ = ["StudyConfig", "load_config"]

_STOP_RULES = ("oracle", "confidence")
#: Probes a case can run on: the geometric probe (exact contacts plus noise) or the MuJoCo arm.
PROBERS = ("geometric", "arm")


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


def _levels(value: Any, field: str, lo: float, hi: float, *, closed_hi: bool = False) -> tuple:
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list | tuple) or not value:
        raise ConfigError(f"StudyConfig.{field} must be a non-empty list of numbers, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ConfigError(f"StudyConfig.{field} entries must be finite numbers, got {v!r}")
        above = v > hi if closed_hi else v >= hi
        if v < lo or above:
            bound = "]" if closed_hi else ")"
            raise ConfigError(
                f"StudyConfig.{field} entries must lie in [{lo}, {hi}{bound}, got {v}"
            )
        out.append(float(v))
    if len(set(out)) != len(out):
        raise ConfigError(f"StudyConfig.{field} has duplicates: {out}")
    return tuple(out)


def _integer(value: Any, field: str, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise ConfigError(f"StudyConfig.{field} must be an integer >= {lo}, got {value!r}")
    return int(value)


def _positive(value: Any, field: str) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value <= 0:
        raise ConfigError(f"StudyConfig.{field} must be a finite number > 0, got {value!r}")
    return float(value)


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
        elliptic wall is judged against the circular cylinder of the ellipse's mean radius.
    prober : {"geometric", "arm"}
        What touches the walls: the geometric probe (default; fast) or the MuJoCo arm
        (:class:`~tactile_opt.sim.MujocoProber`: encoder-only touches of the ball tip's centre,
        judged against the walls eroded by the tip radius; much slower).
    description : str
        What the study reproduces.
    """

    name: str
    environments: tuple[str, ...]
    strategies: tuple[str, ...]
    noises: tuple[float, ...] = (0.001,)
    irregularities: tuple[float, ...] = (0.0,)
    eccentricities: tuple[float, ...] = (0.0,)
    trials: int = 20
    seed: int = 0
    tolerance: float = 0.01
    stop: str = "oracle"
    max_touches: int = 250
    max_path: float = 60.0
    correlation_length: float = 0.05
    elliptic_wall: str = "auto"
    prober: str = "geometric"
    description: str = ""

    def __post_init__(self) -> None:
        from tactile_opt.environments import ENVIRONMENTS
        from tactile_opt.exploration.registry import STRATEGIES

        name = self.name
        if not isinstance(name, str) or not name or not all(c.isalnum() or c in "-_" for c in name):
            raise ConfigError(
                f"StudyConfig.name must be a non-empty name of letters, digits, '-' and '_', "
                f"got {name!r}"
            )
        envs = _names(self.environments, "environments")
        for env in envs:
            if env.endswith(".toml"):
                if not Path(env).is_file():
                    raise ConfigError(f"StudyConfig.environments: no such file {env!r}")
            elif env.replace("-", "_") not in ENVIRONMENTS:
                raise ConfigError(
                    f"StudyConfig.environments: unknown environment {env!r}; valid: "
                    f"{', '.join(sorted(ENVIRONMENTS))}, FILE.toml"
                )
        strategies = _names(self.strategies, "strategies")
        for s in strategies:
            if s not in STRATEGIES:
                raise ConfigError(
                    f"StudyConfig.strategies: unknown strategy {s!r}; valid: "
                    f"{', '.join(sorted(STRATEGIES))}"
                )
        set_ = object.__setattr__
        set_(self, "environments", envs)
        set_(self, "strategies", strategies)
        set_(self, "noises", _levels(self.noises, "noises", 0.0, 0.05, closed_hi=True))
        set_(self, "irregularities", _levels(self.irregularities, "irregularities", 0.0, 0.5))
        set_(self, "eccentricities", _levels(self.eccentricities, "eccentricities", 0.0, 1.0))
        set_(self, "trials", _integer(self.trials, "trials", 1))
        set_(self, "seed", _integer(self.seed, "seed", 0))
        set_(self, "tolerance", _positive(self.tolerance, "tolerance"))
        if self.tolerance >= 1:
            raise ConfigError(f"StudyConfig.tolerance must be < 1, got {self.tolerance}")
        if self.stop not in _STOP_RULES:
            raise ConfigError(
                f"StudyConfig.stop: unknown stop rule {self.stop!r}; "
                f"valid: {', '.join(_STOP_RULES)}"
            )
        set_(self, "max_touches", _integer(self.max_touches, "max_touches", 1))
        set_(self, "max_path", _positive(self.max_path, "max_path"))
        set_(self, "correlation_length", _positive(self.correlation_length, "correlation_length"))
        if not isinstance(self.elliptic_wall, str) or not self.elliptic_wall:
            raise ConfigError(
                f"StudyConfig.elliptic_wall must be a wall label or 'auto', "
                f"got {self.elliptic_wall!r}"
            )
        if self.prober not in PROBERS:
            raise ConfigError(
                f"StudyConfig.prober: unknown prober {self.prober!r}; valid: {', '.join(PROBERS)}"
            )
        if not isinstance(self.description, str):
            raise ConfigError("StudyConfig.description must be a string")

    @property
    def n_cases(self) -> int:
        """Number of cases of the full product."""
        return (
            len(self.environments)
            * len(self.strategies)
            * len(self.noises)
            * len(self.irregularities)
            * len(self.eccentricities)
            * self.trials
        )

    def replace(self, **changes: Any) -> StudyConfig:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON/TOML-ready form (lists for tuples)."""
        return {
            f.name: list(v) if isinstance(v := getattr(self, f.name), tuple) else v
            for f in dataclasses.fields(self)
        }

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
