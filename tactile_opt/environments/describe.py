"""Everything an environment says, as plain values and as text (``tactile-opt env show``).

:func:`describe` lists every parameter of every surface with its unit — positions [m], unit
directions (an axis, a plane's normal, an ellipse's major direction), lengths [m] and angles
[rad] with degrees beside them — its section, its role (wall or construction), the arm and
the reachable fraction of each wall (:func:`~tactile_opt.environments.checks.reach_report`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from tactile_opt.environments.checks import MIN_REACH_FRACTION, reach_report
from tactile_opt.environments.environment import Environment, SurfaceSpec
from tactile_opt.environments.sections import AngularSection, AxialSection
from tactile_opt.geometry import Cone

__all__ = ["catalogue", "describe", "render", "render_catalogue"]

_DIRECTIONS = {"axis", "normal", "major_direction", "minor_direction", "reference"}


def _unit(name: str, value: Any) -> str:
    if "angle" in name:
        return "rad"
    if name in _DIRECTIONS:
        return "unit"
    return "m"


def _param(name: str, value: Any) -> dict[str, Any]:
    arr = np.asarray(value, dtype=float)
    out: dict[str, Any] = {"name": name, "value": arr.tolist(), "unit": _unit(name, value)}
    if out["unit"] == "rad":
        out["degrees"] = float(np.degrees(arr))
    return out


def _section(spec: SurfaceSpec) -> dict[str, Any] | None:
    sec = spec.section
    if sec is None:
        return None
    keys = sec.keys(spec.primitive)
    if isinstance(sec, AngularSection):
        a0, a1 = keys["angle_range"]  # type: ignore[misc]
        return {
            "angle_range_rad": [a0, a1],
            "angle_range_deg": [math.degrees(a0), math.degrees(a1)],
            "reference": keys["reference"],
            "cuts": list(spec.cap_labels()),
        }
    assert isinstance(sec, AxialSection)
    out: dict[str, Any] = {
        "start_m": keys.get("start"),
        "end_m": keys.get("end"),
        "cuts": list(spec.cap_labels()),
    }
    if isinstance(spec.primitive, Cone):  # the bore radius at each cut
        tan = math.tan(spec.primitive.half_angle)
        out["radii_m"] = [None if h is None else h * tan for h in (out["start_m"], out["end_m"])]
    return out


def _surface(spec: SurfaceSpec, fractions: dict[str, float]) -> dict[str, Any]:
    prim = spec.primitive
    params = [_param(f.name, getattr(prim, f.name)) for f in dataclasses.fields(prim)]
    dims = prim.dimensions()
    if hasattr(prim, "semi_major") and hasattr(prim, "semi_minor"):
        mean = 0.5 * (prim.semi_major + prim.semi_minor)
        dims = {**dims, "ovality": (prim.semi_major - prim.semi_minor) / mean}
    out = {
        "label": spec.label,
        "kind": prim.kind,
        "role": "wall" if spec.wall else "construction",
        "parameters": params,
        "dimensions": dims,
        "section": _section(spec),
        "irregular": None if spec.irregular is None else dataclasses.asdict(spec.irregular),
    }
    if spec.wall:
        out["reachable_fraction"] = fractions.get(spec.label)
    return out


def describe(env: Environment, *, n_paths: int = 2000, seed: int = 0) -> dict[str, Any]:
    """A JSON-ready description of ``env`` (see the module docstring)."""
    report = reach_report(env, n_paths=n_paths, seed=seed)
    ws = env.workspace
    arm = {f.name: getattr(ws, f.name) for f in dataclasses.fields(ws)}
    arm = {k: (np.asarray(v).tolist() if v is not None else None) for k, v in arm.items()}
    arm["reach_m"] = [ws.inner_radius, ws.outer_radius]
    return {
        "name": env.name,
        "description": env.description,
        "free_space": env.free_space,
        "start": env.start.tolist(),
        "workspace": arm,
        "surfaces": [_surface(s, report.walls) for s in env.surfaces],
        "reach": report.to_dict() | {"threshold": MIN_REACH_FRACTION},
    }


def _fmt(value: Any) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(f"{v + 0.0:.6g}" for v in value) + "]"
    return f"{value:.6g}"


def _surface_lines(s: dict[str, Any]) -> list[str]:
    frac = s.get("reachable_fraction")
    reach = "" if frac is None else f"  reachable {100 * frac:.1f} %"
    lines = [f"  {s['label']:14s} {s['kind']:18s} {s['role']:12s}{reach}"]
    for p in s["parameters"]:
        unit = "" if p["unit"] == "unit" else f" {p['unit']}"
        deg = f" ({p['degrees']:.4g} deg)" if "degrees" in p else ""
        lines.append(f"      {p['name']:16s} {_fmt(p['value'])}{unit}{deg}")
    extra = {k: v for k, v in s["dimensions"].items() if k == "ovality"}
    for k, v in extra.items():
        lines.append(f"      {k:16s} {100 * v:.3g} %")
    sec = s["section"]
    if sec is not None:
        if "angle_range_rad" in sec:
            a0, a1 = sec["angle_range_rad"]
            d0, d1 = sec["angle_range_deg"]
            lines.append(
                f"      section          angles {a0:.6g} .. {a1:.6g} rad ({d0:.4g} .. {d1:.4g} "
                f"deg) from {_fmt(sec['reference'])}"
            )
        else:
            ends = ["open" if v is None else f"{v:.6g} m" for v in (sec["start_m"], sec["end_m"])]
            radii = sec.get("radii_m")
            at = ""
            if radii:
                at = " (radius " + " .. ".join("-" if r is None else f"{r:.4g}" for r in radii)
                at += " m)"
            lines.append(f"      section          {ends[0]} .. {ends[1]} along the axis{at}")
        lines.append(f"      cuts             {', '.join(sec['cuts'])} (construction)")
    if s["irregular"] is not None:
        lines.append(f"      irregular        {s['irregular']}")
    return lines


def render(info: dict[str, Any]) -> str:
    """The text of ``tactile-opt env show`` for a :func:`describe` result."""
    ws = info["workspace"]
    lines = [f"{info['name']}: {info['description']}", f"free space = {info['free_space']}"]
    lines.append("surfaces:")
    for s in info["surfaces"]:
        lines += _surface_lines(s)
    lines.append(
        f"arm: shoulder {_fmt(ws['shoulder'])} m, reach {ws['reach_m'][0]:.4f}-"
        f"{ws['reach_m'][1]:.4f} m, stroke {ws['stroke']:.4g} m along {_fmt(ws['stroke_axis'])}, "
        f"yaw axis {_fmt(ws['yaw_axis'])}; tip starts at {_fmt(info['start'])} m"
    )
    rep = info["reach"]
    walls = ", ".join(f"{k} {100 * v:.1f} %" for k, v in rep["walls"].items())
    lines.append(
        f"reachable fractions (share of {rep['n_paths']} random probe paths from the workspace "
        f"ending on each wall; warning under {100 * rep['threshold']:g} %): {walls}; "
        f"no contact {100 * rep['no_contact']:.1f} %"
    )
    leaks = {k: v for k, v in rep["construction"].items() if v > 0}
    if leaks:
        lines.append(f"construction surfaces touched (an error): {leaks}")
    return "\n".join(lines)


def catalogue() -> list[dict[str, str]]:
    """Every named environment: the built-ins, and each fitting family (described by its
    draw 0), as ``{"name", "kind", "description"}`` rows."""
    from tactile_opt.environments import ENVIRONMENTS, FITTING_FAMILIES, fitting

    rows = [
        {"name": name, "kind": "builtin", "description": factory().description}
        for name, factory in ENVIRONMENTS.items()
    ]
    rows += [
        {"name": name, "kind": "fitting family", "description": fitting(name, 0).description}
        for name in FITTING_FAMILIES
    ]
    return rows


def render_catalogue(rows: list[dict[str, str]]) -> str:
    """The text of ``tactile-opt env list``."""
    lines = []
    for row in rows:
        tag = "" if row["kind"] == "builtin" else " [family; draw 0:]"
        lines.append(f"{row['name']:18s}{tag} {row['description']}")
    lines.append("a fitting family draws with --seed N (or NAME@N); FILE.toml loads a file")
    return "\n".join(lines)
