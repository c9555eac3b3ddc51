"""The fittings benchmark's report lines on synthetic rows (no run needed)."""

from __future__ import annotations

import pytest
from bench_scripts import load_benchmark


@pytest.fixture(scope="module")
def bench():
    """``benchmarks/bench_fittings.py`` as a module."""
    return load_benchmark("bench_fittings")


def _row(identified: bool, walls: dict, status: str = "done") -> dict:
    return {"family": "reducer", "strategy": "info-gain", "status": status,
            "identified": identified, "walls": walls, "stop_reason": "max_touches"}


def _wall(kind: str | None, err: float | None) -> dict:
    return {"matched": kind is not None, "matched_kind": kind, "max_error": err}


def test_near_misses_count_runs_with_every_wall_of_its_kind(bench) -> None:
    rows = [
        _row(True, {"taper": _wall("cone", 0.004)}),  # identified: not a miss
        _row(False, {"big": _wall("cylinder", 0.001), "taper": _wall("cone", 0.021)}),
        _row(False, {"big": _wall("cylinder", 0.001), "taper": _wall(None, None)}),
        _row(False, {"big": _wall("cylinder", 0.002), "taper": _wall("cone", 0.013)}),
        _row(False, {}, status="failed"),  # a crash is reported elsewhere
    ]
    (blank, line) = bench.near_miss_lines(rows)
    assert blank == ""
    assert "reducer/info-gain: 2 of 3 (worst error 1.3, 2.1 %)" in line


def test_no_near_miss_line_when_every_run_is_identified(bench) -> None:
    assert bench.near_miss_lines([_row(True, {"taper": _wall("cone", 0.004)})]) == []
