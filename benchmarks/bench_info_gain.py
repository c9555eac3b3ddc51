"""Info-gain vs Best Cone vs GPIS, the truth-free stop and the Cramér–Rao floor (issue 9).

Usage::

    python benchmarks/bench_info_gain.py [--seeds 20] [--workers 2] [--max-touches 250]
        [--max-touches-confidence 400]

In ``junction()`` and ``generic()`` at 1 mm noise and 1 % tolerance, ``--seeds`` trials each,
all in one run: ``best-cone``, ``info-gain`` and ``gpis`` with the paper's (oracle) stop, and
``info-gain`` with the truth-free stop (``stop="confidence"``) whose false stops (stopped, but
not identified by the oracle) are counted; the truth-free runs get their own touch limit
(``--max-touches-confidence``: covering the junction's 2.6 m stroke takes ~200 touches). The
Cramér–Rao floor of each environment is
reported beside every strategy. Writes ``benchmarks/results/info_gain.md``.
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
from tactile_opt.exploration import crb_floor, explore  # noqa: E402

ENVS = ("junction", "generic")
RUNS = (
    ("best-cone", "oracle"),
    ("info-gain", "oracle"),
    ("gpis", "oracle"),
    ("info-gain", "confidence"),
)


def one(args: tuple[str, str, str, int, int]) -> dict:
    env_name, strategy, stop, seed, max_touches = args
    tic = time.perf_counter()
    rec = explore(get(env_name), strategy, seed=seed, stop=stop, max_touches=max_touches)
    return {
        **rec.summary(),
        "stop": stop,
        "oracle_ok": bool(rec.oracle_identified),
        "wall_s": time.perf_counter() - tic,
    }


def _ms(vals: list[float]) -> str:
    if not vals:
        return "–"
    sd = np.std(vals, ddof=1) if len(vals) > 1 else 0.0
    return f"{np.mean(vals):.1f} ± {sd:.1f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-touches", type=int, default=250)
    ap.add_argument("--max-touches-confidence", type=int, default=400)
    args = ap.parse_args()
    floors = {e: crb_floor(get(e), 0.01, 0.001) for e in ENVS}
    limit = {"oracle": args.max_touches, "confidence": args.max_touches_confidence}
    jobs = [
        (e, s, stop, seed, limit[stop])
        for s, stop in RUNS
        for e in ENVS
        for seed in range(args.seeds)
    ]
    # the slow strategies first, so that the pool's last jobs are short
    jobs.sort(key=lambda j: j[1] == "info-gain")
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(one, jobs, chunksize=1))
    wall = time.perf_counter() - t0
    lines = [
        "## Info-gain, truth-free stopping and the Cramér–Rao floor (issue 9)",
        "",
        f"Command: `python benchmarks/bench_info_gain.py --seeds {args.seeds} "
        f"--workers {args.workers} --max-touches {args.max_touches} "
        f"--max-touches-confidence {args.max_touches_confidence}` "
        f"({len(rows)} runs in {wall:.0f} s wall on {args.workers} workers).",
        "",
        "1 mm noise, 1 % tolerance; `oracle`: stop when every wall is identified by the oracle "
        f"(the paper's rule), else at {args.max_touches} touches / 60 m; `confidence`: the "
        f"truth-free stop, else at {args.max_touches_confidence} touches. Touches and path: "
        "mean ± sd over all runs (a failed run counts with its touches at the limit). "
        "Ratios are to Best Cone's mean in the same environment (goal: <= 0.7); "
        "floor ratio = mean touches / CRB floor.",
        "",
        "### Cramér–Rao floor",
        "",
        "| env | floor (touches) | per wall: touches (bound, best design found) |",
        "|---|---|---|",
    ]
    for e in ENVS:
        f = floors[e]
        per = "; ".join(
            f"{w.label} ({w.kind}, dof {w.dof}): {w.touches} ({w.bound:.2f}, {w.design:.2f})"
            for w in f.walls
        )
        lines.append(f"| {e} | {f.touches} | {per} |")
    lines += [
        "",
        "### Strategies side by side",
        "",
        "| env | strategy | stop | success | touches | median touches | path m | touches / BC | "
        "path / BC | touches / floor | wall s / run |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    verdict = []
    for e in ENVS:
        bc = [r for r in rows if r["env"] == e and r["strategy"] == "best-cone"]
        bc_t = np.mean([r["touches"] for r in bc])
        bc_p = np.mean([r["path_length_m"] for r in bc])
        bc_ok = sum(r["identified"] for r in bc)
        for s, stop in RUNS:
            rs = [r for r in rows if r["env"] == e and r["strategy"] == s and r["stop"] == stop]
            ok = sum(r["identified"] for r in rs)
            t = [r["touches"] for r in rs]
            p = [r["path_length_m"] for r in rs]
            w = [r["wall_s"] for r in rs]
            lines.append(
                f"| {e} | {s} | {stop} | {ok}/{len(rs)} | {_ms(t)} | {np.median(t):.0f} | "
                f"{_ms(p)} | {np.mean(t) / bc_t:.2f} | {np.mean(p) / bc_p:.2f} | "
                f"{np.mean(t) / floors[e].touches:.1f} | {np.mean(w):.1f} |"
            )
            if s == "info-gain" and stop == "oracle":
                met = ok >= bc_ok and np.mean(t) <= 0.7 * bc_t and np.mean(p) <= 0.7 * bc_p
                verdict.append(
                    f"{e}: success {ok} vs {bc_ok}, touches {np.mean(t) / bc_t:.2f}×, "
                    f"path {np.mean(p) / bc_p:.2f}× Best Cone — goal {'met' if met else 'MISSED'}"
                )
    lines += ["", "Goal check (info-gain vs Best Cone): " + "; ".join(verdict) + "."]
    conf = [r for r in rows if r["stop"] == "confidence"]
    lines += ["", '### Truth-free stop (info-gain, `stop="confidence"`)', ""]
    for e in ENVS:
        rs = [r for r in conf if r["env"] == e]
        stopped = [r for r in rs if r["identified"]]
        false = [r for r in stopped if not r["oracle_ok"]]
        rate = len(false) / len(stopped) if stopped else float("nan")
        orc = {
            r["seed"]: r["touches"]
            for r in rows
            if r["env"] == e and r["strategy"] == "info-gain" and r["stop"] == "oracle"
        }
        pair = [(r["touches"], orc[r["seed"]]) for r in stopped if r["seed"] in orc]
        cost = (
            f"; at a true stop it used {np.mean([a for a, _ in pair]):.1f} touches against "
            f"{np.mean([b for _, b in pair]):.1f} for the oracle stop on the same seeds "
            f"({np.mean([a for a, _ in pair]) / np.mean([b for _, b in pair]):.2f}×)"
            if pair
            else ""
        )
        lines.append(
            f"- {e}: stopped by confidence in {len(stopped)}/{len(rs)} runs; false stops "
            f"(not identified by the oracle at the stop) {len(false)}/{len(stopped)} = "
            f"{100 * rate:.0f} % (goal <= 5 %){cost}."
        )
    allstop = [r for r in conf if r["identified"]]
    allfalse = [r for r in allstop if not r["oracle_ok"]]
    if allstop:
        lines.append(
            f"- both: {len(allfalse)}/{len(allstop)} = "
            f"{100 * len(allfalse) / len(allstop):.0f} % false stops."
        )
    lines += failure_lines(rows, lambda r: f"{r['env']}/{r['strategy']}/{r['stop']}")
    write_report("info_gain", lines)


if __name__ == "__main__":
    main()
