"""A :class:`~tactile_opt.runs.RunSpec` as TOML or JSON, and back (an equal spec).

::

    noise = 0.001
    tolerance = 0.01
    stop = "oracle"

    [environment]
    name = "generic"
    eccentricity = 0.5

    [strategy]
    name = "best-cone"

    [strategy.options]
    spacing = 0.06

Every key may be left out (its default is taken); an unknown key is a
:class:`~tactile_opt.errors.ConfigError` naming it.
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from tactile_opt.errors import ConfigError
from tactile_opt.runs.spec import RunSpec

__all__ = ["dumps_json", "dumps_toml", "load_spec", "loads_json", "loads_toml", "save_spec"]


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise ConfigError(f"cannot write {type(value).__name__} {value!r} to TOML")


def _table(lines: list[str], name: str, table: Mapping[str, Any]) -> None:
    lines += ["", f"[{name}]"]
    subtables = {k: v for k, v in table.items() if isinstance(v, Mapping)}
    lines += [f"{k} = {_value(v)}" for k, v in table.items() if k not in subtables]
    for key, sub in subtables.items():
        _table(lines, f"{name}.{key}", sub)


def dumps_toml(spec: RunSpec) -> str:
    """The TOML text of ``spec`` (every setting written out)."""
    data = spec.to_dict()
    lines = ["# a tactile-opt run spec: tactile-opt explore --spec FILE"]
    lines += [f"{k} = {_value(v)}" for k, v in data.items() if not isinstance(v, Mapping)]
    for key, table in data.items():
        if isinstance(table, Mapping):
            _table(lines, key, table)
    return "\n".join(lines) + "\n"


def loads_toml(text: str, *, source: str = "<string>") -> RunSpec:
    """The spec written in TOML ``text``.

    Raises
    ------
    ConfigError
        For a syntax error or an invalid field (named in the message, with ``source``).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    return _from(data, source)


def dumps_json(spec: RunSpec) -> str:
    """The JSON text of ``spec`` (keys sorted)."""
    return json.dumps(spec.to_dict(), sort_keys=True, indent=2)


def loads_json(text: str, *, source: str = "<string>") -> RunSpec:
    """The spec written in JSON ``text`` (see :func:`loads_toml`)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    return _from(data, source)


def _from(data: Any, source: str) -> RunSpec:
    try:
        return RunSpec.from_dict(data, source=source)
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(source) else f"{source}: {msg}") from None


def load_spec(path: str | Path) -> RunSpec:
    """Read a spec from a ``.toml`` or ``.json`` file.

    Raises
    ------
    ConfigError
        For a file that cannot be read, or any error of :func:`loads_toml`.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: cannot read run spec: {exc}") from None
    return (
        loads_json(text, source=str(p)) if p.suffix == ".json" else loads_toml(text, source=str(p))
    )


def save_spec(spec: RunSpec, path: str | Path) -> Path:
    """Write ``spec`` to ``path`` (JSON for ``.json``, else TOML), atomically; missing folders
    are created."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    text = dumps_json(spec) + "\n" if p.suffix == ".json" else dumps_toml(spec)
    tmp = p.with_name(f".{p.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(p)
    return p
