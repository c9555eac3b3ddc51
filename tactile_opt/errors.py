"""The exception hierarchy of tactile_opt.

Every error the toolkit raises on purpose derives from :class:`TactileOptError`, so a sweep can
catch one class, record the message and go on. The subclasses say *what kind* of thing went
wrong; the message says *what* and *where*. Subclasses that signal bad arguments also derive
from :class:`ValueError` so that generic callers keep working.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "ConfigError",
    "ConvergenceError",
    "DegenerateError",
    "EnvironmentFileError",
    "EnvironmentWarning",
    "InvalidInputError",
    "MissingExtraError",
    "NoContactError",
    "OptionError",
    "OutsideFreeSpaceError",
    "OutsideWorkspaceError",
    "SimulationError",
    "TactileOptError",
    "TooFewPointsError",
    "TouchLogError",
    "TouchLogWarning",
    "UnknownNameError",
]


class TactileOptError(Exception):
    """Base class of every error raised by tactile_opt."""


class InvalidInputError(TactileOptError, ValueError):
    """An argument has the wrong shape, a non-finite value or is out of its domain."""


class DegenerateError(InvalidInputError):
    """The input is valid in form but geometrically degenerate (zero-length axis, coincident or
    collinear points, an empty CSG tree, ...)."""


class TooFewPointsError(InvalidInputError):
    """Fewer points than a computation needs (e.g. fewer points than parameters in a fit)."""


class ConvergenceError(TactileOptError, RuntimeError):
    """An iterative solver did not converge (raised only in strict modes; otherwise reported in
    the result's status)."""


class NoContactError(TactileOptError, RuntimeError):
    """A probe motion ended without touching the wall where a contact was required."""


class OutsideFreeSpaceError(InvalidInputError):
    """A point that must lie in the free space of the environment lies in or on the wall."""


class UnknownNameError(InvalidInputError, KeyError):
    """A name looked up in a registry (strategy, environment, primitive kind) does not exist.

    The message lists the valid names.
    """

    def __init__(self, what: str, name: object, valid: Iterable[str]) -> None:
        self.what = what
        self.name = name
        self.valid = tuple(sorted(valid))
        super().__init__(f"unknown {what} {name!r}; valid: {', '.join(self.valid)}")

    def __str__(self) -> str:  # KeyError would quote the message otherwise
        return str(self.args[0])


class ConfigError(InvalidInputError):
    """A configuration (study config, environment description) is invalid; the message names the
    offending field."""


class EnvironmentFileError(ConfigError):
    """An environment TOML file is malformed; the message gives the file and the location
    (table / key, or line and column for syntax errors)."""

    def __init__(self, path: object, where: str, message: str) -> None:
        self.path = path
        self.where = where
        super().__init__(f"{path}: {where}: {message}")


class OptionError(ConfigError):
    """An option of a strategy or a prober is unknown or out of its range; the message names
    the strategy (or prober), the option and its valid values."""

    def __init__(self, owner: str, option: str, message: str) -> None:
        self.owner = owner
        self.option = option
        super().__init__(message)


class OutsideWorkspaceError(InvalidInputError):
    """A point that must be reachable by the arm lies outside its workspace."""


class SimulationError(TactileOptError, RuntimeError):
    """A physics simulation became unstable (non-finite state, runaway joint speeds); the
    message gives the simulated time and what blew up."""


class EnvironmentWarning(UserWarning):
    """An environment is valid but probably not what its author meant (e.g. a wall the arm
    barely reaches, which a run can hardly identify); the message names the surface."""


class MissingExtraError(TactileOptError, ImportError):
    """An optional dependency is not installed; the message names the extra that brings it
    (``pip install 'tactile_opt[html]'``)."""


class TouchLogError(InvalidInputError):
    """A touch log (CSV or ``.npy``) has a bad row: NaN, non-numeric, a duplicate or the wrong
    number of columns. ``row`` is the 1-based line of a CSV (the 0-based row of an array);
    None for an error of the whole file."""

    def __init__(self, source: object, row: int | None, message: str) -> None:
        self.source, self.row = str(source), None if row is None else int(row)
        where = "" if row is None else f" row {row}:"
        super().__init__(f"{source}:{where} {message}")


class TouchLogWarning(UserWarning):
    """Bad rows of a touch log were dropped (``skip_bad_rows``); the message names them."""
