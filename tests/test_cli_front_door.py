"""One front door: ``tactile-opt explore`` and a study case with the same spec and seed give
byte-identical records and metrics, also on an elliptic bore (judged against its mean circle)
and on irregular walls (the map told their roughness)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tactile_opt.cli import main
from tactile_opt.runs import RunSpec, load_spec
from tactile_opt.studies import StudyConfig, plan, run_case

CASES = [
    ({"environments": ["lab_tank"], "tolerance": 0.02, "max_touches": 20}, []),
    pytest.param({"environments": ["generic"], "eccentricities": [0.5], "max_touches": 20},
                 ["--env", "generic", "--eccentricity", "0.5"], marks=pytest.mark.slow),
    ({"environments": ["junction"], "irregularities": [0.02], "max_touches": 20},
     ["--env", "junction", "--irregular", "0.02"]),
    ({"environments": ["lab_tank"], "strategies": ["gpis"],
      "strategy_options": {"gpis": {"n_directions": 16}}, "max_touches": 8},
     ["--strategy", "gpis", "--option", "n_directions=16"]),
    # an elliptic bore with irregular walls at once, judged against its mean circle
    ({"environments": ["generic"], "eccentricities": [0.3], "irregularities": [0.01],
      "max_touches": 12},
     ["--env", "generic", "--eccentricity", "0.3", "--irregular", "0.01"]),
    # the MuJoCo arm as the prober (its own registry entry and options)
    pytest.param({"environments": ["lab_tank"], "prober": "arm", "max_touches": 3},
                 ["--prober", "arm"], marks=[pytest.mark.sim, pytest.mark.slow]),
]  # fmt: skip


def _argv(config: StudyConfig, extra: list[str]) -> list[str]:
    argv = ["explore", *extra, "--max-touches", str(config.max_touches), "--json", "-q"]
    if config.tolerance != 0.01:
        argv += ["--tolerance", str(config.tolerance)]
    if "--env" not in extra:
        argv += ["--env", config.environments[0]]
    return argv


def _canonical(value: object) -> str:
    return json.dumps(value, sort_keys=True, allow_nan=True)


@pytest.mark.parametrize(("fields", "extra"), CASES)
def test_explore_and_a_study_case_give_the_same_bytes(
    fields: dict, extra: list[str], capsys: pytest.CaptureFixture, tmp_path: Path
) -> None:
    config = StudyConfig(**{"name": "door", "strategies": ["best-cone"], "trials": 1, **fields})
    (case,) = plan(config)
    spec_file = tmp_path / "run.toml"
    argv = [*_argv(config, extra), "--seed", str(case.seed), "--save-spec", str(spec_file)]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert RunSpec.from_dict(out["spec"]) == case.spec == load_spec(spec_file)
    stored = run_case(case)
    assert _canonical(out["record"]) == _canonical(stored["record"])
    assert _canonical(out["metrics"]) == _canonical(stored["metrics"])
    # the spec file alone reruns the same run
    assert main(["explore", "--spec", str(spec_file), "--seed", str(case.seed), "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert _canonical(again["record"]) == _canonical(stored["record"])


def test_an_elliptic_run_is_judged_against_its_ellipse(capsys: pytest.CaptureFixture) -> None:
    argv = ["explore", "--env", "generic", "--eccentricity", "0.5", "--max-touches", "15",
            "--json", "-q"]  # fmt: skip
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    metrics = out["metrics"]
    assert metrics["elliptic_wall"] == "body" and "bore_identified" in metrics
    # the wall and the truth are the ellipse (a mean-radius cylinder also identifies it)
    assert metrics["walls"]["body"]["kind"] == "elliptic_cylinder"
    assert metrics["ovality_true"] == pytest.approx(0.1436, abs=1e-3)
    assert out["spec"]["environment"]["eccentricity"] == 0.5


def test_spec_excludes_run_flags(capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    spec = tmp_path / "s.toml"
    spec.write_text('[environment]\nname = "lab_tank"\n', encoding="utf-8")
    assert main(["explore", "--spec", str(spec), "--noise=0.002", "--env", "generic"]) == 2
    assert "sets the whole run; drop --env, --noise" in capsys.readouterr().err
