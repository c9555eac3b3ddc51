"""Two checkouts side by side on the same seeds: success rate and mean touches (issue 15).

Usage::

    python benchmarks/bench_models_regression.py --baseline PATH [--seeds 10] [--workers 2]
        [--envs junction generic] [--strategies best-cone usd] [--extra ...]

Runs ``tactile-opt explore --json`` (oracle stop, 1 mm noise, 1 % tolerance) for every
environment × strategy × seed, once with this checkout's package and once with the
``--baseline`` checkout's (e.g. a worktree at main's commit: ``git worktree add --detach
/tmp/main_wt main``), interleaved in one run so that both see the same machine load, and
writes ``benchmarks/results/models_regression.md``: per environment and strategy, the runs
identified and the mean touches of each checkout, and their ratio. ``--extra`` adds CLI
arguments to every run (e.g. ``--eccentricity 0.5``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"


def one(tree: Path, env: str, strategy: str, seed: int, extra: list[str]) -> dict[str, Any]:
    """One run of ``tree``'s package; its metrics (or the error)."""
    cmd = [sys.executable, "-m", "tactile_opt.cli", "explore", "--env", env, "--strategy",
           strategy, "--seed", str(seed), "--json", *extra]
    environ = {**os.environ, "PYTHONPATH": str(tree), "MPLBACKEND": "Agg",
               "JAX_PLATFORMS": "cpu"}
    # run in the tree: ``python -m`` puts the working directory first on sys.path, ahead of
    # PYTHONPATH, so from another checkout's root that checkout's package would be imported
    proc = subprocess.run(cmd, capture_output=True, text=True, env=environ, check=False,
                          cwd=tree)
    if proc.returncode != 0:
        return {"error": proc.stderr.strip().splitlines()[-1:] or ["?"]}
    return json.loads(proc.stdout)["metrics"]


def imported_from(tree: Path) -> str:
    """Where a run in ``tree`` imports tactile_opt from (it must be ``tree`` itself)."""
    code = "import tactile_opt; print(tactile_opt.__file__)"
    environ = {**os.environ, "PYTHONPATH": str(tree)}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=environ, check=True, cwd=tree)
    return proc.stdout.strip()


def commit_of(tree: Path) -> str:
    """The checkout's git commit (``+dirty`` with uncommitted changes), or ``unknown``."""
    try:
        head = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(tree), "status", "--porcelain",
                                "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def table(rows: dict[tuple[str, str, str], list[dict[str, Any]]], envs, strategies) -> str:
    """The markdown table of the results by environment, strategy and checkout."""
    out = ["| environment | strategy | identified main | identified branch | touches main "
           "| touches branch | ratio |", "|---|---|---|---|---|---|---|"]
    for env in envs:
        for strat in strategies:
            cells = []
            means = []
            for side in ("main", "branch"):
                runs = [r for r in rows[(env, strat, side)] if "error" not in r]
                ok = sum(bool(r.get("identified")) for r in runs)
                cells.append(f"{ok}/{len(rows[(env, strat, side)])}")
                means.append(float(np.mean([r["touches"] for r in runs])) if runs else np.nan)
            ratio = means[1] / means[0] if means[0] else np.nan
            out.append(f"| {env} | {strat} | {cells[0]} | {cells[1]} | {means[0]:.1f} "
                       f"| {means[1]:.1f} | {ratio:.3f} |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--envs", nargs="+", default=["junction", "generic"])
    ap.add_argument("--strategies", nargs="+", default=["best-cone", "usd"])
    ap.add_argument("--extra", nargs=argparse.REMAINDER, default=[])
    ap.add_argument("--out", type=Path, default=RESULTS / "models_regression.md")
    args = ap.parse_args(argv)
    trees = {"main": args.baseline.resolve(), "branch": ROOT}
    for side, tree in trees.items():
        found = imported_from(tree)
        if not found.startswith(str(tree)):
            raise SystemExit(f"{side} checkout {tree} imports tactile_opt from {found}")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(env, strat, side, seed) for env in args.envs for strat in args.strategies
            for seed in seeds for side in ("main", "branch")]
    rows: dict[tuple[str, str, str], list[dict[str, Any]]] = {
        (e, s, side): [] for e in args.envs for s in args.strategies for side in trees
    }
    with ThreadPoolExecutor(args.workers) as pool:
        futures = {j: pool.submit(one, trees[j[2]], j[0], j[1], j[3], args.extra) for j in jobs}
        for (env, strat, side, seed), fut in futures.items():
            res = fut.result()
            rows[(env, strat, side)].append(res)
            print(env, strat, side, seed, res.get("identified"), res.get("touches"),
                  res.get("error", ""), flush=True)
    command = "python benchmarks/bench_models_regression.py " + " ".join(argv or sys.argv[1:])
    text = (f"# Main and branch side by side\n\nCommand: `{command}`; seeds {seeds.start}–"
            f"{seeds.stop - 1}, oracle stop, 1 mm noise, 1 % tolerance; main = "
            f"{commit_of(trees['main'])}, branch = {commit_of(trees['branch'])}.\n\n"
            f"{table(rows, args.envs, args.strategies)}\n")
    RESULTS.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
