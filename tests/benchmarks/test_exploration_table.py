"""The exploration benchmark's table on synthetic runs: no ``nan`` cell, the compute window."""

from __future__ import annotations

import numpy as np
import pytest
from bench_scripts import load_benchmark


@pytest.fixture(scope="module")
def bench():
    """``benchmarks/bench_exploration.py`` as a module."""
    return load_benchmark("bench_exploration")


def _row(bench, env, strategy, compute_s):
    """A row as :func:`bench_exploration.one` makes it, from a run's per-step compute [s]."""
    ct = np.asarray(compute_s)
    return {
        "env": env,
        "strategy": strategy,
        "touches": ct.size,
        "path_length_m": 0.1 * ct.size,
        "motion_time_s": 5.0 * ct.size,
        "identified": True,
        "stop_reason": "identified",
        "compute_median_s": float(np.median(ct)),
        "compute_window_s": bench.window_median(ct, *bench.WINDOW),
    }


def _cells(line):
    return [c.strip() for c in line.strip("|").split("|")]


def test_window_median_needs_the_whole_window(bench):
    start, stop = bench.WINDOW
    ramp = np.arange(200) * 1e-3  # step k took k ms
    assert bench.window_median(ramp[:stop], start, stop) == pytest.approx(
        1e-3 * (start + stop - 1) / 2
    )
    assert bench.window_median(ramp, start, stop) == bench.window_median(ramp[:stop], start, stop)
    assert np.isnan(bench.window_median(ramp[: stop - 1], start, stop))
    with pytest.raises(ValueError, match="0 <= start < stop"):
        bench.window_median(ramp, 5, 5)


def test_row_without_a_full_window_shows_a_dash_and_a_note(bench):
    rng = np.random.default_rng(3)
    # the runs of generic/info-gain in benchmarks/results/exploration.md: all shorter than the
    # window's end (32 and 56 steps at seeds 0 and 1); best-cone's second run passes it
    short = [rng.uniform(1e-3, 5e-3, n) for n in (32, 56)]
    long = [rng.uniform(1e-3, 9e-3, n) for n in (57, 133, 90)]
    rows = [_row(bench, "generic", "info-gain", ct) for ct in short]
    rows += [_row(bench, "generic", "best-cone", ct) for ct in long]
    lines = bench.table_lines(rows, envs=("generic",), strategies=("info-gain", "best-cone"))
    text = "\n".join(lines)
    assert "nan" not in text.lower()
    header, _, info_gain, best_cone, blank, note = lines
    start, stop = bench.WINDOW
    assert _cells(header)[-1] == f"at steps {start}–{stop - 1} ms" and blank == ""
    assert _cells(info_gain)[:2] == ["generic", "info-gain"]
    assert _cells(info_gain)[-1] == bench.MISSING
    # the median over the runs that took the whole window, of each run's window median
    expected = np.median([np.median(ct[start:stop]) for ct in long if ct.size >= stop])
    assert _cells(best_cone)[-1] == f"{1e3 * expected:.1f}"
    assert _cells(best_cone)[-2] == f"{1e3 * np.median([np.median(ct) for ct in long]):.1f}"
    assert note.endswith(f"{bench.MISSING} where no run took {stop} steps: generic/info-gain.")


def test_note_has_no_dash_clause_when_every_row_has_a_value(bench):
    rows = [_row(bench, "junction", "usd", np.full(100, 2e-3))]
    lines = bench.table_lines(rows, envs=("junction",), strategies=("usd",))
    assert _cells(lines[2])[-1] == "2.0"
    assert "where no run" not in lines[-1] and lines[-1].endswith("that took all of them.")
