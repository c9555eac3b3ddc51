"""Benchmark of fit-and-grow segmentation: accuracy over random touch sets and the time of one
incremental map update.

Run from the repository root::

    python benchmarks/bench_segmentation.py [--cases 50] [--seed 0] [--repeats 15]

Writes ``benchmarks/results/segmentation.md``:

* for ``junction()`` and ``generic()`` with 1 mm noise, ``--cases`` random touch sets of 20–80
  touches (rays cast in random directions from random free-space points of the workspace):
  the fraction whose primitives have exactly the walls' kinds (strictly: every wall; and
  "supported": every wall with at least 8 touches), and the confusion table of the oracle and
  truth-free identification statuses;
* the median wall time of one ``MapState.add`` when the map already holds N − 1 touches of
  a random junction touch set (N = 20, 60, 120; ``--repeats`` sets each), and of reading
  ``MapState.primitives`` afterwards (constrained relations are applied lazily there).
"""

from __future__ import annotations

import argparse
import logging
import platform
import time
from collections import Counter
from pathlib import Path

import numpy as np

from tactile_opt.environments import generic, junction
from tactile_opt.segmentation import MapState, random_touch_set
from tactile_opt.segmentation.evaluation import evaluate

SIGMA = 0.001
SIZES = (20, 60, 120)
RESULTS = Path(__file__).parent / "results" / "segmentation.md"


def update_times(n: int, repeats: int, seed: int) -> tuple[float, float, float, float]:
    """Times [ms] of the adds from the (n-2)-th to the (n+2)-th touch — five consecutive adds,
    one of which runs the map's consolidation pass (every 5th add) — and of the ``primitives``
    read after the n-th: (median add, mean add (amortised), worst add, median read)."""
    env = junction()
    adds, reads = [], []
    for seq in np.random.SeedSequence(seed).spawn(repeats):
        rng = np.random.default_rng(seq)
        ts = random_touch_set(env, n + 2, SIGMA, rng)
        m = MapState(SIGMA)
        m.extend(ts.points[: n - 3])
        _ = m.primitives
        for k in range(n - 3, n + 2):
            t0 = time.perf_counter()
            m.add(ts.points[k])
            adds.append(time.perf_counter() - t0)
            if k == n - 1:
                t1 = time.perf_counter()
                _ = m.primitives
                reads.append(time.perf_counter() - t1)
    a = 1e3 * np.asarray(adds)
    return float(np.median(a)), float(a.mean()), float(a.max()), 1e3 * float(np.median(reads))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    lines = [
        "# Segmentation benchmark",
        "",
        f"`python benchmarks/bench_segmentation.py --cases {args.cases} --seed {args.seed} "
        f"--repeats {args.repeats}` on {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}; noise σ = 1 mm.",
        "",
        "## Accuracy over random touch sets (20–80 touches)",
        "",
        "| environment | cases | right kinds (every wall) | right kinds (walls with >= 8 touches)"
        " | median outliers | median segment time [s] |",
        "|---|---|---|---|---|---|",
    ]
    confusion: dict[str, Counter] = {}
    failures: list[str] = []
    for env in (junction(), generic()):
        rows = evaluate(env, args.cases, SIGMA, args.seed, (20, 80))
        strict = np.mean([r.correct for r in rows])
        supp = np.mean([r.correct_supported for r in rows])
        lines.append(
            f"| {env.name} | {len(rows)} | {100 * strict:.0f} % | {100 * supp:.0f} % | "
            f"{np.median([r.n_outliers for r in rows]):.0f} | "
            f"{np.median([r.seconds for r in rows]):.2f} |"
        )
        confusion[env.name] = Counter((r.oracle, r.truth_free) for r in rows)
        failures += [
            f"{r.case_id}: found {list(r.found_kinds)}, walls with >= 8 touches "
            f"{list(r.supported_kinds)}"
            for r in rows if not r.correct_supported
        ]
    lines += ["", "## Oracle vs truth-free identification (tolerance 1 %)", ""]
    lines += ["| environment | both yes | both no | oracle only | truth-free only | agreement |",
              "|---|---|---|---|---|---|"]
    for name, c in confusion.items():
        total = sum(c.values())
        agree = c[(True, True)] + c[(False, False)]
        lines.append(
            f"| {name} | {c[(True, True)]} | {c[(False, False)]} | {c[(True, False)]} | "
            f"{c[(False, True)]} | {100 * agree / total:.0f} % |"
        )
    lines += ["", "## Time of one incremental update (junction)", "",
              "Five consecutive adds around each size (one of every five runs the consolidation "
              "pass), over `--repeats` touch sets.", "",
              "| touches | median `add` [ms] | mean `add` (amortised) [ms] | worst `add` [ms] | "
              "median `primitives` read [ms] |",
              "|---|---|---|---|---|"]
    for n in SIZES:
        med, mean, worst, read_ms = update_times(n, args.repeats, args.seed)
        lines.append(f"| {n} | {med:.1f} | {mean:.1f} | {worst:.1f} | {read_ms:.1f} |")
    lines += ["", "## Cases with the wrong kinds (walls with >= 8 touches)", ""]
    lines += [f"- {f}" for f in failures] or ["- none"]
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
