"""Benchmark of fit-and-grow segmentation: accuracy over random touch sets and the time of one
incremental map update.

Run from the repository root::

    python benchmarks/bench_segmentation.py [--cases 50] [--seed 0] [--repeats 15]
        [--skip-incremental] [--output PATH]

Writes ``benchmarks/results/segmentation.md``:

* for ``junction()`` and ``generic()`` with 1 mm noise, ``--cases`` random touch sets of 20–80
  touches (rays cast in random directions from random free-space points of the workspace),
  segmented in batch (``segment``) and incrementally (``MapState``, one touch at a time in a
  seeded random order): the fraction with the right primitives under three criteria (every
  wall; exactly the walls with at least 8 touches; those walls with the grey zone of fewer
  touches allowed, see :func:`~tactile_opt.segmentation.evaluation.grey_zone_correct`), the
  count of points assigned to two primitives, and the confusion table of the oracle and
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


def accuracy_row(name: str, rows: list) -> str:
    """One row of the accuracy table."""
    pct = [100 * np.mean([getattr(r, f) for r in rows])
           for f in ("correct", "correct_supported", "correct_grey")]
    return (
        f"| {name} | {len(rows)} | {pct[0]:.0f} % | {pct[1]:.0f} % | **{pct[2]:.0f} %** | "
        f"{sum(r.shared for r in rows)} | {np.median([r.n_outliers for r in rows]):.0f} | "
        f"{np.median([r.seconds for r in rows]):.2f} |"
    )


ACCURACY_HEADER = [
    "| environment | cases | every wall | walls with >= 8 touches, exactly | "
    "walls with >= 8 touches, grey zone allowed | points in two primitives | "
    "median outliers | median segment time [s] |",
    "|---|---|---|---|---|---|---|---|",
]
CONFUSION_HEADER = [
    "| environment | both yes | both no | oracle only | truth-free only | agreement |",
    "|---|---|---|---|---|---|",
]


def confusion_row(name: str, rows: list) -> str:
    """One row of the oracle / truth-free confusion table."""
    c = Counter((r.oracle, r.truth_free) for r in rows)
    agree = c[(True, True)] + c[(False, False)]
    return (
        f"| {name} | {c[(True, True)]} | {c[(False, False)]} | {c[(True, False)]} | "
        f"{c[(False, True)]} | {100 * agree / len(rows):.0f} % |"
    )


def failure_lines(rows: list) -> list[str]:
    """The cases that fail the grey-zone criterion, with the touches per wall."""
    return [
        f"- {r.case_id}: found {list(r.found_kinds)}, touches per wall {dict(r.wall_touches)}"
        for r in rows if not r.correct_grey
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--skip-incremental", action="store_true",
                        help="skip the incremental (MapState) accuracy tables (~2 min)")
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    modes = ("batch",) if args.skip_incremental else ("batch", "incremental")
    flag = " --skip-incremental" if args.skip_incremental else ""
    lines = [
        "# Segmentation benchmark",
        "",
        f"`python benchmarks/bench_segmentation.py --cases {args.cases} --seed {args.seed} "
        f"--repeats {args.repeats}{flag}` on {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}; noise σ = 1 mm.",
        "",
        "Three criteria for \"the right primitives\" (a wall is *supported* when it has at "
        "least 8 touches, the seed size):",
        "",
        "* **every wall**: the kinds found are exactly the kinds of all the walls;",
        "* **walls with >= 8 touches, exactly**: the kinds found are exactly the supported "
        "walls' kinds (a correctly found 5–7-touch wall counts as a failure);",
        "* **walls with >= 8 touches, grey zone allowed** (the criterion the issue's 95 % is "
        "judged on): every supported wall is found with its kind, and every primitive found "
        "stands for a distinct wall of its kind (the wall most of its supporting touches lie "
        "on); a wall with fewer than 8 touches may be found or not. Finding a 6-touch wall "
        "correctly is not an error, and finding nothing for it is not one either: a seed needs "
        "8 touches.",
        "",
        "\"Points in two primitives\" counts, over all cases, the points listed as support by "
        "more than one primitive or whose assignment disagrees with the primitive listing them "
        "(must be 0).",
    ]
    tables: dict[str, dict[str, list]] = {}
    for mode in modes:
        tables[mode] = {}
        for env in (junction(), generic()):
            t0 = time.perf_counter()
            tables[mode][env.name] = evaluate(env, args.cases, SIGMA, args.seed, (20, 80),
                                              mode=mode)
            logging.getLogger(__name__).info("%s %s: %.0f s", mode, env.name,
                                             time.perf_counter() - t0)
    titles = {
        "batch": "batch `segment` of each touch set",
        "incremental": "incremental `MapState`, the touches added one at a time in the "
                       "order `default_rng(case seed + 1).permutation` (segment time: all "
                       "the adds)",
    }
    for mode in modes:
        lines += ["", f"## Accuracy over random touch sets (20–80 touches): {titles[mode]}", ""]
        lines += ACCURACY_HEADER
        lines += [accuracy_row(name, rows) for name, rows in tables[mode].items()]
    for mode in modes:
        lines += ["", f"## Oracle vs truth-free identification (tolerance 1 %): {mode}", ""]
        lines += CONFUSION_HEADER
        lines += [confusion_row(name, rows) for name, rows in tables[mode].items()]
    lines += ["", "## Time of one incremental update (junction)", "",
              "Five consecutive adds around each size (one of every five runs the consolidation "
              "pass), over `--repeats` touch sets.", "",
              "| touches | median `add` [ms] | mean `add` (amortised) [ms] | worst `add` [ms] | "
              "median `primitives` read [ms] |",
              "|---|---|---|---|---|"]
    for n in SIZES:
        med, mean, worst, read_ms = update_times(n, args.repeats, args.seed)
        lines.append(f"| {n} | {med:.1f} | {mean:.1f} | {worst:.1f} | {read_ms:.1f} |")
    for mode in modes:
        lines += ["", f"## Cases failing the grey-zone criterion: {mode}", ""]
        fails = [f for rows in tables[mode].values() for f in failure_lines(rows)]
        lines += fails or ["- none"]
    args.output.parent.mkdir(exist_ok=True)
    args.output.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
