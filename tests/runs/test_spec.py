"""RunSpec: validation (every bad field named), canonical options, and round trips through the
nested dict, TOML, JSON and the flat form a study stores."""

from __future__ import annotations

import copy
import pickle
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_opt.errors import ConfigError, OptionError, UnknownNameError
from tactile_opt.runs import (
    EnvironmentSpec,
    Limits,
    ProberSpec,
    RunSpec,
    StrategySpec,
    dumps_toml,
    load_spec,
    loads_toml,
    save_spec,
)
from tactile_opt.runs.serialise import dumps_json, loads_json

#: Option sets valid for their strategy (a few of each kind: float, int, bool, choice).
OPTION_SETS = {
    "usd": st.fixed_dictionaries({}, optional={"spacing": st.floats(0.01, 0.2),
                                               "max_usd_points": st.integers(1, 500)}),
    "random": st.just({}),
    "best-cone": st.fixed_dictionaries({}, optional={
        "allowed_half_angle": st.floats(0.1, 3.14159), "min_travel": st.floats(0.0, 0.1)}),
    "info-gain": st.fixed_dictionaries({}, optional={
        "criterion": st.sampled_from(["D", "A", "C"]), "touch_sides": st.booleans(),
        "n_directions": st.integers(6, 200), "complete_trims": st.sampled_from(["none", "all"])}),
    "gpis": st.fixed_dictionaries({}, optional={"n_directions": st.integers(1, 100)}),
}  # fmt: skip


@st.composite
def specs(draw: st.DrawFn) -> RunSpec:
    name = draw(st.sampled_from(sorted(OPTION_SETS)))
    env = draw(st.sampled_from(["junction", "generic", "lab_tank"]))
    prober = draw(st.sampled_from([("geometric", {}), ("arm", {}), ("arm", {"medium": "water"})]))
    return RunSpec(
        environment=EnvironmentSpec(
            env,
            irregularity=draw(st.sampled_from([0.0, 0.01, 0.3])),
            correlation_length=draw(st.floats(0.01, 1.0)),
            eccentricity=draw(st.sampled_from([0.0, 0.5, 0.99])),
        ),
        strategy=StrategySpec(name, draw(OPTION_SETS[name])),
        prober=ProberSpec(*prober),
        noise=draw(st.floats(0.0, 0.05)),
        tolerance=draw(st.floats(1e-6, 0.999)),
        stop=draw(st.sampled_from(["oracle", "confidence"])),
        limits=Limits(draw(st.integers(1, 10_000)), draw(st.floats(0.1, 1e4)),
                      draw(st.integers(1, 10_000))),
    )  # fmt: skip


@given(specs())
def test_a_spec_round_trips_through_toml_json_and_the_flat_form(spec: RunSpec) -> None:
    assert loads_toml(dumps_toml(spec)) == spec
    assert loads_json(dumps_json(spec)) == spec
    assert RunSpec.from_dict(spec.to_dict()) == spec
    assert RunSpec.from_flat(spec.to_flat()) == spec
    assert pickle.loads(pickle.dumps(spec)) == spec == copy.deepcopy(spec)
    assert hash(RunSpec.from_flat(spec.to_flat())) == hash(spec)


def test_files_round_trip_and_missing_keys_take_defaults(tmp_path: Path) -> None:
    spec = RunSpec(environment=EnvironmentSpec("generic", eccentricity=0.5),
                   strategy=StrategySpec("info-gain", {"criterion": "A"}))  # fmt: skip
    for name in ("run.toml", "run.json"):
        assert load_spec(save_spec(spec, tmp_path / name)) == spec
    assert loads_toml("") == RunSpec()
    assert loads_toml('[environment]\nname = "lab-tank"\n').environment.name == "lab_tank"


def test_options_equal_to_their_defaults_are_dropped() -> None:
    assert StrategySpec("best-cone", {"spacing": 0.08}) == StrategySpec("best-cone")
    assert dict(StrategySpec("best-cone", {"allowed_half_angle": None}).options) == {
        "allowed_half_angle": pytest.approx(3.141592653589793)
    }
    assert ProberSpec("arm", {"medium": "vacuum"}) == ProberSpec("arm")
    assert StrategySpec("best_cone").name == "best-cone"


def test_an_option_the_truth_free_stop_defaults_otherwise_is_kept_when_given() -> None:
    """info-gain's ``coverage_mode`` and ``sweep_pitch`` default to False and 0, but to True
    and 1 under ``stop="confidence"``: given as False / 0 they must reach that run (they were
    dropped as class defaults, and the truth-free defaults took their place)."""
    from tactile_opt.exploration.registry import make_strategy

    given = {"coverage_mode": False, "sweep_pitch": 0.0}
    spec = StrategySpec("info-gain", given)
    assert dict(spec.options) == given
    strat = make_strategy(
        spec.name, rng=np.random.default_rng(0), options=spec.options, truth_free=True
    )
    assert strat.coverage_mode is False and strat.sweep_pitch == 0.0
    default = make_strategy("info-gain", rng=np.random.default_rng(0), truth_free=True)
    assert default.coverage_mode is True and default.sweep_pitch == 1.0


BAD = [
    ({"noise": -0.001}, ConfigError, r"noise must be a number in \[0, 0.05\], got -0.001"),
    ({"noise": "0.001"}, ConfigError, r"noise must be a number in \[0, 0.05\], got '0.001'"),
    ({"tolerance": 5.0}, ConfigError, r"tolerance must be a number in \(0, 1\), got 5.0"),
    ({"tolerance": True}, ConfigError, r"tolerance must be a number in \(0, 1\), got True"),
    ({"stop": "never"}, ConfigError, "unknown stop rule 'never'; valid: oracle, confidence"),
    ({"env": "moon"}, ConfigError, "unknown environment 'moon'; valid: junction, generic"),
    ({"env": "no.toml"}, ConfigError, "no such environment file 'no.toml'"),
    ({"irregularity": 5}, ConfigError, r"irregularity must be a number in \[0, 0.5\), got 5"),
    ({"eccentricity": 1.0}, ConfigError, r"eccentricity must be a number in \[0, 1\)"),
    ({"max_touches": float("nan")}, ConfigError, "max_touches must be an integer >= 1"),
    ({"max_motions": 0}, ConfigError, "max_motions must be an integer >= 1"),
    ({"max_path": float("inf")}, ConfigError, "max_path must be a number > 0"),
    ({"strategy": "greedy"}, UnknownNameError, "unknown strategy 'greedy'; valid: best-cone"),
    ({"strategy_options": {"spacing": -1}}, OptionError,
     r"best-cone option spacing must be a number > 0, got -1"),
    ({"strategy_options": [1, 2]}, ConfigError, "strategy options must be a mapping"),
    ({"strategy_options": "spacing"}, ConfigError, "strategy options must be a mapping"),
    ({"prober": "robot"}, UnknownNameError, "unknown prober 'robot'; valid: arm, geometric"),
    ({"prober_options": {"medium": "water"}}, OptionError,
     "prober 'geometric' has no option 'medium'; valid: none"),
    ({"prober": "arm", "prober_options": {"medium": "honey"}}, OptionError,
     "unknown medium 'honey'; valid: air, sucrose, vacuum, water"),
    ({"colour": 1}, ConfigError, "unknown field.* colour; valid: correlation_length"),
]  # fmt: skip


@pytest.mark.parametrize(("flat", "error", "message"), BAD)
def test_bad_settings_are_named(flat: dict, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        RunSpec.from_flat(flat)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("noise = \n", r"run\.toml: "),
        ("[limits]\nmax_touches = 0\n", r"run\.toml: max_touches must be an integer >= 1"),
        ("[strategy]\nname = 'gpis'\n[strategy.options]\nn_directions = 'many'\n",
         r"run\.toml: gpis option n_directions must be an integer >= 1, got 'many'"),
        ("[environment]\nshape = 'x'\n", r"run\.toml: \[environment\]: unknown field\(s\) shape"),
    ],
)  # fmt: skip
def test_bad_toml_names_the_file_and_the_field(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "run.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError, match=message):
        load_spec(path)


def test_parts_must_have_their_types() -> None:
    with pytest.raises(ConfigError, match="RunSpec.limits must be a Limits"):
        RunSpec(limits={"max_touches": 3})  # type: ignore[arg-type]
