"""The SQLite results store: WAL, one row per case, round trips, CSV export, refusals."""

from __future__ import annotations

import csv
import sqlite3
from pathlib import Path

import pytest
from studies_helpers import tiny_config

from tactile_opt.errors import ConfigError
from tactile_opt.studies import ResultStore, plan


def test_rows_round_trip_and_replace_never_duplicates(tmp_path: Path) -> None:
    a, b = plan(tiny_config())[:2]
    with ResultStore(tmp_path / "r.sqlite") as store:
        assert store.journal_mode == "wal"
        store.put(a, status="failed", error="boom")
        store.put(
            a,
            status="done",
            metrics={"touches": 3, "walls": {"x": 1}},
            wall_s=0.5,
            versions={"numpy": "1"},
            git_commit="abc",
            record={"touch_points": [[0, 0, 0]]},
        )
        store.put(b, status="failed", error="Traceback\nValueError: bad")  # fmt: skip
        assert store.count() == 2 and store.count("tiny", "done") == 1
        assert store.statuses("tiny") == {a.id: "done", b.id: "failed"}
        row = store.get(a.id)
        assert row is not None and row.case == a and row.metrics["touches"] == 3
        assert row.record == {"touch_points": [[0, 0, 0]]} and row.git_commit == "abc"
        assert store.rows(status="failed")[0].error.endswith("ValueError: bad")
        assert store.get("nope") is None
        assert store.studies() == ["tiny"]
        out = store.export_csv(tmp_path / "r.csv")
    with out.open(newline="") as fh:
        table = list(csv.DictReader(fh))
    assert [r["id"] for r in table] == sorted([a.id, b.id])
    assert {r["metric.touches"] for r in table} == {"3", ""}
    assert "metric.walls" not in table[0]


def test_bad_status_is_refused(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.sqlite") as store, pytest.raises(ConfigError, match="status"):
        store.put(plan(tiny_config())[0], status="running")


def test_foreign_files_and_versions_are_refused(tmp_path: Path) -> None:
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"not a database" * 100)
    with pytest.raises(ConfigError, match="not a results store"):
        ResultStore(junk)
    old = tmp_path / "old.sqlite"
    ResultStore(old).close()
    with sqlite3.connect(old) as conn:
        conn.execute("UPDATE manifest SET value = '0' WHERE key = 'schema_version'")
    with pytest.raises(ConfigError, match="schema version 0"):
        ResultStore(old)
