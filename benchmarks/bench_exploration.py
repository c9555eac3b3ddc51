"""Exploration strategies side by side (issue 5): success, touches, path, compute per touch.

Usage::

    python benchmarks/bench_exploration.py [--seeds 20] [--workers 2] [--max-touches 250]

Runs every strategy on ``junction()`` and ``generic()`` at 1 mm noise with the paper's stopping
rule (every wall identified within 1 % by the oracle), ``--seeds`` trials each, and writes
``benchmarks/results/exploration.md``. Compute per step is the time of the map update plus the
choice of the next path, measured inside each run.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT.parent))  # run from a checkout without installing

from _run_tables import (  # noqa: E402
    MISSING,
    failure_lines,
    median_ms_cell,
    window_median,
    write_report,
)

from tactile_opt.environments import get  # noqa: E402
from tactile_opt.exploration import STRATEGIES, explore  # noqa: E402

ENVS = ("junction", "generic")
#: Steps ``start .. stop - 1`` (0-based) of the compute column "at steps 40–79"; a run counts
#: there only if it took all of them. A step is one chosen path (nearly always one touch).
WINDOW = (40, 80)


def one(args: tuple[str, str, int, int]) -> dict:
    env_name, strategy, seed, max_touches = args
    rec = explore(get(env_name), strategy, seed=seed, max_touches=max_touches)
    ct = np.asarray(rec.compute_times)
    return {
        **rec.summary(),
        "compute_median_s": float(np.median(ct)),
        "compute_window_s": window_median(ct, *WINDOW),
        "compute_max_s": float(ct.max()) if ct.size else 0.0,
    }


def window_header() -> str:
    """The header of the windowed compute column."""
    return f"at steps {WINDOW[0]}–{WINDOW[1] - 1} ms"


def window_note(short: Sequence[str]) -> list[str]:
    """The note under the table defining the windowed compute column and naming the rows
    (``env/strategy``) left :data:`MISSING` because none of their runs took all its steps."""
    start, stop = WINDOW
    note = (
        f"Compute at steps {start}–{stop - 1}: each run's median compute per step over those "
        "steps (0-based; a step is the map update plus the choice of the next path, nearly "
        "always one touch), then the median over the runs that took all of them"
    )
    if short:
        note += f"; {MISSING} where no run took {stop} steps: " + ", ".join(short)
    return ["", note + "."]


def _mean_sd(vals: Sequence[float]) -> str:
    if not vals:
        return MISSING
    return f"{np.mean(vals):.1f} ± {np.std(vals, ddof=1) if len(vals) > 1 else 0:.1f}"


def table_lines(
    rows: Sequence[dict[str, Any]],
    envs: Sequence[str] = ENVS,
    strategies: Sequence[str] = tuple(STRATEGIES),
) -> list[str]:
    """The Markdown table (one line per env and strategy, in that order) and its note, from
    the rows of :func:`one`; a cell without a value shows :data:`MISSING`, never ``nan``."""
    lines = [
        "| env | strategy | success | touches (all) | path m (all) | touches (ok) | "
        f"path m (ok) | motion time s (ok) | compute/step median ms | {window_header()} |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    short: list[str] = []
    for e in envs:
        for s in strategies:
            rs = [r for r in rows if r["env"] == e and r["strategy"] == s]
            ok = [r for r in rs if r["identified"]]
            window = median_ms_cell([r["compute_window_s"] for r in rs])
            if window == MISSING:
                short.append(f"{e}/{s}")
            lines.append(
                f"| {e} | {s} | {len(ok)}/{len(rs)} | {_mean_sd([r['touches'] for r in rs])} | "
                f"{_mean_sd([r['path_length_m'] for r in rs])} | "
                f"{_mean_sd([r['touches'] for r in ok])} | "
                f"{_mean_sd([r['path_length_m'] for r in ok])} | "
                f"{_mean_sd([r['motion_time_s'] for r in ok])} | "
                f"{median_ms_cell([r['compute_median_s'] for r in rs])} | {window} |"
            )
    return lines + window_note(short)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-touches", type=int, default=250)
    args = ap.parse_args()
    jobs = [
        (e, s, seed, args.max_touches)
        for e in ENVS
        for s in STRATEGIES
        for seed in range(args.seeds)
    ]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(one, jobs, chunksize=1))
    wall = time.perf_counter() - t0
    lines = [
        "## Exploration strategies (issue 5)",
        "",
        f"Command: `python benchmarks/bench_exploration.py --seeds {args.seeds} "
        f"--workers {args.workers} --max-touches {args.max_touches}` "
        f"({len(rows)} runs in {wall:.0f} s wall on {args.workers} workers).",
        "",
        "1 mm noise; stop when the oracle finds every wall within 1 % (the paper's rule), or at "
        f"{args.max_touches} touches / 60 m of path. Touches and path: mean ± sd over all runs "
        "(successful or not) and over successful runs only.",
        "",
    ]
    lines += table_lines(rows)
    lines += failure_lines(rows, lambda r: f"{r['env']}/{r['strategy']}")
    write_report("exploration", lines)


if __name__ == "__main__":
    main()
