"""Strategy options: one frozen, validated dataclass per strategy.

Every option is declared once, with its default, its valid values and a line of help
(:func:`option`); the strategy's :meth:`~tactile_opt.exploration.Strategy.describe`, the
command line's help and the checks of a sweep's options all come from that declaration. A bad
value raises :class:`~tactile_opt.errors.OptionError` naming the strategy, the option and its
valid values; strings are never converted to numbers, nor booleans to either.

>>> from tactile_opt.exploration.gpis import GpisOptions
>>> GpisOptions.from_mapping({"n_directions": 32}).n_directions
32
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from tactile_opt.errors import InvalidInputError, OptionError
from tactile_opt.runs.defaults import Choice, Flag, Range, Valid

__all__ = [
    "ANGLE",
    "COUNT",
    "FLAG",
    "NONNEGATIVE",
    "POSITIVE",
    "Choice",
    "NoOptions",
    "StrategyOptions",
    "check_option",
    "option",
]

#: Finite and > 0 (lengths [m], weights).
POSITIVE = Range(0.0, None, lo_open=True)
#: Finite and >= 0.
NONNEGATIVE = Range(0.0, None)
#: Integers >= 1.
COUNT = Range(1, None, integer=True)
#: Integers in [0, 32] (0: off): bounded repeats of a re-solve.
REPEATS = Range(0, 32, integer=True)
#: Half-angles of cones [rad]: (0, π] (π: every direction).
ANGLE = Range(0.0, math.pi, lo_open=True)


#: ``True`` or ``False`` (never 0/1 or a string).
FLAG = Flag()


def option(default: Any, valid: Valid, doc: str) -> Any:
    """Declare a field of a :class:`StrategyOptions` dataclass.

    Parameters
    ----------
    default
        Default value.
    valid : Range, Choice or Flag
        Valid values.
    doc : str
        One line of help (units in brackets).
    """
    return field(default=default, metadata={"valid": valid, "doc": doc})


def check_option(value: Any, valid: Valid, owner: str, name: str) -> Any:
    """``value`` checked against ``valid`` (ints given for floats made floats).

    Raises
    ------
    OptionError
        ``"<owner> option <name> must be <valid>, got <value>"``.
    """
    try:
        return valid.check(value, f"{owner} option {name}")
    except InvalidInputError as exc:
        raise OptionError(owner, name, str(exc)) from None


@dataclass(frozen=True)
class StrategyOptions:
    """Base of the options dataclasses; subclasses declare fields with :func:`option`.

    Values are checked (and ints given for floats made floats) when the dataclass is built.
    """

    #: Registry name of the strategy (for messages).
    strategy: ClassVar[str] = "strategy"

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = self._normalise(f.name, getattr(self, f.name))
            checked = check_option(value, f.metadata["valid"], self.strategy, f.name)
            object.__setattr__(self, f.name, checked)

    def _normalise(self, name: str, value: Any) -> Any:
        """Map an accepted alias to its canonical value before checking (default: none)."""
        return value

    @classmethod
    def from_mapping(cls, options: Mapping[str, Any] | None) -> StrategyOptions:
        """Build from a mapping of option names (None or empty: the defaults).

        Raises
        ------
        OptionError
            For an unknown option (the message lists the valid ones) or a bad value.
        InvalidInputError
            If ``options`` is not a mapping with string keys.
        """
        if options is None:
            return cls()
        if not isinstance(options, Mapping):
            raise InvalidInputError(
                f"{cls.strategy} options must be a mapping of option names to values, "
                f"got {type(options).__name__} {options!r}"
            )
        names = cls.names()
        for key in options:
            if key not in names:
                valid = ", ".join(names) if names else "none (it takes no options)"
                raise OptionError(
                    cls.strategy, str(key), f"{cls.strategy} has no option {key!r}; valid: {valid}"
                )
        return cls(**dict(options))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def help(cls) -> Iterator[tuple[str, Any, str, str]]:
        """``(name, default, valid values, doc)`` of every option."""
        for f in dataclasses.fields(cls):
            yield f.name, f.default, str(f.metadata["valid"]), f.metadata["doc"]

    def to_dict(self) -> dict[str, Any]:
        """Every option by name (JSON- and TOML-ready)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def changed(self) -> dict[str, Any]:
        """The options that differ from their defaults (a canonical, minimal form)."""
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if getattr(self, f.name) != f.default
        }


@dataclass(frozen=True)
class NoOptions(StrategyOptions):
    """A strategy without options."""
