"""The info-criteria benchmark's plan and table on synthetic rows (no run needed)."""

from __future__ import annotations

import pytest
from bench_scripts import load_benchmark


@pytest.fixture(scope="module")
def bench():
    """``benchmarks/bench_info_criteria.py`` as a module."""
    return load_benchmark("bench_info_criteria")


def test_the_plan_runs_every_criterion_on_the_same_cases(bench) -> None:
    plan = bench.cases(["reducer", "junction"], ["D", "C"], range(7, 9), 100)
    assert len(plan) == 8
    by_criterion = {}
    for case in plan:
        key = dict(case.spec.strategy.options).get("criterion", "D")
        by_criterion.setdefault(key, []).append((case.env, case.seed))
    assert by_criterion["D"] == by_criterion["C"]
    assert ("reducer@7", 7) in by_criterion["C"] and ("junction", 8) in by_criterion["C"]


def _row(criterion: str, identified: bool, touches: int, status: str = "done") -> dict:
    return {"family": "reducer", "criterion": criterion, "status": status,
            "identified": identified, "touches": touches, "path_length_m": touches / 10}


def test_the_table_counts_and_averages_finished_runs_per_criterion(bench) -> None:
    rows = [_row("D", True, 100), _row("D", False, 250), _row("C", True, 80),
            _row("C", True, 120, status="failed")]  # a crashed run is not averaged
    head, rule, line = bench.table_lines(rows, ["reducer"], ["D", "C"])
    assert head.startswith("| environment | D: identified")
    assert rule.count("|---") == 7
    assert line == "| reducer | 1/2 | 175.0 | 17.50 | 1/1 | 80.0 | 8.00 |"
