"""Environment files: TOML in, TOML out (standard library ``tomllib`` plus a small writer).

File layout (all lengths in metres, angles in radians)::

    name = "junction"
    description = "..."
    free_space = "main_bore | (lateral_bore & lateral_cut)"   # CSG expression over labels
    start = [0.0, 0.0, -0.2]                                   # initial tip position

    [workspace]                  # the arm: base pose and reach
    shoulder = [0.0, 0.0, 0.0]
    link_lengths = [0.2032, 0.1524]
    stroke_axis = [0.0, 0.0, -1.0]   # prismatic link (4-DOF field system)
    stroke = 2.6                     # 0 for the fixed 3-DOF arm
    yaw_axis = [0.0, 0.0, 1.0]

    [[surface]]                  # one table per labelled primitive
    label = "main_bore"
    kind = "cylinder"            # plane | sphere | cylinder | cone | torus | elliptic_cylinder
    point = [0.0, 0.0, 0.0]      # the constructor fields of that kind
    axis = [0.0, 0.0, 1.0]
    radius = 0.115
    wall = true                  # false for construction half-spaces
    [surface.irregular]          # optional random perturbation of the wall
    fraction = 0.01
    correlation_length = 0.05
    seed = 0

Every error names the file and the place (``surface[1] 'lateral_bore'.radius``, or the line and
column of a syntax error) and is an :class:`~tactile_opt.errors.EnvironmentFileError`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from tactile_opt.environments.environment import Environment, IrregularWall, SurfaceSpec
from tactile_opt.errors import EnvironmentFileError, TactileOptError
from tactile_opt.geometry import PRIMITIVE_KINDS, Primitive
from tactile_opt.probing.workspace import Workspace

__all__ = ["dumps", "load", "loads", "save"]

_TOP_KEYS = {"name", "description", "free_space", "start", "workspace", "surface"}
_WORKSPACE_KEYS = {f.name for f in dataclasses.fields(Workspace)}
_IRREGULAR_KEYS = {f.name for f in dataclasses.fields(IrregularWall)}


def _fields(cls: type[Primitive]) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]


def _check_keys(table: dict[str, Any], allowed: set[str], where: str, src: object) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise EnvironmentFileError(
            src, where, f"unknown key(s) {extra}; valid: {', '.join(sorted(allowed))}"
        )


def _surface(i: int, table: Any, src: object) -> SurfaceSpec:
    where = f"surface[{i}]"
    if not isinstance(table, dict):
        raise EnvironmentFileError(src, where, "must be a table ([[surface]])")
    label = table.get("label")
    if label is not None:
        where = f"surface[{i}] {label!r}"
    kind = table.get("kind")
    if label is None:
        raise EnvironmentFileError(src, where, "missing key 'label'")
    if kind is None:
        raise EnvironmentFileError(src, where, "missing key 'kind'")
    if kind not in PRIMITIVE_KINDS:
        raise EnvironmentFileError(
            src, f"{where}.kind", f"unknown kind {kind!r}; valid: {', '.join(PRIMITIVE_KINDS)}"
        )
    cls = PRIMITIVE_KINDS[kind]
    names = _fields(cls)
    _check_keys(table, {"label", "kind", "wall", "irregular", *names}, where, src)
    missing = [n for n in names if n not in table]
    if missing:
        raise EnvironmentFileError(src, where, f"missing key(s) {missing} for a {kind}")
    try:
        prim = cls(**{n: table[n] for n in names})
    except TactileOptError as exc:
        raise EnvironmentFileError(src, where, str(exc)) from None
    wall = table.get("wall", True)
    if not isinstance(wall, bool):
        raise EnvironmentFileError(src, f"{where}.wall", f"must be true or false, got {wall!r}")
    irregular = None
    if "irregular" in table:
        irr = table["irregular"]
        if not isinstance(irr, dict):
            raise EnvironmentFileError(src, f"{where}.irregular", "must be a table")
        _check_keys(irr, _IRREGULAR_KEYS, f"{where}.irregular", src)
        if "fraction" not in irr:
            raise EnvironmentFileError(src, f"{where}.irregular", "missing key 'fraction'")
        try:
            irregular = IrregularWall(**irr)
            irregular.sigma_for(prim)
        except TactileOptError as exc:
            raise EnvironmentFileError(src, f"{where}.irregular", str(exc)) from None
    try:
        return SurfaceSpec(label, prim, wall=wall, irregular=irregular)
    except TactileOptError as exc:
        raise EnvironmentFileError(src, where, str(exc)) from None


def _from_dict(data: dict[str, Any], src: object) -> Environment:
    _check_keys(data, _TOP_KEYS, "top level", src)
    for key in ("name", "free_space", "start", "workspace", "surface"):
        if key not in data:
            raise EnvironmentFileError(src, "top level", f"missing key {key!r}")
    surfaces_raw = data["surface"]
    if not isinstance(surfaces_raw, list) or not surfaces_raw:
        raise EnvironmentFileError(src, "surface", "needs at least one [[surface]] table")
    surfaces = tuple(_surface(i, t, src) for i, t in enumerate(surfaces_raw))
    ws_raw = data["workspace"]
    if not isinstance(ws_raw, dict):
        raise EnvironmentFileError(src, "workspace", "must be a table")
    _check_keys(ws_raw, _WORKSPACE_KEYS, "workspace", src)
    if "shoulder" not in ws_raw:
        raise EnvironmentFileError(src, "workspace", "missing key 'shoulder'")
    try:
        kwargs = dict(ws_raw)
        if "link_lengths" in kwargs:
            kwargs["link_lengths"] = tuple(kwargs["link_lengths"])
        workspace = Workspace(**kwargs)
    except (TactileOptError, TypeError) as exc:
        raise EnvironmentFileError(src, "workspace", str(exc)) from None
    try:
        return Environment(
            name=str(data["name"]),
            surfaces=surfaces,
            free_space=data["free_space"],
            workspace=workspace,
            start=data["start"],
            description=str(data.get("description", "")),
        )
    except TactileOptError as exc:
        raise EnvironmentFileError(src, "environment", str(exc)) from None


def loads(text: str, *, source: str = "<string>") -> Environment:
    """Parse an environment from TOML text (``source`` names it in error messages)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise EnvironmentFileError(source, "syntax", str(exc)) from None
    return _from_dict(data, source)


def load(path: str | Path) -> Environment:
    """Load an environment from a TOML file.

    Raises
    ------
    EnvironmentFileError
        If the file is missing, unreadable or malformed; the message gives the place.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise EnvironmentFileError(p, "file", f"cannot read: {exc.strerror or exc}") from None
    return loads(text, source=str(p))


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        x = float(value)
        if not math.isfinite(x):
            raise ValueError(f"cannot write non-finite {x} to TOML")
        return repr(x)
    if isinstance(value, np.ndarray | list | tuple):
        return "[" + ", ".join(_fmt(v) for v in np.asarray(value).tolist()) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def dumps(env: Environment) -> str:
    """Render an environment as TOML text that :func:`loads` reads back to an equal one."""
    lines = [
        f"name = {_fmt(env.name)}",
        f"description = {_fmt(env.description)}",
        f"free_space = {_fmt(env.free_space)}",
        f"start = {_fmt(env.start)}",
        "",
        "[workspace]",
    ]
    for f in dataclasses.fields(Workspace):
        value = getattr(env.workspace, f.name)
        if value is not None:  # optional reach limits (min_reach, max_reach) when set
            lines.append(f"{f.name} = {_fmt(value)}")
    for s in env.surfaces:
        lines += ["", "[[surface]]", f"label = {_fmt(s.label)}", f"kind = {_fmt(s.primitive.kind)}"]
        for name in _fields(type(s.primitive)):
            lines.append(f"{name} = {_fmt(getattr(s.primitive, name))}")
        lines.append(f"wall = {_fmt(s.wall)}")
        if s.irregular is not None:
            lines.append("[surface.irregular]")
            for f in dataclasses.fields(IrregularWall):
                v = getattr(s.irregular, f.name)
                if v is not None:
                    lines.append(f"{f.name} = {_fmt(v)}")
    return "\n".join(lines) + "\n"


def save(env: Environment, path: str | Path) -> Path:
    """Write ``env`` to ``path`` as TOML; returns the path."""
    from tactile_opt._io import write_text

    return write_text(path, dumps(env))
