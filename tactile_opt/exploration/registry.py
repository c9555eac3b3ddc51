"""The strategy registry: names to strategy classes, with helpful errors."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.exploration.gpis import GpisSearch
from tactile_opt.exploration.info_gain import InfoGainSearch
from tactile_opt.exploration.options import StrategyOptions
from tactile_opt.exploration.searches import (
    BestConeSearch,
    RandomSearch,
    SemiRandomSearch,
    UsdSearch,
)
from tactile_opt.exploration.strategy import Strategy

__all__ = ["STRATEGIES", "make_strategy", "strategy_class", "strategy_options"]

#: Strategy classes by registry name.
STRATEGIES: dict[str, type[Strategy]] = {
    "usd": UsdSearch,
    "random": RandomSearch,
    "semi-random": SemiRandomSearch,
    "best-cone": BestConeSearch,
    "info-gain": InfoGainSearch,
    "gpis": GpisSearch,
}


def make_strategy(
    name: str | Strategy,
    *,
    rng: np.random.Generator,
    options: Mapping[str, Any] | None = None,
    truth_free: bool = False,
    **more: Any,
) -> Strategy:
    """Build the strategy ``name`` with its ``options`` (a Strategy instance passes through).

    Parameters
    ----------
    name : str or Strategy
        Registry name (``_`` is accepted for ``-``) or an instance.
    rng : numpy.random.Generator
        The strategy's random stream.
    options : mapping, optional
        Option names to values (see :func:`strategy_options`); ``**more`` adds to them.
    truth_free : bool, default False
        The run stops by the truth-free rule: the strategy's
        :attr:`~tactile_opt.exploration.strategy.Strategy.truth_free_options` are its defaults
        (``options`` win over them).

    Raises
    ------
    UnknownNameError
        For an unknown name (the message lists the registered ones).
    OptionError
        For an option the strategy does not take, or a value out of its range.
    InvalidInputError
        If ``options`` is not a mapping, or options are given with a Strategy instance.
    """
    merged = _merged(options, more)
    if isinstance(name, Strategy):
        if merged:
            raise InvalidInputError(
                f"strategy options {sorted(merged)} apply to a strategy given by name, not to "
                f"an instance of {type(name).__name__}"
            )
        return name
    cls = strategy_class(name)
    if truth_free:
        merged = {**cls.truth_free_options, **merged}
    return cls(rng=rng, **merged)


def strategy_class(name: str) -> type[Strategy]:
    """The class registered as ``name`` (``_`` accepted for ``-``).

    Raises
    ------
    UnknownNameError
        For an unknown name (the message lists the registered ones).
    """
    key = name.replace("_", "-") if isinstance(name, str) else None
    if key not in STRATEGIES:
        raise UnknownNameError("strategy", name, STRATEGIES)
    return STRATEGIES[key]


def strategy_options(name: str, options: Mapping[str, Any] | None = None) -> StrategyOptions:
    """The validated options of strategy ``name`` (the defaults for those not given).

    Raises
    ------
    UnknownNameError, OptionError, InvalidInputError
        As :func:`make_strategy`.
    """
    return strategy_class(name).Options.from_mapping(options)


def _merged(options: Mapping[str, Any] | None, more: Mapping[str, Any]) -> dict[str, Any]:
    if options is None:
        return dict(more)
    if not isinstance(options, Mapping):
        raise InvalidInputError(
            f"strategy options must be a mapping of option names to values, got "
            f"{type(options).__name__} {options!r}"
        )
    bad = [k for k in options if not isinstance(k, str)]
    if bad:
        raise InvalidInputError(f"strategy option names must be strings, got {bad[0]!r}")
    return {**options, **more}
