"""Bad command lines: each gives exit status 2 and exactly one line on stderr (no traceback),
before anything is computed; Ctrl-C gives one line and status 130."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tactile_opt import cli
from tactile_opt.cli import main

BAD = [
    (["explore", "--seed", "-1"], "argument --seed: must be an integer >= 0, got -1"),
    (["explore", "--seed", "1.5"], "argument --seed: must be an integer >= 0, got '1.5'"),
    (["explore", "--tolerance", "5"], r"argument --tolerance: must be a number in (0, 1), got 5"),
    (["explore", "--tolerance", "nan"], "argument --tolerance: must be a number in (0, 1)"),
    (["explore", "--irregular", "5"], "argument --irregular: must be a number in [0, 0.5)"),
    (["explore", "--eccentricity", "1"], "argument --eccentricity: must be a number in [0, 1)"),
    (["explore", "--noise", "1"], "argument --noise: must be a number in [0, 0.05], got 1"),
    (["explore", "--max-touches", "0"], "argument --max-touches: must be an integer >= 1"),
    (["explore", "--max-path", "inf"], "argument --max-path: must be a number > 0, got inf"),
    (["explore", "--env", "moon"], "unknown environment 'moon'; valid: junction, generic"),
    (["explore", "--env", "no.toml"], "no such environment file 'no.toml'"),
    (["explore", "--strategy", "greedy"], "argument --strategy: invalid choice: 'greedy'"),
    (["explore", "--stop", "never"], "argument --stop: invalid choice: 'never'"),
    (["explore", "--medium", "honey"], "argument --medium: invalid choice: 'honey'"),
    (["explore", "--medium", "water"], "--medium water needs --prober arm"),
    (["explore", "--option", "spacing"], "argument --option: expected KEY=VALUE"),
    (["explore", "--option", "colour=1"], "best-cone has no option 'colour'; valid: spacing"),
    (["explore", "--strategy", "gpis", "--option", "n_directions=0"],
     "gpis option n_directions must be an integer >= 1, got 0"),
    (["explore", "--strategy", "gpis", "--option", "n_directions=many"],
     "gpis option n_directions must be an integer >= 1, got 'many'"),
    (["explore", "--env", "generic", "--eccentricity", "0.5", "--elliptic-wall", "cap"],
     "'cap' of 'generic' is a sphere, not a cylinder"),
    (["explore", "--spec", "absent.toml"], "absent.toml: cannot read run spec"),
    (["probe", "--paths", "0"], "argument --paths: must be an integer >= 1, got 0"),
    (["study", "fig5", "--trials", "0"], "argument --trials: must be an integer >= 1, got 0"),
    (["study", "fig5", "--workers", "-2"], "argument --workers: must be an integer >= 1"),
    (["study", "fig6"], "unknown study 'fig6'"),
    (["tune-gains", "--seed", "-3"], "argument --seed: must be an integer >= 0, got -3"),
]  # fmt: skip


def _one_error_line(capsys: pytest.CaptureFixture) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(("argv", "message"), BAD)
def test_a_bad_argument_is_one_line_and_status_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture, tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)  # nothing may be written, wherever the defaults point
    assert main(argv) == 2
    assert message in _one_error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def _unwritable(tmp_path: Path) -> Path:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    return locked


OUTPUTS = [
    (["explore", "--figure", "{tmp}"], "--figure {tmp}: is a directory, not a file"),
    (["explore", "--figure", "{file}/run.png"], "--figure {file}/run.png: {file} is not a dir"),
    (["explore", "--save-spec", "{file}/a/s.toml"], "{file} is not a directory"),
    (["probe", "--figure", "{file}/p.png"], "{file} is not a directory"),
    (["env", "export", "junction", "-o", "{file}/j.toml"], "--output {file}/j.toml: {file} is"),
    (["study", "fig5", "--store", "{tmp}"], "--store {tmp}: is a directory"),
    (["study", "fig5", "--csv", "{file}/s.csv"], "is not a directory"),
    (["reproduce", "--out", "{file}/figs"], "--out {file}/figs: {file} is not a directory"),
    (["figures", "--out", "{file}"], "--out {file}: {file} is not a directory"),
    (["explore", "--figure", "{locked}/run.png"], "directory {locked} is not writable"),
    (["explore", "--figure", "{locked}/new/run.png"], "directory {locked} is not writable"),
    (["study", "fig5", "--store", "{locked}/s.sqlite"], "--store {locked}/s.sqlite"),
    (["reproduce", "--out", "{locked}/figs"], "directory {locked} is not writable"),
]


@pytest.mark.parametrize(("argv", "message"), OUTPUTS)
def test_an_unwritable_output_fails_before_the_run(
    argv: list[str], message: str, capsys: pytest.CaptureFixture, tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    if "{locked}" in " ".join(argv) and os.geteuid() == 0:
        pytest.skip("root writes to read-only folders")
    paths = {"missing": str(tmp_path / "missing"), "locked": str(_unwritable(tmp_path)),
             "tmp": str(tmp_path), "file": str(tmp_path / "file.txt")}  # fmt: skip
    (tmp_path / "file.txt").write_text("x")
    for name in ("_cmd_env", "_cmd_probe", "_cmd_tune_gains"):
        monkeypatch.setattr(cli, name, _must_not_run)
    monkeypatch.setattr("tactile_opt._cli_explore.cmd_explore", _must_not_run)
    for name in ("_cmd_study", "_cmd_reproduce", "_cmd_figures"):
        monkeypatch.setattr(f"tactile_opt._cli_study.{name}", _must_not_run)
    argv = [a.format(**paths) for a in argv]
    assert main(argv) == 2
    assert message.format(**paths) in _one_error_line(capsys)


def test_missing_folders_of_an_output_are_created(tmp_path: Path) -> None:
    target = tmp_path / "new" / "deeper" / "run.toml"
    argv = ["explore", "--env", "lab_tank", "--max-touches", "1", "-q", "--save-spec", str(target)]
    assert main(argv) == 0
    assert "[environment]" in target.read_text(encoding="utf-8")


def _must_not_run(*args: object, **kwargs: object) -> int:
    raise AssertionError("the run started before its outputs were checked")


def test_ctrl_c_is_one_line_and_status_130(
    capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr("tactile_opt.exploration.explore", interrupted)
    assert main(["explore", "--env", "lab_tank", "-q"]) == 130
    assert _one_error_line(capsys) == "tactile-opt: interrupted"
