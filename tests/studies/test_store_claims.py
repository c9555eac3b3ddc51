"""The store's claims: one live claim per case, leases, stale rows, and v1 stores migrated."""

from __future__ import annotations

import sqlite3
import time
from pathlib import Path

from studies_helpers import fake_case, tiny_config

from tactile_opt.studies import ResultStore, plan, run_study
from tactile_opt.studies.store import SCHEMA_VERSION, Claim


def test_a_case_has_one_live_claim_and_a_stale_result_is_not_stored(tmp_path: Path) -> None:
    a = plan(tiny_config())[0]
    with ResultStore(tmp_path / "r.sqlite") as db:
        mine, theirs = Claim(a.id, "me", None), Claim(a.id, "them", None)
        assert db.claim(a, mine, lease_s=0.3) == "claimed"
        assert db.claim(a, mine, lease_s=0.3) == "claimed"  # re-claiming one's own is fine
        assert db.claim(a, theirs, lease_s=0.3) == "held"
        assert db.renew("me", 0.3) == 1
        time.sleep(0.35)
        assert db.claim(a, theirs, lease_s=5.0) == "claimed"  # the lease ran out: taken over
        assert db.put(a, status="done", metrics={"x": 1}, claim=theirs)
        assert db.claims() == {}  # dropped with the write
        assert not db.put(a, status="done", metrics={"x": 2}, claim=mine)  # stored already
        assert db.get(a.id).metrics == {"x": 1}
        assert db.claim(a, mine, lease_s=1.0) == "resolved"
        mark = db.marks([a.id])[a.id]
        assert mark is not None and mark[0] == "done"
        again = Claim(a.id, "me", mark)  # a later sweep that saw that row may claim it
        assert db.claim(a, again, lease_s=1.0) == "claimed"
        db.release("me")
        assert db.claims() == {}


def test_a_version_1_store_is_migrated_and_its_rows_kept(tmp_path: Path) -> None:
    path = tmp_path / "old.sqlite"
    run_study(tiny_config(), path, executor="serial", case_fn=fake_case)
    with sqlite3.connect(path) as conn:  # the layout written by schema 1: no claims table
        conn.execute("DROP TABLE claims")
        conn.execute("UPDATE manifest SET value = '1' WHERE key = 'schema_version'")
        before = conn.execute("SELECT * FROM cases ORDER BY id").fetchall()
    with ResultStore(path) as db:
        assert db.count(status="done") == 4 and db.claims() == {}
        version = db._conn.execute("SELECT value FROM manifest WHERE key = 'schema_version'")
        assert version.fetchone()[0] == SCHEMA_VERSION == "2"
    more = run_study(tiny_config(trials=3), path, executor="serial", case_fn=fake_case, resume=True)
    assert (more.skipped, more.done) == (4, 2)
    with sqlite3.connect(path) as conn:
        rows = {r[0]: r for r in conn.execute("SELECT * FROM cases").fetchall()}
    assert all(rows[r[0]] == r for r in before)  # byte-identical
