"""The strategy registry: names to strategy classes, with helpful errors."""

from __future__ import annotations

from typing import Any

import numpy as np

from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.exploration.gpis import GpisSearch
from tactile_opt.exploration.info_gain import InfoGainSearch
from tactile_opt.exploration.searches import (
    BestConeSearch,
    RandomSearch,
    SemiRandomSearch,
    UsdSearch,
)
from tactile_opt.exploration.strategy import Strategy

__all__ = ["STRATEGIES", "make_strategy"]

#: Strategy classes by registry name.
STRATEGIES: dict[str, type[Strategy]] = {
    "usd": UsdSearch,
    "random": RandomSearch,
    "semi-random": SemiRandomSearch,
    "best-cone": BestConeSearch,
    "info-gain": InfoGainSearch,
    "gpis": GpisSearch,
}


def make_strategy(name: str | Strategy, *, rng: np.random.Generator, **options: Any) -> Strategy:
    """Build the strategy ``name`` with its ``options`` (a Strategy instance passes through).

    Raises
    ------
    UnknownNameError
        For an unknown name (the message lists the registered ones).
    InvalidInputError
        For an option the strategy does not take.
    """
    if isinstance(name, Strategy):
        return name
    key = str(name).replace("_", "-")
    if key not in STRATEGIES:
        raise UnknownNameError("strategy", name, STRATEGIES)
    try:
        return STRATEGIES[key](rng=rng, **options)
    except TypeError as exc:
        raise InvalidInputError(f"strategy {key!r}: {exc}") from None
