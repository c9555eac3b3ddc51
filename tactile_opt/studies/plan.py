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
from tactile_opt.studies.config import StudyConfig

__all__ = ["Case", "plan"]


@dataclass(frozen=True)
class Case:
    """One run of a study: everything :func:`~tactile_opt.studies.run_case` needs.

    Parameters
    ----------
    study : str
        Name of the study it belongs to.
    env, strategy : str
        Environment and strategy names.
    noise : float
        Touch noise standard deviation [m].
    irregularity : float
        Wall irregularity, fraction of the radius (0 = ideal walls).
    eccentricity : float
        Eccentricity of the elliptic wall (0 = circular).
    trial : int
        Repetition index (from 0).
    seed : int
        The case's own seed (seeds the run; the irregular walls use a stream spawned from it).
    tolerance, stop, max_touches, max_path, correlation_length, elliptic_wall, prober
        Run settings copied from the :class:`StudyConfig`.
    """

    study: str
    env: str
    strategy: str
    noise: float
    irregularity: float
    eccentricity: float
    trial: int
    seed: int
    tolerance: float = 0.01
    stop: str = "oracle"
    max_touches: int = 250
    max_path: float = 60.0
    correlation_length: float = 0.05
    elliptic_wall: str = "auto"
    prober: str = "geometric"

    @property
    def id(self) -> str:
        """Readable, unique id of the case within a store."""
        return (
            f"{self.study}/{self.env}/{self.strategy}/noise={self.noise:g}/"
            f"irr={self.irregularity:g}/ecc={self.eccentricity:g}/trial={self.trial:02d}"
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the case's full config). ``prober`` is left out when it is the
        default ``"geometric"``, so the stored configs of geometric sweeps, which predate the
        field, still match on resume."""
        out = dataclasses.asdict(self)
        if out["prober"] == "geometric":
            del out["prober"]
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Case:
        """Inverse of :meth:`to_dict`."""
        return cls(**dict(data))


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
            config.strategies,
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
            env=env,
            strategy=strategy,
            noise=noise,
            irregularity=irr,
            eccentricity=ecc,
            trial=trial,
            seed=int(ss.generate_state(1)[0]),
            tolerance=config.tolerance,
            stop=config.stop,
            max_touches=config.max_touches,
            max_path=config.max_path,
            correlation_length=config.correlation_length,
            elliptic_wall=config.elliptic_wall,
            prober=config.prober,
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
    from tactile_opt.studies.cases import build_environment

    seen: set[tuple[str, float, float]] = set()
    for case in cases:
        key = (case.env, case.irregularity, case.eccentricity)
        if key in seen:
            continue
        seen.add(key)
        try:
            build_environment(case)
        except TactileOptError as exc:
            field = (
                "eccentricities/elliptic_wall"
                if case.eccentricity
                else "irregularities"
                if case.irregularity
                else "environments"
            )
            raise ConfigError(
                f"StudyConfig.{field}: cannot build {case.env!r} with irregularity "
                f"{case.irregularity:g} and eccentricity {case.eccentricity:g}: {exc}"
            ) from None
