"""The plan of a study: the product of its parameter lists, one :class:`Case` per run.

Every case has a readable id (``fig5/junction/best-cone/noise=0.001/irr=0/ecc=0/trial=07``)
and its own seed, spawned from the study's base seed: ``SeedSequence(seed).spawn(n)`` gives one
stream per parameter combination, and each stream spawns one child per trial. A case's result
depends on the case alone, not on which worker ran it or in which order, and raising ``trials``
later keeps the seeds of the trials already run (so ``--resume`` extends a study).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from tactile_opt.errors import ConfigError, TactileOptError
from tactile_opt.runs import defaults
from tactile_opt.runs.build import build_environment
from tactile_opt.runs.spec import FLAT_KEYS, RunSpec
from tactile_opt.studies.config import StudyConfig

__all__ = ["Case", "plan"]


#: Keys of the flat case config left out while at their defaults, so the stored configs of
#: sweeps that predate them still match on resume.
_OMIT_AT_DEFAULT = {
    "strategy_options": {},
    "prober": "geometric",
    "prober_options": {},
    "max_motions": defaults.MAX_MOTIONS,
}


@dataclass(frozen=True)
class Case:
    """One run of a study: a :class:`~tactile_opt.runs.RunSpec` plus its study, trial and seed.

    Parameters
    ----------
    study : str
        Name of the study it belongs to.
    trial : int
        Repetition index (from 0).
    seed : int
        The case's own seed (seeds the run; the irregular walls and the arm use streams spawned
        from it, see :mod:`tactile_opt.runs.build`).
    spec : RunSpec
        The run.

    The spec's settings read as attributes of the case (``case.env``, ``case.strategy``,
    ``case.noise``, ``case.irregularity``, ``case.eccentricity``, ``case.prober`` ..., the keys
    of :meth:`RunSpec.to_flat`).
    """

    study: str
    trial: int
    seed: int
    spec: RunSpec

    def __post_init__(self) -> None:
        if not isinstance(self.spec, RunSpec):
            raise ConfigError(f"Case.spec must be a RunSpec, got {type(self.spec).__name__}")
        for key in ("trial", "seed"):
            value = defaults.SEED_RANGE.check(getattr(self, key), f"Case.{key}", ConfigError)
            object.__setattr__(self, key, value)

    def __getattr__(self, name: str) -> Any:
        if name in FLAT_KEYS:
            return self.spec.to_flat()[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def id(self) -> str:
        """Readable, unique id of the case within a store (a strategy's options, if any, in
        brackets after its name)."""
        flat = self.spec.to_flat()
        options = ",".join(f"{k}={_fmt(v)}" for k, v in flat["strategy_options"].items())
        strategy = f"{flat['strategy']}[{options}]" if options else flat["strategy"]
        return (
            f"{self.study}/{flat['env']}/{strategy}/noise={flat['noise']:g}/"
            f"irr={flat['irregularity']:g}/ecc={flat['eccentricity']:g}/trial={self.trial:02d}"
        )

    def replace(self, **flat: Any) -> Case:
        """A copy with settings of the flat form changed (e.g. ``prober="geometric"``)."""
        return dataclasses.replace(self, spec=self.spec.replace(**flat))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready flat form: study, trial, seed and the spec's :meth:`RunSpec.to_flat`
        (the case's full config). Settings newer than the store's first sweeps (strategy and
        prober options, the prober, ``max_motions``) are left out at their defaults."""
        out: dict[str, Any] = {"study": self.study, "trial": self.trial, "seed": self.seed}
        for key, value in self.spec.to_flat().items():
            if key not in _OMIT_AT_DEFAULT or value != _OMIT_AT_DEFAULT[key]:
                out[key] = value
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Case:
        """Inverse of :meth:`to_dict`."""
        flat = dict(data)
        try:
            study, trial, seed = flat.pop("study"), flat.pop("trial"), flat.pop("seed")
        except KeyError as exc:
            raise ConfigError(f"case config: missing field {exc.args[0]!r}") from None
        return cls(study, trial, seed, RunSpec.from_flat(flat, source="case config"))


def _fmt(value: Any) -> str:
    """An option value in a case id (``0.06``, ``true``, ``D``)."""
    if isinstance(value, bool):
        return str(value).lower()
    return f"{value:g}" if isinstance(value, float) else str(value)


def plan(config: StudyConfig, *, check: bool = True) -> tuple[Case, ...]:
    """The cases of ``config``, in a fixed order (environment, strategy, noise, irregularity,
    eccentricity, trial).

    Parameters
    ----------
    config : StudyConfig
    check : bool
        Build every environment variant once (cheap) so that, e.g., an eccentricity on an
        environment without a cylinder fails here, before any case runs.

    Raises
    ------
    ConfigError
        For case ids that collide, or an environment variant that cannot be built (the message
        names the field).
    """
    if not isinstance(config, StudyConfig):
        raise ConfigError(f"plan needs a StudyConfig, got {type(config).__name__}")
    combos = list(
        itertools.product(
            config.environments,
            config.strategy_variants(),
            config.noises,
            config.irregularities,
            config.eccentricities,
        )
    )
    # one child per parameter combination, one grandchild per trial: more trials later keep
    # the seeds (and so the stored results) of the earlier ones
    streams = np.random.SeedSequence(config.seed).spawn(len(combos))
    cases = tuple(
        Case(
            study=config.name,
            trial=trial,
            seed=int(ss.generate_state(1)[0]),
            spec=config.spec(env, strategy, noise, irr, ecc),
        )
        for (env, strategy, noise, irr, ecc), stream in zip(combos, streams, strict=True)
        for trial, ss in enumerate(stream.spawn(config.trials))
    )
    ids = [c.id for c in cases]
    if len(set(ids)) != len(ids):
        dupes = sorted({i for i in ids if ids.count(i) > 1})
        raise ConfigError(f"StudyConfig: levels too close to tell apart in case ids: {dupes[:3]}")
    if check:
        _check_variants(cases)
    return cases


def _check_variants(cases: tuple[Case, ...]) -> None:
    seen: set[tuple[str, float, float]] = set()
    for case in cases:
        env = case.spec.environment
        key = (env.name, env.irregularity, env.eccentricity)
        if key in seen:
            continue
        seen.add(key)
        try:
            build_environment(env, case.seed)
        except TactileOptError as exc:
            field = (
                "eccentricities/elliptic_wall"
                if env.eccentricity
                else "irregularities"
                if env.irregularity
                else "environments"
            )
            raise ConfigError(
                f"StudyConfig.{field}: cannot build {env.name!r} with irregularity "
                f"{env.irregularity:g} and eccentricity {env.eccentricity:g}: {exc}"
            ) from None
