"""The runner: execute the pending cases of a study and store each result as it arrives.

Workers only compute; the calling process writes the store and commits one row per finished
case, so killing the sweep loses at most the cases in flight. A case whose function raises is
stored as ``'failed'`` with its traceback and the sweep goes on. Several runners may work on one
store at once (e.g. two ``tactile-opt study … --resume``): each claims a case in the store before
it runs it (:mod:`~tactile_opt.studies.claims`), so they split the pending cases and no case is
computed twice; a runner that is killed leaves claims that the others take over once their lease
runs out. Executors:

``"process"`` (default)
    A local :class:`concurrent.futures.ProcessPoolExecutor` of ``workers`` processes (spawned,
    so heavy native libraries are never forked).
``"dask"``
    A Dask distributed cluster at ``scheduler`` (an address, or a ``Cluster``/``Client``
    object), or a new ``LocalCluster`` of ``workers`` processes.
``"serial"``
    In this process, one case after another (debugging, tiny sweeps).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import datetime as dt
import functools
import importlib.metadata
import json
import logging
import multiprocessing
import os
import platform
import socket
import subprocess
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tactile_opt._validation import as_positive
from tactile_opt.errors import ConfigError
from tactile_opt.studies.cases import run_case
from tactile_opt.studies.claims import Claimer, Heartbeat, new_owner
from tactile_opt.studies.config import StudyConfig
from tactile_opt.studies.plan import Case, plan
from tactile_opt.studies.store import ResultStore

__all__ = ["EXECUTORS", "SweepSummary", "execute_case", "provenance", "run_study"]

logger = logging.getLogger(__name__)

#: Executor names accepted by :func:`run_study`.
EXECUTORS = ("process", "dask", "serial")

#: Packages whose versions every row records.
_PACKAGES = ("tactile_opt", "numpy", "scipy", "casadi", "cvxpy-base", "clarabel", "dask")

CaseFunction = Callable[[Case], Mapping[str, Any]]


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did.

    Parameters
    ----------
    study : str
        Study name.
    total : int
        Cases in the plan.
    skipped : int
        Cases already done in the store (``resume``).
    done, failed : int
        Cases run and stored by this runner that finished / failed.
    wall_s : float
        Wall time of the sweep [s].
    failures : tuple of (str, str)
        Id and last error line of every failed case.
    others : int
        Pending cases stored by other runners on the same store during this sweep
        (``total == skipped + done + failed + others``).
    """

    study: str
    total: int
    skipped: int
    done: int
    failed: int
    wall_s: float
    failures: tuple[tuple[str, str], ...] = ()
    others: int = 0

    @property
    def ok(self) -> bool:
        """True when no case failed."""
        return self.failed == 0

    def describe(self) -> str:
        """One line for the terminal."""
        others = f", {self.others} by other runners" if self.others else ""
        return (
            f"{self.study}: {self.total} cases, {self.skipped} already done, {self.done} run, "
            f"{self.failed} failed{others}, {self.wall_s:.1f} s"
        )


def _now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="milliseconds")


#: What counts for ``+dirty``: the whole tree but the reports the studies and benchmarks write
#: (a benchmark run in a worktree writes its report there before its next cases run).
_CODE_PATHS = (
    ":(top)",
    ":(top,exclude)benchmarks/results",
    ":(top,exclude)BENCHMARKS.md",
    ":(top,exclude)paper",
)


def code_changed(folder: Path) -> bool:
    """Whether the git work tree holding ``folder`` has uncommitted changes to tracked files
    outside :data:`_CODE_PATHS`'s exclusions (False when git cannot tell)."""
    dirty = subprocess.run(
        ["git", "status", "--porcelain", "--untracked-files=no", "--", *_CODE_PATHS],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=10,
    )
    return dirty.returncode == 0 and bool(dirty.stdout.strip())


@functools.cache
def provenance() -> dict[str, Any]:
    """Package versions and the git commit of the running code (``git_commit`` None outside a
    checkout; ``+dirty`` when the work tree has uncommitted changes, except to the outputs the
    studies and benchmarks write themselves: :data:`_CODE_PATHS`)."""
    versions: dict[str, Any] = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    here = Path(__file__).resolve().parent
    commit = None
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10
        )
        if sha.returncode == 0:
            commit = sha.stdout.strip() + ("+dirty" if code_changed(here) else "")
    except (OSError, subprocess.SubprocessError):
        commit = None
    return {"versions": versions, "git_commit": commit}


def execute_case(case_fn: CaseFunction, case: Case) -> dict[str, Any]:
    """Run ``case_fn(case)`` and package the outcome (never raises for an ``Exception``).

    Returns
    -------
    dict
        ``status`` (``"done"``/``"failed"``), ``metrics``, ``record``, ``timing``, ``error``
        (traceback text), ``started_at``, ``finished_at``, ``wall_s``, ``host``, ``pid``.
    """
    started, tic = _now(), time.perf_counter()
    out: dict[str, Any] = {"host": socket.gethostname(), "pid": os.getpid()}
    try:
        result = case_fn(case)
        if not isinstance(result, Mapping) or not isinstance(result.get("metrics"), Mapping):
            raise TypeError(
                f"case function must return a mapping with a 'metrics' mapping, "
                f"got {type(result).__name__}"
            )
        payload = {k: result.get(k) for k in ("metrics", "record", "timing")}
        json.dumps(payload, allow_nan=True)  # refuse what the store could not hold
        out.update(status="done", error=None, **payload)
    except Exception:
        out.update(status="failed", error=traceback.format_exc(), metrics={}, record=None)
        out["timing"] = None
    out.update(started_at=started, finished_at=_now(), wall_s=time.perf_counter() - tic)
    return out


def _crashed(exc: BaseException) -> dict[str, Any]:
    text = "".join(traceback.format_exception(exc))
    return {"status": "failed", "error": f"worker lost: {text}", "metrics": {}, "record": None}


# -- executors: context managers giving (submit(case) -> future, slots) ------------------------
@contextlib.contextmanager
def _serial(case_fn: CaseFunction, **_: Any) -> Iterator[tuple[Callable, int]]:
    def submit(case: Case) -> cf.Future:
        fut: cf.Future = cf.Future()
        fut.set_result(execute_case(case_fn, case))
        return fut

    yield submit, 1


@contextlib.contextmanager
def _process(case_fn: CaseFunction, *, workers: int, **_: Any) -> Iterator[tuple[Callable, int]]:
    ctx = multiprocessing.get_context("spawn")
    pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
    try:
        yield functools.partial(pool.submit, execute_case, case_fn), workers
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def _dask(
    case_fn: CaseFunction, *, workers: int, scheduler: Any, **_: Any
) -> Iterator[tuple[Callable, int]]:
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - dask is a dependency
        raise ConfigError(f"executor 'dask' needs dask[distributed]: {exc}") from None
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    elif isinstance(scheduler, Client):
        client = scheduler
    else:
        client = Client(scheduler)
    try:
        slots = max(1, sum(client.nthreads().values()))

        def submit(case: Case) -> Any:
            return client.submit(execute_case, case_fn, case, pure=False)

        yield submit, slots
    finally:
        if client is not scheduler:
            client.close()
        if cluster is not None:
            cluster.close()


_EXECUTORS = {"process": _process, "dask": _dask, "serial": _serial}


def _outcome(fut: Any) -> dict[str, Any]:
    try:
        out = fut.result()
    except Exception as exc:  # a worker died (BrokenProcessPool), pickling failed, ...
        out = _crashed(exc)
    if hasattr(fut, "release"):  # a Dask future: free its result on the cluster
        fut.release()
    return out


def _drive(
    submit: Callable[[Case], Any], slots: int, claimer: Claimer, poll_s: float
) -> Iterator[tuple[Case, dict[str, Any]]]:
    """Keep ``slots`` claimed cases running; yield each as it finishes, until no pending case
    is left (waiting, polling every ``poll_s`` seconds, for cases other runners hold)."""
    inflight: list[tuple[Any, Case]] = []
    while True:
        while len(inflight) < slots and (case := claimer.take()) is not None:
            inflight.append((submit(case), case))
        if not inflight:
            if not claimer.held_elsewhere:
                return
            time.sleep(poll_s)
            continue
        deadline = time.monotonic() + poll_s
        ready = [item for item in inflight if item[0].done()]
        while not ready and time.monotonic() < deadline:
            time.sleep(0.02)
            ready = [item for item in inflight if item[0].done()]
        for item in ready:
            inflight.remove(item)
            yield item[1], _outcome(item[0])


def _check_resume(store: ResultStore, cases: Sequence[Case], resume: bool) -> None:
    ids = [c.id for c in cases]
    stored = store.stored_configs(ids)
    if stored and not resume:
        raise ConfigError(
            f"store {store.path} already holds {len(stored)} of the {len(ids)} cases of study "
            f"{cases[0].study!r}; resume it (resume=True, --resume) or use another store"
        )
    for c in cases:
        old = stored.get(c.id)
        if old is not None and old != c.to_dict():
            diff = sorted(k for k in set(old) | set(c.to_dict()) if old.get(k) != c.to_dict()[k])
            raise ConfigError(
                f"store {store.path}: case {c.id} was stored with different settings "
                f"({', '.join(diff)}); use another store for a changed study"
            )


def run_study(
    study: StudyConfig | Sequence[Case],
    store: ResultStore | str | Path,
    *,
    workers: int = 1,
    executor: str = "process",
    scheduler: Any = None,
    resume: bool = False,
    retry_failed: bool = True,
    case_fn: CaseFunction = run_case,
    progress: bool = False,
    lease: float = 60.0,
) -> SweepSummary:
    """Run a study's pending cases and store every result.

    Parameters
    ----------
    study : StudyConfig or sequence of Case
        The study (planned here) or an explicit plan.
    store : ResultStore or path
        Where results go (a path is opened and closed here).
    workers : int
        Worker processes (``process``; ``dask`` without a scheduler).
    executor : {"process", "dask", "serial"}
    scheduler : str or distributed.Client or Cluster, optional
        Dask scheduler address or object (``dask`` only).
    resume : bool
        Skip the cases already ``'done'`` in the store; without it a store that already holds
        cases of the study is refused (nothing is overwritten).
    retry_failed : bool
        With ``resume``, run the ``'failed'`` cases again.
    case_fn : callable
        ``case_fn(case) -> {"metrics": {...}, "record": {...}?, "timing": {...}?}``, top level
        (picklable) for the process and Dask executors. Default :func:`run_case`.
    progress : bool
        Show a tqdm progress bar with ETA on stderr.
    lease : float
        How long a claim on a case binds without renewal [s] (renewed every ``lease / 3``
        while the case runs). Another runner takes over a killed runner's cases when their
        lease runs out (at once on the same host, where the dead process is detected).

    Returns
    -------
    SweepSummary

    Raises
    ------
    ConfigError
        Before any case runs: a bad executor or worker count, a store holding the study without
        ``resume``, or stored cases whose settings differ from the plan.
    """
    if executor not in EXECUTORS:
        raise ConfigError(f"unknown executor {executor!r}; valid: {', '.join(EXECUTORS)}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers must be an integer >= 1, got {workers!r}")
    if scheduler is not None and executor != "dask":
        raise ConfigError("scheduler is only used by executor 'dask'")
    lease = as_positive(lease, "lease")
    if isinstance(study, StudyConfig):
        config: Mapping[str, Any] | None = study.to_dict()
        cases: Sequence[Case] = plan(study)
    else:
        config, cases = None, list(study)
        if not cases or not all(isinstance(c, Case) for c in cases):
            raise ConfigError("run_study needs a StudyConfig or a non-empty sequence of Case")
    names = {c.study for c in cases}
    if len(names) != 1:
        raise ConfigError(f"a sweep runs one study at a time, got {sorted(names)}")
    (name,) = names
    owned = not isinstance(store, ResultStore)
    db = ResultStore(store) if owned else store
    try:
        return _sweep(
            name, config, cases, db, executor=executor, workers=workers, scheduler=scheduler,
            resume=resume, retry_failed=retry_failed, case_fn=case_fn, progress=progress,
            lease=lease,
        )  # fmt: skip
    finally:
        if owned:
            db.close()


def _sweep(
    name: str,
    config: Mapping[str, Any] | None,
    cases: Sequence[Case],
    db: ResultStore,
    *,
    executor: str,
    workers: int,
    scheduler: Any,
    resume: bool,
    retry_failed: bool,
    case_fn: CaseFunction,
    progress: bool,
    lease: float,
) -> SweepSummary:
    _check_resume(db, cases, resume)
    marks = db.marks([c.id for c in cases])  # one consistent read: status is a mark's first entry
    finished = {"done"} if retry_failed else {"done", "failed"}
    pending = [c for c in cases if (marks[c.id] or (None,))[0] not in finished]
    skipped = len(cases) - len(pending)
    if config is not None:
        db.put_study(name, config, _now())
    logger.info("%s: %d cases, %d pending (%s)", name, len(cases), len(pending), executor)
    tic = time.perf_counter()
    owner = new_owner()
    claimer = Claimer(db, pending, marks, owner, lease)
    bar = _progress_bar(len(pending), name, enabled=progress and bool(pending))
    tally = _Tally(db, claimer, bar)
    try:
        if pending:
            with (
                Heartbeat(db.path, owner, lease),
                _EXECUTORS[executor](case_fn, workers=workers, scheduler=scheduler) as pool,
            ):
                for case, out in _drive(*pool, claimer, min(1.0, lease / 4.0)):
                    tally.store(case, out)
    finally:
        db.release(owner)
        tally.close()
    summary = SweepSummary(
        name, len(cases), skipped, tally.done, tally.failed, time.perf_counter() - tic,
        tuple(tally.failures), claimer.others,
    )  # fmt: skip
    logger.info("%s", summary.describe())
    return summary


class _Tally:
    """Stores each outcome under this runner's claim and counts what it stored."""

    def __init__(self, db: ResultStore, claimer: Claimer, bar: Any) -> None:
        self.db, self.claimer, self.bar = db, claimer, bar
        self.prov = provenance()
        self.done = self.failed = 0
        self.failures: list[tuple[str, str]] = []

    def store(self, case: Case, out: Mapping[str, Any]) -> None:
        fields = ("metrics", "record", "error", "started_at", "finished_at", "wall_s", "timing")
        stored = self.db.put(
            case,
            status=out["status"],
            **{k: out.get(k) for k in fields},
            host=out.get("host"),
            pid=out.get("pid"),
            versions=self.prov["versions"],
            git_commit=self.prov["git_commit"],
            claim=self.claimer.claim_of(case),
        )
        if not stored:
            self.claimer.lost(case)
        elif out["status"] == "done":
            self.done += 1
        else:
            self.failed += 1
            last = (out.get("error") or "").strip().splitlines() or ["?"]
            self.failures.append((case.id, last[-1]))
            logger.warning("case %s failed: %s", case.id, last[-1])
        if self.bar is not None:
            self.bar.set_postfix(failed=self.failed, refresh=False)
            self.bar.update()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _progress_bar(total: int, name: str, *, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="case", desc=name, dynamic_ncols=True)
