"""The runner: failures stored, resume, SIGKILL then resume, Dask equals the process pool."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from studies_helpers import fake_case, flaky_case, tiny_config

from tactile_opt.errors import ConfigError
from tactile_opt.studies import ResultStore, plan, run_study

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


def _results(path: Path) -> dict[str, tuple]:
    with ResultStore(path) as store:
        return {r.id: (r.status, r.metrics, r.record) for r in store.iter_rows(with_record=True)}


@pytest.mark.parametrize(("executor", "workers"), [("serial", 1), ("process", 2)])
def test_failing_case_is_stored_and_the_sweep_goes_on(
    tmp_path: Path, executor: str, workers: int
) -> None:
    store = tmp_path / "r.sqlite"
    summary = run_study(
        tiny_config(trials=3), store, executor=executor, workers=workers, case_fn=flaky_case
    )
    assert (summary.total, summary.done, summary.failed) == (6, 5, 1)
    assert not summary.ok and "1 failed" in summary.describe()
    ((failed_id, last_line),) = summary.failures
    assert failed_id == "tiny/lab_tank/usd/noise=0.001/irr=0/ecc=0/trial=01"
    assert last_line.startswith("RuntimeError: injected failure")
    with ResultStore(store) as db:
        row = db.get(failed_id)
        assert row is not None and row.status == "failed" and row.metrics == {}
        assert "Traceback" in row.error and "injected failure" in row.error
        done = db.rows(status="done")
        assert len(done) == 5 and all(r.versions["numpy"] for r in done)
        assert all(r.wall_s is not None and r.started_at <= r.finished_at for r in done)


def test_resume_skips_done_and_retries_failed(tmp_path: Path) -> None:
    store = tmp_path / "r.sqlite"
    run_study(tiny_config(), store, executor="serial", case_fn=flaky_case)
    with pytest.raises(ConfigError, match=r"already holds 4 of the 4 cases.*--resume"):
        run_study(tiny_config(), store, executor="serial", case_fn=fake_case)
    again = run_study(tiny_config(), store, executor="serial", case_fn=fake_case, resume=True)
    assert (again.skipped, again.done, again.failed) == (3, 1, 0)
    more = run_study(
        tiny_config(trials=3), store, executor="serial", case_fn=fake_case, resume=True
    )
    assert (more.total, more.skipped, more.done) == (6, 4, 2)
    with ResultStore(store) as db:
        assert db.count() == 6 and db.count(status="done") == 6
        assert db.study_config("tiny")["trials"] == 3


def test_resume_refuses_changed_settings(tmp_path: Path) -> None:
    store = tmp_path / "r.sqlite"
    run_study(tiny_config(), store, executor="serial", case_fn=fake_case)
    with pytest.raises(ConfigError, match=r"stored with different settings \(max_touches\)"):
        run_study(
            tiny_config(max_touches=11), store, executor="serial", case_fn=fake_case, resume=True
        )


def test_bad_config_fails_before_any_case_runs(tmp_path: Path) -> None:
    calls: list[str] = []

    def spy(case):  # serial executor: a closure is fine
        calls.append(case.id)
        return fake_case(case)

    bad = tiny_config(eccentricities=(0.3,), elliptic_wall="no_such_wall")
    with pytest.raises(ConfigError, match=r"StudyConfig\.eccentricities/elliptic_wall"):
        run_study(bad, tmp_path / "r.sqlite", executor="serial", case_fn=spy)
    assert calls == []
    with ResultStore(tmp_path / "r.sqlite") as db:
        assert db.count() == 0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"executor": "mpi"}, "unknown executor 'mpi'; valid: process, dask, serial"),
        ({"workers": 0}, "workers must be an integer >= 1"),
        ({"scheduler": "tcp://x:1"}, "scheduler is only used by executor 'dask'"),
    ],
)
def test_bad_runner_options(tmp_path: Path, kwargs: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        run_study(tiny_config(), tmp_path / "r.sqlite", case_fn=fake_case, **kwargs)


def test_one_study_per_sweep(tmp_path: Path) -> None:
    mixed = [*plan(tiny_config())[:1], *plan(tiny_config(name="other"))[:1]]
    with pytest.raises(ConfigError, match="one study at a time"):
        run_study(mixed, tmp_path / "r.sqlite", case_fn=fake_case)


_SWEEP = """
import sys
from studies_helpers import slow_run_case, tiny_config
from tactile_opt.studies import run_study
run_study(tiny_config(trials=3), sys.argv[1], executor="serial", case_fn=slow_run_case,
          resume=True)
"""


def test_sigkill_then_resume_stores_every_case_once_identically(tmp_path: Path) -> None:
    killed, reference = tmp_path / "killed.sqlite", tmp_path / "reference.sqlite"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(HERE)]))
    proc = subprocess.Popen(
        [sys.executable, "-c", _SWEEP, str(killed)], env=env, cwd=ROOT, start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if killed.exists():
                with ResultStore(killed) as db:
                    if db.count(status="done") >= 2:
                        break
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
        if proc.stderr:
            proc.stderr.close()
    partial = _results(killed)
    assert 2 <= len(partial) < 6 and all(s == "done" for s, _, _ in partial.values())
    resumed = run_study(tiny_config(trials=3), killed, executor="serial", resume=True)
    assert resumed.skipped == len(partial) and resumed.done == 6 - len(partial)
    run_study(tiny_config(trials=3), reference, executor="serial")
    with ResultStore(killed) as db:
        per_id = db._conn.execute("SELECT id, COUNT(*) FROM cases GROUP BY id").fetchall()
    assert sorted(i for i, _ in per_id) == sorted(c.id for c in plan(tiny_config(trials=3)))
    assert all(n == 1 for _, n in per_id)
    assert _results(killed) == _results(reference)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_process_pool_records(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    pool, dask = tmp_path / "pool.sqlite", tmp_path / "dask.sqlite"
    run_study(tiny_config(), pool, executor="process", workers=2)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        summary = run_study(
            tiny_config(), dask, executor="dask", scheduler=cluster.scheduler_address
        )
    assert summary.ok and summary.done == 4
    assert _results(dask) == _results(pool)
    assert all(status == "done" for status, _, _ in _results(pool).values())


_HASHED = """
import json, sys
from studies_helpers import tiny_config
from tactile_opt.studies import ResultStore, plan, run_study
run_study(plan(tiny_config())[:2], sys.argv[1], executor="serial")
with ResultStore(sys.argv[1]) as db:
    print(json.dumps([(r.id, r.metrics, r.record) for r in db.iter_rows(with_record=True)]))
"""


@pytest.mark.slow
def test_results_do_not_depend_on_the_hash_seed(tmp_path: Path) -> None:
    outs = []
    for hash_seed in ("0", "12345"):
        env = dict(
            os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(HERE)]),
            PYTHONHASHSEED=hash_seed,
        )  # fmt: skip
        store = tmp_path / f"h{hash_seed}.sqlite"
        done = subprocess.run(
            [sys.executable, "-c", _HASHED, str(store)], env=env, cwd=ROOT, capture_output=True,
            text=True, timeout=600, check=True,
        )  # fmt: skip
        outs.append(done.stdout)
    assert outs[0] == outs[1] and len(outs[0]) > 100


def test_only_code_changes_make_a_checkout_dirty(tmp_path: Path) -> None:
    """A benchmark's own report, rewritten in the work tree it runs from, does not mark its
    later cases ``+dirty``; a change to code does."""
    from tactile_opt.studies.runner import code_changed

    def git(*args: str) -> None:
        subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True)

    (tmp_path / "benchmarks" / "results").mkdir(parents=True)
    (tmp_path / "pkg").mkdir()
    report = tmp_path / "benchmarks" / "results" / "fittings.md"
    code = tmp_path / "pkg" / "mod.py"
    report.write_text("old\n")
    code.write_text("x = 1\n")
    git("init", "-q")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "init")
    assert not code_changed(tmp_path / "pkg")
    report.write_text("new\n")
    assert not code_changed(tmp_path / "pkg")
    code.write_text("x = 2\n")
    assert code_changed(tmp_path / "pkg")
