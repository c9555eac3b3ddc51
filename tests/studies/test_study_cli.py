"""``tactile-opt study``, ``figures`` and the study scripts."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tactile_opt.cli import main
from tactile_opt.studies import ResultStore

ROOT = Path(__file__).resolve().parents[2]

TOML = """name = "clitiny"
environments = ["lab_tank"]
strategies = ["best-cone"]
trials = 2
tolerance = 0.02
max_touches = 6
"""


def test_study_resume_csv_and_figures(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    cfg = tmp_path / "clitiny.toml"
    cfg.write_text(TOML, encoding="utf-8")
    store = str(tmp_path / "s.sqlite")
    common = ["study", str(cfg), "--store", store, "--executor", "serial", "-q"]
    assert main([*common, "--trials", "1"]) == 0
    assert "clitiny: 1 cases, 0 already done, 1 run, 0 failed" in capsys.readouterr().out
    assert main(common) == 2
    assert "--resume" in capsys.readouterr().err
    assert main([*common, "--resume", "--csv", str(tmp_path / "s.csv")]) == 0
    assert "2 cases, 1 already done, 1 run" in capsys.readouterr().out
    assert (tmp_path / "s.csv").read_text().count("clitiny/") == 2
    with ResultStore(store) as db:
        assert db.count("clitiny", "done") == 2
    assert main(["figures", "--store", store, "--out", str(tmp_path / "fig")]) == 0
    assert (tmp_path / "fig" / "results.md").is_file()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["study", "fig6"], "unknown study 'fig6'"),
        (["study", "fig5", "--trials", "0"], "argument --trials: must be an integer >= 1, got 0"),
        (["study", "fig5", "--workers", "0", "--trials", "1"], "argument --workers: must be"),
    ],
)
def test_bad_study_arguments(
    tmp_path: Path, capsys: pytest.CaptureFixture, argv: list[str], message: str
) -> None:
    assert main([*argv, "--store", str(tmp_path / "s.sqlite")]) == 2
    assert message.replace("\\", "") in capsys.readouterr().err
    with ResultStore(tmp_path / "s.sqlite") as db:
        assert db.count() == 0


def test_figures_needs_a_store(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["figures", "--store", str(tmp_path / "none.sqlite")]) == 2
    assert "no results store" in capsys.readouterr().err


def test_study_script_runs_like_the_cli(tmp_path: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    store = tmp_path / "t.sqlite"
    out = subprocess.run(
        [sys.executable, str(ROOT / "studies" / "table1.py"), "--trials", "1", "--max-touches",
         "5", "--executor", "serial", "--store", str(store), "-q"],
        env=env, cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "table1: 3 cases" in out.stdout
    with ResultStore(store) as db:
        assert db.count("table1", "done") == 3


def test_beyond_names_the_three_extension_studies(tmp_path: Path) -> None:
    store = tmp_path / "b.sqlite"
    argv = ["study", "beyond", "--trials", "1", "--max-touches", "3", "--executor", "serial",
            "--store", str(store), "-q"]  # fmt: skip
    assert main(argv) == 0
    with ResultStore(store) as db:
        assert set(db.studies()) == {"beyond_fig5", "beyond_irregular", "beyond_table1"}
        # one trial of each strategy per setting: 2 envs, 3 irregularity levels, 1 tank
        assert db.count("beyond_fig5", "done") == 2 * 3
        assert db.count("beyond_irregular", "done") == 3 * 3
        assert db.count("beyond_table1", "done") == 3
