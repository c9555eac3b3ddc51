"""Case functions and tiny studies shared by the studies tests (top level: picklable)."""

from __future__ import annotations

import os
import time
from typing import Any

from tactile_opt.studies import Case, StudyConfig, run_case


def tiny_config(name: str = "tiny", **changes: Any) -> StudyConfig:
    """A 4-case study on the laboratory tank with short runs."""
    fields: dict[str, Any] = {
        "name": name,
        "environments": ("lab_tank",),
        "strategies": ("best-cone", "usd"),
        "trials": 2,
        "seed": 11,
        "tolerance": 0.02,
        "max_touches": 10,
    }
    fields.update(changes)
    return StudyConfig(**fields)


def fake_case(case: Case) -> dict[str, Any]:
    """Instant, deterministic metrics."""
    return {"metrics": {"touches": case.trial + 1, "seed": case.seed, "identified": True}}


def flaky_case(case: Case) -> dict[str, Any]:
    """Like :func:`fake_case`, but the usd case of trial 1 raises."""
    if case.strategy == "usd" and case.trial == 1:
        raise RuntimeError(f"injected failure in {case.id}")
    return fake_case(case)


def slow_run_case(case: Case) -> dict[str, Any]:
    """:func:`run_case`, then a pause, so a sweep can be killed part-way."""
    out = run_case(case)
    time.sleep(0.4)
    return out


#: Environment variables read by :func:`logged_case` (inherited by spawned workers).
CASE_LOG, CASE_SLEEP = "TACTILE_TEST_CASE_LOG", "TACTILE_TEST_CASE_SLEEP"


def logged_case(case: Case) -> dict[str, Any]:
    """:func:`fake_case` that appends ``"<id>\\t<pid>\\t<parent pid>"`` to the file named by
    ``$CASE_LOG`` when it finishes, after sleeping ``$CASE_SLEEP`` seconds (so runs overlap and
    every execution is counted; a pool worker's parent is its runner)."""
    time.sleep(float(os.environ.get(CASE_SLEEP, "0")))
    with open(os.environ[CASE_LOG], "a", encoding="utf-8") as fh:
        fh.write(f"{case.id}\t{os.getpid()}\t{os.getppid()}\n")
    return fake_case(case)
