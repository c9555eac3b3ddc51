"""Every family of the fittings library, over random draws: does the arm reach every wall?

For each family of ``tactile_opt.environments.FITTING_FAMILIES`` and each draw seed, the script
draws the environment (``fitting(family, seed)``: loading it checks that no construction
surface bounds the reachable free space), estimates the reachable fraction of every wall
(2000 random probe paths from the workspace, ``reach_report``) and runs ``--paths`` random
straight probe paths from the start (those of ``tactile-opt probe``) to see that every wall is
touched.

The placement rules (stroke along the axis, or the longest chord through a bend with 0.3 r
clearance) were developed on draws 0-5; the default draws reported here are 100-119.

Run ``python benchmarks/fitting_reach.py [--draws 20] [--first 100] [--paths 150]``; it writes
``benchmarks/results/fitting_reach.md``.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from tactile_opt.environments import FITTING_FAMILIES, fitting, reach_report
from tactile_opt.probing import GeometricProbe

RESULTS = Path(__file__).parent / "results" / "fitting_reach.md"


def probe_labels(env, n_paths: int, seed: int, restart_every: int = 10) -> list[str]:
    """Touch labels of random straight probe paths (after a touch, away from the wall); every
    ``restart_every`` paths the tip restarts at a random free point of the workspace."""
    rng = np.random.default_rng(seed)
    probe = GeometricProbe(env, rng=rng, noise=0.001)
    labels, away = [], None
    for i in range(n_paths):
        if i % restart_every == 0:
            probe.reset(env.workspace.sample(rng, 1, within=env.contains)[0])
            away = None
        d = rng.normal(size=3)
        if away is not None and d @ away < 0:
            d = -d
        r = probe.move_line(d / np.linalg.norm(d))
        away = None if r.touch is None else -r.touch.approach
        if r.touch is not None:
            labels.append(r.touch.label)
    return labels


def family_row(family: str, seeds: range, n_paths: int) -> tuple[str, list[str]]:
    fractions: list[float] = []
    touched_all, leaks, failures, lines = 0, 0, 0, []
    tic = time.perf_counter()
    for seed in seeds:
        try:
            env = fitting(family, seed)
        except Exception as exc:  # a failed draw is recorded, the sweep goes on
            failures += 1
            lines.append(f"| {family} | {seed} | draw failed: {type(exc).__name__}: {exc} | | |")
            continue
        rep = reach_report(env)
        leaks += bool(rep.leaks())
        fractions += list(rep.walls.values())
        labels = probe_labels(env, n_paths, seed)
        walls = [s.label for s in env.walls]
        counts = {w: labels.count(w) for w in walls}
        touched_all += all(counts.values())
        fr = ", ".join(f"{w} {100 * rep.walls[w]:.0f} %" for w in walls)
        tc = ", ".join(f"{w} {c}" for w, c in counts.items())
        lines.append(
            f"| {family} | {seed} | {fr} | {tc} | {'yes' if all(counts.values()) else 'NO'} |"
        )
    n = len(seeds)
    f = np.array(fractions) if fractions else np.array([np.nan])
    took = time.perf_counter() - tic
    row = (
        f"| {family} | {n - failures}/{n} | {touched_all}/{n} | {leaks} | "
        f"{100 * np.min(f):.1f} % | {100 * np.median(f):.1f} % | {took:.0f} s |"
    )
    return row, lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--first", type=int, default=100, help="first draw seed")
    ap.add_argument("--paths", type=int, default=150, help="probe paths per draw")
    args = ap.parse_args()
    seeds = range(args.first, args.first + args.draws)
    rows, details = [], []
    for family in FITTING_FAMILIES:
        row, lines = family_row(family, seeds, args.paths)
        print(row, flush=True)
        rows.append(row)
        details += lines
    cmd = "python benchmarks/fitting_reach.py"
    if (args.draws, args.first, args.paths) != (20, 100, 150):
        cmd += f" --draws {args.draws} --first {args.first} --paths {args.paths}"
    text = [
        "# Fittings library: reach over random draws",
        "",
        f"Command: `{cmd}` (from the repository root). Draw seeds "
        f"{seeds.start}-{seeds.stop - 1} (the arm placement was developed on draws 0-5).",
        "",
        "Reachable fraction of a wall: share of 2000 random probe paths from the workspace "
        "whose first contact is on it (`reach_report`, warning under 2 %). Touched: every wall "
        f"touched by {args.paths} random straight probe paths (1 mm noise; the tip restarts at a "
        "random free point of the workspace every 10 paths). "
        "Leaks: draws where a construction surface bounds the reachable free space.",
        "",
        "| family | drawn | every wall touched | leaks | min reachable fraction | median | time |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
        "<details><summary>per draw</summary>",
        "",
        "| family | seed | reachable fractions | touches | all |",
        "|---|---|---|---|---|",
        *details,
        "",
        "</details>",
        "",
        f"Machine: {platform.machine()}, CPython {platform.python_version()}, numpy "
        f"{np.__version__}; 2 shared cores.",
    ]
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text("\n".join(text) + "\n", encoding="utf-8")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
