"""One front door for a run: a :class:`RunSpec` in, a :class:`~tactile_opt.exploration.RunRecord`
out, the same from the command line and from a study.

- :mod:`~tactile_opt.runs.defaults`: every default and valid range, in one place;
- :mod:`~tactile_opt.runs.spec`: :class:`RunSpec` and its parts;
- :mod:`~tactile_opt.runs.serialise`: TOML and JSON;
- :mod:`~tactile_opt.runs.build`: environment, judged truth, map σ and prober from a spec, and
  the prober registry :data:`PROBERS`;
- :mod:`~tactile_opt.runs.execution`: :func:`run` and :func:`execute`.

>>> from tactile_opt.runs import RunSpec, StrategySpec
>>> RunSpec(strategy=StrategySpec("usd")).to_flat()["strategy"]
'usd'

The builders import the environments and the exploration lazily, so that
:mod:`tactile_opt.exploration` may use :mod:`~tactile_opt.runs.defaults`.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from tactile_opt.runs import defaults
from tactile_opt.runs.spec import EnvironmentSpec, Limits, ProberSpec, RunSpec, StrategySpec

__all__ = [
    "PROBERS",
    "Built",
    "EnvironmentSpec",
    "Limits",
    "ProberSpec",
    "RunOutcome",
    "RunSpec",
    "StrategySpec",
    "build_run",
    "defaults",
    "dumps_toml",
    "execute",
    "load_spec",
    "loads_toml",
    "run",
    "save_spec",
]

#: Names loaded on first use, by module (PEP 562).
_LAZY = {
    "PROBERS": "build",
    "Built": "build",
    "build_run": "build",
    "RunOutcome": "execution",
    "execute": "execution",
    "run": "execution",
    "dumps_toml": "serialise",
    "loads_toml": "serialise",
    "load_spec": "serialise",
    "save_spec": "serialise",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(f"tactile_opt.runs.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'tactile_opt.runs' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
