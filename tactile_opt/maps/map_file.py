"""The map as a file: the environment TOML format plus the map's own tables.

A map file *is* an environment file (:func:`tactile_opt.environments.load` reads it, and
``tactile-opt env show map.toml`` shows it): the surfaces are the walls with their parameters,
``free_space`` the CSG expression inferred from their free sides
(:meth:`~tactile_opt.maps.fitted.FittedMap.free_space`). What the map adds the environment
loader passes over::

    [[surface]]
    label = "cylinder_0"
    kind = "cylinder"
    point = [...]                # the wall (tip-centre fit offset by the tip radius)
    axis = [...]
    radius = 0.115
    wall = true
    [surface.fit]
    n_points = 31
    side = 1                     # +1: free space inside the solid (a bore); -1: outside
    tip_params = [...]           # the tip-centre surface (to_params order)
    point_indices = [0, 3, ...]  # its touches in [map].touches
    relations = [["intersecting-cylinders", "cylinder_1"]]
    [surface.fit.std]            # one standard deviation of each named dimension
    radius = 0.0002
    [surface.fit.ci95]           # 95 % interval of each dimension, ± 1.96 σ
    radius = [0.1146, 0.1154]
    [surface.fit.ci95_simultaneous]   # simultaneous over the map's checks (Šidák)
    radius = [0.1145, 0.1155]

    [map]
    format = "tactile_opt.map/1"
    source = "explore junction / best-cone / seed 0"
    sigma = 0.001                # noise level the map assumed [m]
    tolerance = 0.01
    tip_radius = 0.0             # [m]
    touches = [[x, y, z], ...]   # measured tip-centre touches [m]
    approach = [[...], ...]      # optional: direction of travel at each touch
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt.errors import EnvironmentFileError
from tactile_opt.maps.fitted import Z95, FittedMap, MapSurface

if TYPE_CHECKING:
    from tactile_opt.environments import Environment

__all__ = ["FORMAT", "dumps_map", "load_map", "loads_map", "save_map"]

#: The map tables' format tag.
FORMAT = "tactile_opt.map/1"


def _finite(d: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in d.items() if np.all(np.isfinite(np.asarray(v, dtype=float)))}


def _fit_lines(s: MapSurface, z_sim: float) -> list[str]:
    from tactile_opt.environments.toml_io import _fmt

    lines = [
        "[surface.fit]",
        f"n_points = {int(s.n_points)}",
        f"side = {int(s.side)}",
        f"tip_params = {_fmt(np.asarray(s.tip.to_params(), dtype=float))}",
        f"point_indices = {_fmt(list(s.point_indices))}",
        "relations = [" + ", ".join(f"[{_fmt(n)}, {_fmt(p)}]" for n, p in s.relations) + "]",
    ]
    for table, values in (
        ("std", _finite(s.std)),
        ("ci95", _finite({k: list(v) for k, v in s.interval(Z95).items()})),
        ("ci95_simultaneous", _finite({k: list(v) for k, v in s.interval(z_sim).items()})),
    ):
        lines.append(f"[surface.fit.{table}]")
        lines += [f"{k} = {_fmt(v)}" for k, v in values.items()]
    return lines


def dumps_map(fitted: FittedMap, *, name: str = "map") -> str:
    """The map as TOML text (module docstring): loads back as an environment, and as the map
    with :func:`loads_map`."""
    from tactile_opt.environments.toml_io import _fmt, dumps
    from tactile_opt.segmentation import confidence_quantiles

    framed = fitted.with_frame()
    text = dumps(framed.to_environment(name))
    head, *blocks = text.split("\n[[surface]]\n")
    family = max(1, sum(1 if s.kind == "plane" else len(s.dimensions) for s in fitted.surfaces))
    z_sim = float(confidence_quantiles(0.95, family)[0])
    out = [head.rstrip("\n")]
    for s, block in zip(fitted.surfaces, blocks, strict=True):
        out += ["", "[[surface]]", block.rstrip("\n"), *_fit_lines(s, z_sim)]
    out += [
        "",
        "[map]",
        f"format = {_fmt(FORMAT)}",
        f"source = {_fmt(fitted.source)}",
        f"sigma = {_fmt(float(fitted.sigma))}",
        f"tolerance = {_fmt(float(fitted.tolerance))}",
        f"tip_radius = {_fmt(float(fitted.tip_radius))}",
        f"simultaneous_checks = {family}",
        f"touches = {_fmt(fitted.touches)}",
    ]
    approach = fitted.extra.get("approach")
    if approach is not None and len(approach) == len(fitted.touches):
        out.append(f"approach = {_fmt(np.asarray(approach, dtype=float))}")
    return "\n".join(out) + "\n"


def save_map(fitted: FittedMap, path: str | Path, *, name: str = "map") -> Path:
    """Write the map to ``path`` (atomically); returns the path."""
    from tactile_opt._io import write_text

    return write_text(path, dumps_map(fitted, name=name))


def loads_map(text: str, *, source: str = "<string>") -> tuple[Environment, FittedMap]:
    """The environment and the map of a map file's text.

    Raises
    ------
    EnvironmentFileError
        If the text is not an environment file, or has no ``[map]`` table.
    """
    from tactile_opt.environments.toml_io import loads
    from tactile_opt.geometry import primitive_from_params

    env = loads(text, source=source)
    data = tomllib.loads(text)
    meta = data.get("map")
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise EnvironmentFileError(source, "map", f"needs a [map] table with format = {FORMAT!r}")
    surfaces = []
    for spec, raw in zip(env.surfaces, data.get("surface", []), strict=True):
        fit = raw.get("fit", {})
        tip = fit.get("tip_params")
        surfaces.append(
            MapSurface(
                label=spec.label,
                wall=spec.primitive,
                tip=spec.primitive
                if tip is None
                else primitive_from_params(spec.primitive.kind, tip),
                side=int(fit.get("side", 1)),
                std={k: float(v) for k, v in fit.get("std", {}).items()},
                n_points=int(fit.get("n_points", 0)),
                point_indices=tuple(int(i) for i in fit.get("point_indices", ())),
                relations=tuple((str(n), str(p)) for n, p in fit.get("relations", ())),
            )
        )
    approach = meta.get("approach")
    fitted = FittedMap(
        tuple(surfaces),
        np.asarray(meta.get("touches", []), dtype=float).reshape(-1, 3),
        sigma=float(meta["sigma"]),
        tolerance=float(meta["tolerance"]),
        tip_radius=float(meta.get("tip_radius", 0.0)),
        source=str(meta.get("source", "")),
        workspace=env.workspace,
        start=env.start,
        extra={} if approach is None else {"approach": np.asarray(approach, dtype=float)},
    )
    return env, fitted


def load_map(path: str | Path) -> tuple[Environment, FittedMap]:
    """The environment and the map of a map file (see :func:`loads_map`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise EnvironmentFileError(p, "file", f"cannot read: {exc}") from None
    return loads_map(text, source=str(p))
