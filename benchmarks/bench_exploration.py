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
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT.parent))  # run from a checkout without installing

from _run_tables import failure_lines, write_report  # noqa: E402

from tactile_opt.environments import get  # noqa: E402
from tactile_opt.exploration import STRATEGIES, explore  # noqa: E402

ENVS = ("junction", "generic")


def one(args: tuple[str, str, int, int]) -> dict:
    env_name, strategy, seed, max_touches = args
    rec = explore(get(env_name), strategy, seed=seed, max_touches=max_touches)
    ct = np.asarray(rec.compute_times)
    at60 = float(np.median(ct[40:80])) if len(ct) >= 80 else float("nan")
    return {
        **rec.summary(),
        "compute_median_s": float(np.median(ct)),
        "compute_at60_s": at60,
        "compute_max_s": float(ct.max()) if ct.size else 0.0,
    }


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
        "| env | strategy | success | touches (all) | path m (all) | touches (ok) | "
        "path m (ok) | motion time s (ok) | compute/step median ms | at 40–80 touches ms |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for e in ENVS:
        for s in STRATEGIES:
            rs = [r for r in rows if r["env"] == e and r["strategy"] == s]
            ok = [r for r in rs if r["identified"]]

            def ms(vals: list[float]) -> str:
                if not vals:
                    return "–"
                return f"{np.mean(vals):.1f} ± {np.std(vals, ddof=1) if len(vals) > 1 else 0:.1f}"

            at60 = [r["compute_at60_s"] for r in rs if np.isfinite(r["compute_at60_s"])]
            lines.append(
                f"| {e} | {s} | {len(ok)}/{len(rs)} | {ms([r['touches'] for r in rs])} | "
                f"{ms([r['path_length_m'] for r in rs])} | {ms([r['touches'] for r in ok])} | "
                f"{ms([r['path_length_m'] for r in ok])} | "
                f"{ms([r['motion_time_s'] for r in ok])} | "
                f"{1e3 * np.median([r['compute_median_s'] for r in rs]):.1f} | "
                f"{1e3 * np.median(at60) if at60 else float('nan'):.1f} |"
            )
    lines += failure_lines(rows, lambda r: f"{r['env']}/{r['strategy']}")
    write_report("exploration", lines)


if __name__ == "__main__":
    main()
