"""Environments: the oil-well junction, the generic shape, the laboratory tank, a library of pipe
fittings drawn with random dimensions, and user TOML files.

>>> from tactile_opt.environments import junction
>>> sorted(junction().ground_truth)
['lateral_bore', 'main_bore']
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from tactile_opt.environments.builtins import generic, junction, junction_length, lab_tank
from tactile_opt.environments.chains import Bend, Straight, Taper, chain_surfaces
from tactile_opt.environments.checks import (
    MIN_REACH_FRACTION,
    ReachReport,
    check_environment,
    probe_hits,
    reach_report,
)
from tactile_opt.environments.describe import describe
from tactile_opt.environments.environment import Environment, IrregularWall, SurfaceSpec
from tactile_opt.environments.fittings import FITTING_FAMILIES, fitting, parse_fitting
from tactile_opt.environments.sections import AngularSection, AxialSection
from tactile_opt.environments.toml_io import dumps, load, loads, save
from tactile_opt.errors import UnknownNameError

#: Built-in environments by name (CLI spelling: ``lab-tank`` is accepted for ``lab_tank``).
ENVIRONMENTS: dict[str, Callable[[], Environment]] = {
    "junction": junction,
    "generic": generic,
    "lab_tank": lab_tank,
}


def get(name_or_path: str | Path, *, seed: int | None = None) -> Environment:
    """A built-in environment by name, a fitting drawn from its family, or a ``.toml`` file.

    Parameters
    ----------
    name_or_path : str or Path
        A key of :data:`ENVIRONMENTS`; a fitting family (``"reducer"``, drawn with ``seed``,
        default 0) or one draw of it (``"reducer@7"``); or a path ending in ``.toml``.
    seed : int, optional
        The draw of a fitting family named without ``@`` (ignored otherwise).

    Raises
    ------
    UnknownNameError
        For an unknown name (the message lists the built-ins and the fitting families).
    """
    text = str(name_or_path)
    if text.endswith(".toml") or Path(text).suffix == ".toml":
        return load(text)
    key = text.replace("-", "_")
    if key in ENVIRONMENTS:
        return ENVIRONMENTS[key]()
    drawn = parse_fitting(text)
    if drawn is None:
        valid = [*ENVIRONMENTS, *FITTING_FAMILIES, "FAMILY@SEED", "FILE.toml"]
        raise UnknownNameError("environment", text, valid)
    family, fixed = drawn
    return fitting(family, fixed if fixed is not None else (0 if seed is None else seed))


__all__ = [
    "ENVIRONMENTS",
    "FITTING_FAMILIES",
    "MIN_REACH_FRACTION",
    "AngularSection",
    "AxialSection",
    "Bend",
    "Environment",
    "IrregularWall",
    "ReachReport",
    "Straight",
    "SurfaceSpec",
    "Taper",
    "chain_surfaces",
    "check_environment",
    "describe",
    "dumps",
    "fitting",
    "generic",
    "get",
    "junction",
    "junction_length",
    "lab_tank",
    "load",
    "loads",
    "probe_hits",
    "reach_report",
    "save",
]
