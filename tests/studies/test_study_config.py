"""StudyConfig validation (every bad field named) and TOML loading."""

from __future__ import annotations

from pathlib import Path

import pytest
from studies_helpers import tiny_config

from tactile_opt.errors import ConfigError, UnknownNameError
from tactile_opt.studies import STUDIES, StudyConfig, get_study, load_config
from tactile_opt.studies.catalogue import ARM_STUDIES, EXTENSION_STUDIES, PAPER_STUDIES
from tactile_opt.studies.plan import Case, plan

BAD = [
    ({"name": ""}, r"StudyConfig\.name"),
    ({"name": "a/b"}, r"StudyConfig\.name"),
    ({"environments": ()}, r"StudyConfig\.environments must not be empty"),
    ({"environments": "junction"}, r"StudyConfig\.environments must be a list"),
    ({"environments": ("moon",)}, r"StudyConfig\.environments: unknown environment 'moon'"),
    ({"environments": ("nope.toml",)}, r"StudyConfig\.environments: no such environment file"),
    ({"strategies": ("greedy",)}, r"StudyConfig\.strategies: unknown strategy 'greedy'.*usd"),
    ({"strategies": ("usd", "usd")}, r"StudyConfig\.strategies has duplicates"),
    ({"noises": (-0.001,)}, r"StudyConfig\.noises entries must be a number in \[0, 0.05\]"),
    ({"noises": (float("nan"),)}, r"StudyConfig\.noises entries must be a number in"),
    ({"irregularities": (0.5,)}, r"StudyConfig\.irregularities entries must be a number in"),
    ({"eccentricities": (1.0,)}, r"StudyConfig\.eccentricities entries must be a number in"),
    ({"eccentricities": ()}, r"StudyConfig\.eccentricities must be a non-empty list"),
    ({"trials": 0}, r"StudyConfig\.trials must be an integer >= 1"),
    ({"trials": 2.5}, r"StudyConfig\.trials must be an integer"),
    ({"seed": -1}, r"StudyConfig\.seed must be an integer >= 0"),
    ({"tolerance": 0.0}, r"StudyConfig\.tolerance must be a number in \(0, 1\), got 0.0"),
    ({"tolerance": 1.5}, r"StudyConfig\.tolerance must be a number in \(0, 1\), got 1.5"),
    ({"tolerance": True}, r"StudyConfig\.tolerance must be a number in \(0, 1\), got True"),
    ({"stop": "never"}, r"StudyConfig\.stop: unknown stop rule 'never'"),
    ({"max_touches": 0}, r"StudyConfig\.max_touches"),
    ({"max_path": -1.0}, r"StudyConfig\.max_path"),
    ({"correlation_length": 0}, r"StudyConfig\.correlation_length"),
    ({"elliptic_wall": ""}, r"StudyConfig\.elliptic_wall"),
    ({"prober": "robot"}, r"StudyConfig\.prober: unknown prober 'robot'; valid: geometric, arm"),
    ({"prober_options": {"medium": "water"}}, r"StudyConfig\.prober_options: prober 'geometric'"),
    ({"max_motions": 0}, r"StudyConfig\.max_motions must be an integer >= 1"),
    ({"strategy_options": {"gpis": {}}}, r"strategy_options names 'gpis', which is not in"),
    ({"strategy_options": {"usd": {"spacing": -1}}},
     r"strategy_options\['usd'\]: usd option spacing must be a number > 0, got -1"),
    ({"strategy_options": {"usd": [{"spacing": 0.1}, {"spacing": 0.1}]}}, "has duplicates"),
    ({"strategy_options": {"usd": []}}, "non-empty list"),
    ({"strategy_options": [1, 2]}, "strategy_options must map strategy names"),
]


@pytest.mark.parametrize(("changes", "message"), BAD)
def test_bad_fields_are_named(changes: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        tiny_config(**changes)


def test_valid_config_normalises_lists_and_counts_cases() -> None:
    c = tiny_config(noises=[0.001, 0.002], eccentricities=0.0)
    assert c.noises == (0.001, 0.002) and c.eccentricities == (0.0,)
    assert c.n_cases == 1 * 2 * 2 * 1 * 1 * 2
    assert c.replace(trials=5).n_cases == 20
    with pytest.raises(ConfigError, match="trials"):
        c.replace(trials=0)


def test_paper_studies_are_valid_and_sized() -> None:
    assert set(STUDIES) == {*PAPER_STUDIES, *EXTENSION_STUDIES, *ARM_STUDIES}
    assert STUDIES["fig5"].n_cases == 2 * 4 * 20  # the paper: 20 trials per strategy
    for name in EXTENSION_STUDIES:  # each beside Best Cone, in one study run
        assert STUDIES[name].strategies == ("best-cone", "info-gain", "gpis")
    assert STUDIES["beyond_table1"].tolerance == STUDIES["table1"].tolerance
    assert STUDIES["beyond_fig5"].environments == STUDIES["fig5"].environments
    assert PAPER_STUDIES == ("fig5", "irregular", "eccentricity", "table1")
    assert STUDIES["table1"].tolerance == 0.02
    assert STUDIES["eccentricity"].environments == ("generic",)
    assert get_study("fig5") is STUDIES["fig5"]
    with pytest.raises(UnknownNameError, match="unknown study 'fig6'.*fig5"):
        get_study("fig6")


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "study.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_toml_round_trip(tmp_path: Path) -> None:
    p = _write(
        tmp_path,
        'name = "mine"\nenvironments = ["generic"]\nstrategies = ["best-cone"]\n'
        "eccentricities = [0.0, 0.5]\ntrials = 3\n",
    )
    c = load_config(p)
    assert c == StudyConfig(
        name="mine", environments=("generic",), strategies=("best-cone",),
        eccentricities=(0.0, 0.5), trials=3,
    )  # fmt: skip
    assert get_study(str(p)) == c
    assert StudyConfig.from_mapping(c.to_dict()) == c


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('name = "x"\nenvironments = ["generic"]\nstrategies = ["usd"]\ntrails = 3\n',
         r"unknown field\(s\) trails"),
        ('name = "x"\nenvironments = ["generic"]\n', r"missing field\(s\) strategies"),
        ('name = "x"\nenvironments = ["generic"]\nstrategies = ["usd"]\ntrials = 0\n',
         r"study\.toml: StudyConfig\.trials"),
        ("name = \n", r"study\.toml"),
    ],
)  # fmt: skip
def test_bad_toml_names_file_and_field(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_config(_write(tmp_path, text))


def test_missing_toml_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read study config"):
        load_config(tmp_path / "absent.toml")


def test_arm_studies_are_reduced_and_not_reproduced() -> None:
    assert ARM_STUDIES == ("irregular_arm", "eccentricity_arm")
    assert not set(ARM_STUDIES) & set(PAPER_STUDIES)
    for name in ARM_STUDIES:
        c = STUDIES[name]
        assert c.prober == "arm" and c.strategies == ("best-cone",)
        assert 3 <= c.trials <= 4 and c.n_cases <= 12
        assert all(case.prober == "arm" for case in plan(c, check=False))
    assert STUDIES["irregular_arm"].irregularities == (0.001, 0.01, 0.02)
    assert STUDIES["eccentricity_arm"].eccentricities == (0.0, 0.5)
    assert all(STUDIES[n].prober == "geometric" for n in (*PAPER_STUDIES, *EXTENSION_STUDIES))


def test_prober_round_trips_through_toml_and_the_stored_case(tmp_path: Path) -> None:
    p = _write(
        tmp_path,
        'name = "mine"\nenvironments = ["generic"]\nstrategies = ["best-cone"]\n'
        'prober = "arm"\ntrials = 1\n',
    )
    c = load_config(p)
    assert c.prober == "arm"
    assert StudyConfig.from_mapping(c.to_dict()) == c
    (case,) = plan(c, check=False)
    assert case.to_dict()["prober"] == "arm" and Case.from_dict(case.to_dict()) == case
    # a geometric case stores exactly the fields it stored before the prober existed, so
    # stores of earlier sweeps still resume
    (geo,) = plan(c.replace(prober="geometric"), check=False)
    assert "prober" not in geo.to_dict() and Case.from_dict(geo.to_dict()) == geo
