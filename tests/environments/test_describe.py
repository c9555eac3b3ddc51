"""``env show`` / ``env list``: every parameter of every surface, degrees beside radians, the
reachable fractions, and JSON."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from tactile_opt.cli import main
from tactile_opt.environments import describe, dumps, fitting, generic, load, loads
from tactile_opt.environments.describe import render

FITTINGS = Path(__file__).resolve().parents[2] / "sims" / "fittings"


def _param(surface: dict, name: str) -> dict:
    return next(p for p in surface["parameters"] if p["name"] == name)


def test_every_parameter_is_described_with_its_unit() -> None:
    info = describe(fitting("reducer", 2))
    taper = next(s for s in info["surfaces"] if s["kind"] == "cone")
    assert {p["name"] for p in taper["parameters"]} == {"apex", "axis", "half_angle"}
    half = _param(taper, "half_angle")
    assert half["unit"] == "rad" and half["degrees"] == pytest.approx(math.degrees(half["value"]))
    assert _param(taper, "axis")["unit"] == "unit" and _param(taper, "apex")["unit"] == "m"
    r0, r1 = taper["section"]["radii_m"]  # the bore radius at each cut
    big = next(s for s in info["surfaces"] if s["label"] == "big_pipe")
    assert max(r0, r1) == pytest.approx(_param(big, "radius")["value"], rel=1e-12)
    plane = next(s for s in describe(generic())["surfaces"] if s["kind"] == "plane")
    assert _param(plane, "normal")["value"] == [0.0, 0.0, 1.0]
    assert _param(plane, "point")["value"] == [0.0, 0.0, 0.35]


def test_show_prints_degrees_orientations_and_reachable_fractions(capsys) -> None:
    assert main(["env", "show", "reducer@2"]) == 0
    out = capsys.readouterr().out
    assert "half_angle" in out and " rad (" in out and " deg)" in out
    assert "apex" in out and "axis" in out
    assert "reachable fractions" in out
    for wall in ("big_pipe", "taper", "small_pipe"):
        assert f"{wall} " in out.split("reachable fractions")[1]
    assert main(["env", "show", "generic"]) == 0
    out = capsys.readouterr().out
    assert "normal           [0, 0, 1]" in out and "point            [0, 0, 0.35] m" in out
    assert "section          0 m .. open along the axis" in out


def test_show_and_list_give_json(capsys) -> None:
    assert main(["env", "show", "elbow90", "--seed", "4", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["name"] == "elbow90@4"
    bend = next(s for s in info["surfaces"] if s["kind"] == "torus")
    assert bend["section"]["angle_range_deg"] == pytest.approx([0.0, 90.0])
    assert set(info["reach"]["walls"]) == {"leg_in", "bend", "leg_out"}
    assert all(s["reachable_fraction"] > 0.02 for s in info["surfaces"] if s["role"] == "wall")
    assert main(["env", "list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    names = {r["name"] for r in rows}
    assert {"junction", "generic", "lab_tank", "reducer", "washout"} <= names


def test_oval_casing_shows_its_ovality() -> None:
    text = render(describe(fitting("oval_casing", 1)))
    assert "ovality" in text and "major_direction" in text and "semi_minor" in text


@pytest.mark.parametrize("path", sorted(FITTINGS.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_fittings_load_cleanly(path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = load(path)
    info = describe(env)
    assert not any(info["reach"]["construction"].values())
    assert min(info["reach"]["walls"].values()) > 0.02
    # a chain is exported as its sections, which load back to the same free space
    back = loads(dumps(env))
    rng = np.random.default_rng(0)
    o, d = env.workspace.sample(rng, 300, within=env.contains), rng.normal(size=(300, 3))
    np.testing.assert_allclose(back.cast_rays(o, d).t, env.cast_rays(o, d).t, atol=1e-9)
