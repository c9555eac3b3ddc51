"""Plumbing of the ``tactile-opt`` command line: a parser whose errors are one line, argument
types from the shared ranges (:mod:`tactile_opt.runs.defaults`), help generated from the
registries, output paths checked before a run, and the progress bar.

Nothing here computes; :mod:`tactile_opt.cli` wires it to the subcommands.
"""

from __future__ import annotations

import argparse
import os
import sys
import tomllib
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from tactile_opt.errors import TactileOptError
from tactile_opt.runs import defaults as d

__all__ = [
    "OutputError",
    "Parser",
    "check_outputs",
    "env_name",
    "explicit_flags",
    "in_range",
    "option_pair",
    "progress_bar",
    "registry_help",
    "strategy_name",
]


class OutputError(TactileOptError, OSError):
    """An output path that cannot be written (checked before any computation)."""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown after every option's help (not for flags and unset options); epilogs
    keep their line breaks."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` that shows defaults and reports a usage error in one line
    (``tactile-opt explore: error: argument --seed: ...``), exit status 2."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> Any:  # argparse's own error() prints the usage first
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def in_range(valid: d.Range, metavar: str | None = None) -> Callable[[str], Any]:
    """An argparse ``type`` reading a number that must lie in ``valid``."""

    def parse(text: str) -> Any:
        try:
            value: Any = int(text) if valid.integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {valid}, got {text!r}") from None
        if value not in valid:
            raise argparse.ArgumentTypeError(f"must be {valid}, got {text}")
        return value

    parse.__name__ = metavar or ("integer" if valid.integer else "number")
    return parse


def env_help() -> str:
    """The help text of an environment argument (the built-ins and the fitting families)."""
    from tactile_opt.environments import ENVIRONMENTS, FITTING_FAMILIES

    return (
        f"environment: {' | '.join(ENVIRONMENTS)} (lab-tank is read as lab_tank); a fitting "
        f"family {' | '.join(FITTING_FAMILIES)} (drawn by the seed; FAMILY@DRAW fixes the "
        "draw); or FILE.toml"
    )


def env_name(text: str) -> str:
    """An argparse ``type`` for ``--env``: a built-in name (``lab-tank`` is read as
    ``lab_tank``), a fitting family (``reducer`` or ``reducer@7``) or a ``.toml`` path."""
    from tactile_opt.environments import ENVIRONMENTS, FITTING_FAMILIES
    from tactile_opt.environments.fittings import parse_fitting
    from tactile_opt.errors import TactileOptError

    if text.endswith(".toml"):
        return text
    key = text.replace("-", "_")
    if key in ENVIRONMENTS:
        return key
    try:
        drawn = parse_fitting(text)
    except TactileOptError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if drawn is None:
        valid = [*ENVIRONMENTS, *FITTING_FAMILIES, "FAMILY@DRAW", "FILE.toml"]
        raise argparse.ArgumentTypeError(
            f"unknown environment {text!r}; valid: {', '.join(valid)}"
        )
    return drawn[0] if drawn[1] is None else f"{drawn[0]}@{drawn[1]}"


def strategy_name(text: str) -> str:
    """An argparse ``type`` for ``--strategy`` (``_`` is read as ``-``)."""
    return text.replace("_", "-")


def option_pair(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` of ``--option``: the value read as a TOML value (``32``, ``0.06``,
    ``true``, ``"D"``), else kept as a string (``D``)."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key.strip(), value


def explicit_flags(parser: argparse.ArgumentParser, argv: Sequence[str]) -> set[str]:
    """The ``dest`` of every option of ``parser`` that appears in ``argv``."""
    given = {a.split("=", 1)[0] for a in argv if a.startswith("-")}
    return {a.dest for a in parser._actions if given & set(a.option_strings)}


def registry_help() -> str:
    """The epilog of ``explore``: strategies, stop rules, probers and media, from their
    registries."""
    import textwrap

    from tactile_opt.exploration.registry import STRATEGIES
    from tactile_opt.exploration.stop_rules import STOP_RULES
    from tactile_opt.runs.build import PROBERS
    from tactile_opt.sim.medium import MEDIA

    def block(title: str, items: Iterable[tuple[str, str]]) -> list[str]:
        out = [title]
        for name, text in items:
            out += textwrap.wrap(
                text, 92, initial_indent=f"  {name:12s} ", subsequent_indent=" " * 15
            )
        return [*out, ""]

    def summary(cls: type) -> str:
        first = (cls.__doc__ or "").strip().splitlines()[0]
        return first.replace(" (see the module docstring)", "")

    lines = block(
        "strategies (--strategy; their options: --list-options):",
        ((name, summary(cls)) for name, cls in STRATEGIES.items()),
    )
    lines += block("stop rules (--stop):", STOP_RULES.items())
    lines += block("probers (--prober):", ((k, v.description) for k, v in PROBERS.items()))
    media = (
        (k, f"density {m.density:g} kg/m³, viscosity {m.viscosity:g} Pa·s")
        for k, m in MEDIA.items()
    )
    lines += block("media (--medium, with --prober arm):", media)
    return "\n".join(lines)


def _writable_dir(path: Path) -> bool:
    return path.is_dir() and os.access(path, os.W_OK | os.X_OK)


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_output(flag: str, value: str, kind: str) -> None:
    """Check that ``value`` (given to ``flag``) can be written (nothing is created here).

    ``kind`` ``"file"``: not a directory, writable if it exists, its folder writable;
    ``"dir"``: not a file, writable. Missing folders are fine when the nearest existing one is
    a writable directory: the toolkit's writers create them.

    Raises
    ------
    OutputError
        In one line naming the flag and the path, before anything is computed.
    """
    p = Path(value)
    folder = p if kind == "dir" else (p.parent if str(p.parent) else Path("."))
    if kind == "file" and p.is_dir():
        raise OutputError(f"{flag} {value}: is a directory, not a file")
    if kind == "file" and p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"{flag} {value}: file is not writable")
    existing = _nearest_existing(folder)
    if not existing.is_dir():
        raise OutputError(f"{flag} {value}: {existing} is not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"{flag} {value}: directory {existing} is not writable")


def check_outputs(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Check every output path of the subcommand (``args._outputs``: dest → kind)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            sub = action.choices.get(getattr(args, action.dest, None))
            if sub is not None:
                check_outputs(sub, args)
    outputs = getattr(args, "_outputs", {})
    for a in parser._actions:
        value = getattr(args, a.dest, None)
        if a.dest in outputs and value is not None and a.option_strings:
            check_output(a.option_strings[-1], str(value), outputs[a.dest])


def progress_bar(total: int, desc: str, *, enabled: bool) -> Any:
    """A tqdm bar on stderr whose total is the touch cap, and says so (None when disabled)."""
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="touch", desc=f"{desc} (bar total = cap of {total} touches)")
