"""Environments: the oil-well junction, the generic shape, the laboratory tank, user TOML files.

>>> from tactile_opt.environments import junction
>>> sorted(junction().ground_truth)
['lateral_bore', 'main_bore']
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from tactile_opt.environments.builtins import generic, junction, junction_length, lab_tank
from tactile_opt.environments.environment import Environment, IrregularWall, SurfaceSpec
from tactile_opt.environments.toml_io import dumps, load, loads, save
from tactile_opt.errors import UnknownNameError

#: Built-in environments by name (CLI spelling: ``lab-tank`` is accepted for ``lab_tank``).
ENVIRONMENTS: dict[str, Callable[[], Environment]] = {
    "junction": junction,
    "generic": generic,
    "lab_tank": lab_tank,
}


def get(name_or_path: str | Path) -> Environment:
    """A built-in environment by name, or an environment loaded from a ``.toml`` path.

    Raises
    ------
    UnknownNameError
        For an unknown name (the message lists the built-ins).
    """
    text = str(name_or_path)
    if text.endswith(".toml") or Path(text).suffix == ".toml":
        return load(text)
    key = text.replace("-", "_")
    if key not in ENVIRONMENTS:
        raise UnknownNameError("environment", text, [*ENVIRONMENTS, "FILE.toml"])
    return ENVIRONMENTS[key]()


__all__ = [
    "ENVIRONMENTS",
    "Environment",
    "IrregularWall",
    "SurfaceSpec",
    "dumps",
    "generic",
    "get",
    "junction",
    "junction_length",
    "lab_tank",
    "load",
    "loads",
    "save",
]
