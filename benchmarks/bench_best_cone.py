"""Benchmark of the Best Cone program: median solve time at 10 / 100 / 1000 points.

Run from the repository root::

    python benchmarks/bench_best_cone.py [--repeats 30] [--seed 0]

Writes ``benchmarks/results/best_cone.md``. Times are per call of
``BestConeSolver.solve`` (validation, solve, polishing and the result) after a warm-up call,
so cvxpy's one-off compilation per size bucket is excluded.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from tactile_opt.exploration import AllowedCone, BestConeSolver

SIZES = (10, 100, 1000)
RESULTS = Path(__file__).parent / "results" / "best_cone.md"


def hemisphere_points(rng: np.random.Generator, n: int) -> np.ndarray:
    """Directions within 80° of +z (the convex case: the SOCP applies)."""
    u = rng.normal(size=(n, 3))
    u[:, 2] = np.abs(u[:, 2]) + 0.2 * np.linalg.norm(u[:, :2], axis=1)
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def surrounding_points(rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniform directions (they surround the origin: the non-convex case)."""
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def median_ms(solver, points, allowed, method, repeats) -> float:
    solver.solve(np.zeros(3), points, allowed, method=method)  # warm-up (builds/caches)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        solver.solve(np.zeros(3), points, allowed, method=method)
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    solver = BestConeSolver()
    cap = AllowedCone([0.0, 0.0, -1.0], np.radians(60))
    cases = [
        ("hemisphere", None, ("auto", "socp", "socp-cvxpy", "global")),
        ("hemisphere + allowed cone 60°", cap, ("auto", "socp", "socp-cvxpy", "global")),
        ("surrounding", None, ("auto", "global")),
        ("surrounding + allowed cone 60°", cap, ("auto", "global")),
    ]
    rows = []
    for name, allowed, methods in cases:
        for n in SIZES:
            pts = (surrounding_points if name.startswith("surr") else hemisphere_points)(rng, n)
            for method in methods:
                res = solver.solve(np.zeros(3), pts, allowed, method=method)
                ms = median_ms(solver, pts, allowed, method, args.repeats)
                rows.append((name, n, method, res.method, ms))
    lines = [
        "# Best Cone benchmark",
        "",
        f"`python benchmarks/bench_best_cone.py --repeats {args.repeats} --seed {args.seed}` on "
        f"{platform.machine()} / Python {platform.python_version()} (median of "
        f"{args.repeats} calls after a warm-up; shared 2-core machine, expect noise).",
        "",
        "`auto` = Clarabel-API SOCP, else the global hull method; `socp-cvxpy` = the DPP cvxpy "
        "reference re-solved with new parameters.",
        "",
        "| case | points | method | answered by | median [ms] |",
        "|---|---:|---|---|---:|",
    ]
    lines += [f"| {c} | {n} | `{m}` | {used} | {ms:.3f} |" for c, n, m, used, ms in rows]
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))  # a script, not library code


if __name__ == "__main__":
    main()
