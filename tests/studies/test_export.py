"""The store leaves as a pandas DataFrame, a Parquet file and a CSV file with the same rows."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
from studies_helpers import flaky_case, tiny_config

from tactile_opt.cli import main
from tactile_opt.studies import ResultStore, run_study
from tactile_opt.studies.export import export_parquet


@pytest.fixture
def store(tmp_path: Path) -> ResultStore:
    with ResultStore(tmp_path / "s.sqlite") as db:
        run_study(tiny_config(), db, workers=1, executor="serial", case_fn=flaky_case)
        yield db


def test_dataframe_has_one_row_per_case_and_the_csv_columns(store: ResultStore, tmp_path) -> None:
    df = store.to_dataframe()
    assert len(df) == store.count() == 4
    assert list(df["id"]) == sorted(df["id"])
    csv = pd.read_csv(store.export_csv(tmp_path / "s.csv"))
    assert list(df.columns) == list(csv.columns)
    assert {"metric.touches", "metric.seed", "metric.identified"} <= set(df.columns)
    failed = df[df["status"] == "failed"]
    assert len(failed) == 1 and "injected failure" in failed["error"].iloc[0]
    assert math.isnan(failed["metric.touches"].iloc[0])  # no metrics for a failed case
    done = df[df["status"] == "done"]
    assert list(done["metric.touches"]) == [r.metrics["touches"] for r in store.rows(status="done")]
    assert store.to_dataframe("no-such-study").empty


def test_parquet_round_trip(store: ResultStore, tmp_path: Path) -> None:
    out = export_parquet(store, tmp_path / "out" / "s.parquet")
    back = pd.read_parquet(out)
    pd.testing.assert_frame_equal(back, store.to_dataframe(), check_dtype=False)
    assert [p.name for p in out.parent.iterdir()] == ["s.parquet"]  # no temporary file left


def test_study_cli_writes_parquet_beside_csv(tmp_path: Path, capsys) -> None:
    cfg = tmp_path / "tiny.toml"
    cfg.write_text('name = "tiny"\nenvironments = ["lab_tank"]\nstrategies = ["best-cone"]\n'
                   "trials = 1\ntolerance = 0.02\nmax_touches = 5\n", encoding="utf-8")  # fmt: skip
    argv = ["study", str(cfg), "--store", str(tmp_path / "s.sqlite"), "--executor", "serial",
            "-q", "--csv", str(tmp_path / "s.csv"),
            "--parquet", str(tmp_path / "s.parquet")]  # fmt: skip
    assert main(argv) == 0
    assert "Parquet written to" in capsys.readouterr().out
    assert list(pd.read_parquet(tmp_path / "s.parquet")["id"]) == list(
        pd.read_csv(tmp_path / "s.csv")["id"]
    )
