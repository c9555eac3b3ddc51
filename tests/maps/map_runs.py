"""Shared runs for the map tests: one explored junction and one generic shape, made once."""

from __future__ import annotations

from functools import cache

from tactile_opt.environments import generic, junction
from tactile_opt.exploration import RunRecord, explore

#: The noise of the runs [m] (the map assumes it).
NOISE = 0.001


@cache
def mapped_run(name: str) -> RunRecord:
    """A Best Cone run of the built-in ``name`` ("junction" or "generic"), seed 0, oracle stop."""
    env = {"junction": junction, "generic": generic}[name]()
    return explore(env, "best-cone", seed=0, noise=NOISE)


def environment(name: str):
    return {"junction": junction, "generic": generic}[name]()
