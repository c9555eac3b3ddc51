"""Runners sharing one store: they split the pending cases, never compute a case twice, renew
their leases while a case runs, and take over the cases of a runner that was killed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from studies_helpers import CASE_LOG, CASE_SLEEP, fake_case, logged_case, tiny_config

from tactile_opt.studies import ResultStore, plan, run_study
from tactile_opt.studies.store import Claim

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent

#: A runner in its own process: waits until ``argv[3]`` runners are ready, then resumes the
#: study and prints its summary as JSON.
_RUNNER = """
import json, sys, time
from pathlib import Path
from studies_helpers import logged_case, tiny_config
from tactile_opt.studies import run_study
store, ready, n, executor = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
lease = float(sys.argv[5])
(ready / str(time.monotonic_ns())).touch()
while len(list(ready.iterdir())) < n:
    time.sleep(0.01)
s = run_study(tiny_config(trials=4), store, executor=executor, workers=2, case_fn=logged_case,
              resume=True, lease=lease)
print(json.dumps({"total": s.total, "skipped": s.skipped, "done": s.done, "failed": s.failed,
                  "others": s.others}))
"""


def _env(log: Path, sleep: float) -> dict[str, str]:
    path = os.pathsep.join([str(ROOT), str(HERE)])
    return dict(os.environ, PYTHONPATH=path, **{CASE_LOG: str(log), CASE_SLEEP: str(sleep)})


def _runner(store: Path, ready: Path, n: int, env: dict, executor: str = "serial", lease=30.0):
    args = [sys.executable, "-c", _RUNNER, str(store), str(ready), str(n), executor, str(lease)]
    return subprocess.Popen(
        args, env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        start_new_session=True,
    )  # fmt: skip


def _log(path: Path) -> list[tuple[str, int, int]]:
    if not path.exists():
        return []
    rows = [line.split("\t") for line in path.read_text().splitlines()]
    return [(i, int(pid), int(ppid)) for i, pid, ppid in rows]


def _rows(path: Path) -> dict[str, tuple]:
    with ResultStore(path) as db:
        return {r[0]: tuple(r) for r in db._conn.execute("SELECT * FROM cases").fetchall()}


def test_two_runners_split_the_cases_and_run_each_once(tmp_path: Path) -> None:
    store, ready, log = tmp_path / "r.sqlite", tmp_path / "ready", tmp_path / "log"
    ready.mkdir()
    procs = [_runner(store, ready, 2, _env(log, 0.15)) for _ in range(2)]
    outs = [p.communicate(timeout=240) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [e.decode()[-2000:] for _, e in outs]
    summaries = [json.loads(o.decode().strip().splitlines()[-1]) for o, _ in outs]
    ids = sorted(c.id for c in plan(tiny_config(trials=4)))
    ran = [i for i, _, _ in _log(log)]
    assert sorted(ran) == ids  # every case ran exactly once
    assert sum(s["done"] for s in summaries) == len(ids)  # the two summaries add up to the plan
    assert all(s["done"] >= 1 for s in summaries)  # both did work: they split the cases
    for s in summaries:
        assert s["total"] == s["skipped"] + s["done"] + s["failed"] + s["others"] == len(ids)
    with ResultStore(store) as db:
        assert db.count(status="done") == len(ids) and db.claims() == {}


def test_sigkilled_runner_cases_are_taken_over_once(tmp_path: Path) -> None:
    store, ready, log = tmp_path / "r.sqlite", tmp_path / "ready", tmp_path / "log"
    ready.mkdir()
    env = _env(log, 0.4)
    proc = _runner(store, ready, 1, env, executor="process", lease=1.5)
    try:
        deadline, held = time.monotonic() + 120, {}
        while time.monotonic() < deadline and proc.poll() is None:
            if store.exists():
                with ResultStore(store) as db:
                    held = db.claims()
                    if db.count(status="done") >= 2 and held:
                        break
            time.sleep(0.02)
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:] if proc.stderr else ""
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
        proc.stdout.close()
        proc.stderr.close()
    before = _rows(store)
    with ResultStore(store) as db:
        left = db.claims()
    assert left and set(left).isdisjoint(before)  # the killed runner held claims
    n_logged = len(_log(log))
    os.environ[CASE_LOG], os.environ[CASE_SLEEP] = str(log), "0"
    try:
        summary = run_study(
            tiny_config(trials=4), store, executor="serial", case_fn=logged_case, resume=True,
            lease=1.5,
        )  # fmt: skip
    finally:
        del os.environ[CASE_LOG], os.environ[CASE_SLEEP]
    ids = {c.id for c in plan(tiny_config(trials=4))}
    resumed = [i for i, _, _ in _log(log)[n_logged:]]
    assert sorted(resumed) == sorted(ids - set(before))  # the rest, each once, held ones too
    assert set(left) <= set(resumed)
    assert (summary.skipped, summary.done, summary.others) == (len(before), len(resumed), 0)
    after = _rows(store)
    assert set(after) == ids and all(after[i] == row for i, row in before.items())
    with ResultStore(store) as db:
        per_id = db._conn.execute("SELECT COUNT(*) FROM cases GROUP BY id").fetchall()
        assert {n for (n,) in per_id} == {1} and db.claims() == {}


def test_a_claim_from_another_host_binds_until_its_lease_runs_out(tmp_path: Path) -> None:
    store = tmp_path / "r.sqlite"
    case = plan(tiny_config())[0]
    with ResultStore(store) as db:
        assert db.claim(case, Claim(case.id, "elsewhere:1:x", None), lease_s=1.0) == "claimed"
        db._conn.execute("UPDATE claims SET host = 'elsewhere', pid = 1")
    tic = time.monotonic()
    summary = run_study(tiny_config(), store, executor="serial", case_fn=fake_case, lease=1.0)
    assert time.monotonic() - tic >= 0.7  # it waited for the lease (about 1 s from the claim)
    assert (summary.done, summary.others) == (4, 0)
    with ResultStore(store) as db:
        assert db.count(status="done") == 4 and db.claims() == {}


def test_leases_are_renewed_while_a_long_case_runs(tmp_path: Path) -> None:
    store, calls = tmp_path / "r.sqlite", []
    lock = threading.Lock()

    def slow(case):  # serial executor: a closure is fine
        with lock:
            calls.append(case.id)
        time.sleep(1.2 if case.trial == 0 and case.strategy == "usd" else 0.05)
        return fake_case(case)

    results = {}

    def runner(tag: str, delay: float) -> None:
        time.sleep(delay)
        results[tag] = run_study(
            tiny_config(), store, executor="serial", case_fn=slow, resume=True, lease=0.3
        )

    with ResultStore(store):
        pass  # create it before two threads race to
    threads = [threading.Thread(target=runner, args=(t, d)) for t, d in (("a", 0), ("b", 0.1))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert sorted(calls) == sorted(c.id for c in plan(tiny_config()))  # 4 × the lease: no steal
    a, b = results["a"], results["b"]
    assert a.done + b.done == 4 and b.done >= 1
    assert all(x.skipped + x.done + x.others == 4 for x in (a, b))


@pytest.mark.parametrize("lease", [0.0, -1.0, float("nan"), "60"])
def test_bad_lease_is_refused(tmp_path: Path, lease) -> None:
    from tactile_opt.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match="lease must"):
        run_study(tiny_config(), tmp_path / "r.sqlite", case_fn=fake_case, lease=lease)
