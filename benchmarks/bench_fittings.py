"""Pipe fittings the map has never seen (issue 15): every family, random draws, per strategy.

Usage::

    python benchmarks/bench_fittings.py [--draws 20] [--first-draw 100] [--workers 2]
        [--families reducer,elbow90] [--strategies best-cone,info-gain] [--max-touches 250]
        [--store out/bench_fittings.sqlite] [--report fittings] [--report-only]

For every family of :data:`tactile_opt.environments.FITTING_FAMILIES`, ``--draws`` random
draws (draw seeds ``first-draw .. first-draw + draws - 1``, default 100–119: fresh seeds never
used to choose any setting) × every strategy, at 1 mm noise, 1 % tolerance and the oracle stop
(every wall identified within 1 %), plus the built-in junction on the same run seeds as the
reference. Draw ``k`` of a family runs with run seed ``k``; the junction's trial ``k`` too.

Cases go through the study runner (:func:`tactile_opt.studies.run_study`) into a SQLite store:
the sweep is parallel (``--workers``) and resumable (run the same command again and only the
missing cases run; a case that raised is stored with its error and reported, not re-run unless
``--retry-failed``). ``benchmarks/results/fittings.md`` is written from the store alone, so
``--report-only`` rebuilds it without running anything; ``--report NAME`` writes
``results/NAME.md`` instead (a second set of draws beside the first).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from _run_tables import MISSING, comma_names, write_report

from tactile_opt.environments import FITTING_FAMILIES
from tactile_opt.runs import RunSpec
from tactile_opt.studies import ResultStore, run_study
from tactile_opt.studies.plan import Case

ROOT = Path(__file__).resolve().parent
STUDY = "bench_fittings"
REFERENCE = "junction"
STRATEGIES = ("best-cone", "info-gain")
#: Families held to the touch-ratio goal (≤ 2× the junction's mean touches).
RATIO_GOAL_FAMILIES = ("reducer", "eccentric_reducer", "elbow45", "elbow90")
RATIO_GOAL = 2.0
IDENTIFIED_GOAL = 0.9
#: Draw seeds whose runs were traced to diagnose a failure that a later change fixed (so not
#: fresh for the families named); the report says which of its draws these are.
DIAGNOSED: dict[int, tuple[str, ...]] = {
    7101: ("reducer", "elbow45"),
    7113: ("elbow45",),
    7205: ("reducer",),
}


def cases(
    families: Sequence[str],
    strategies: Sequence[str],
    draws: Sequence[int],
    max_touches: int,
) -> list[Case]:
    """The plan: ``family@draw`` × strategy for every draw, and the junction with run seed
    ``draw`` × strategy (trial = index of the draw)."""
    out = []
    for strategy in strategies:
        for env in (*families, REFERENCE):
            for trial, draw in enumerate(draws):
                name = env if env == REFERENCE else f"{env}@{draw}"
                spec = RunSpec.from_flat(
                    {
                        "env": name,
                        "strategy": strategy,
                        "noise": 0.001,
                        "tolerance": 0.01,
                        "stop": "oracle",
                        "max_touches": max_touches,
                    }
                )
                out.append(Case(STUDY, trial, draw, spec))
    return out


def _family(env: str) -> str:
    return env.split("@", 1)[0]


def load_rows(store: ResultStore, plan: Sequence[Case]) -> list[dict[str, Any]]:
    """One flat row per planned case found in the store: family, strategy, status, error and
    the run's metrics."""
    wanted = {c.id for c in plan}
    rows = []
    for row in store.iter_rows(STUDY):
        if row.id not in wanted:
            continue
        error = None
        if row.error:
            lines = [ln for ln in row.error.strip().splitlines() if ln.strip()]
            error = lines[-1] if lines else row.error
        rows.append(
            {
                "family": _family(row.case.env),
                "env": row.case.env,
                "strategy": row.case.strategy,
                "status": row.status,
                "error": error,
                "wall_s": row.wall_s,
                "commit": row.git_commit,
                **row.metrics,
            }
        )
    return rows


def _mean(vals: Sequence[float]) -> float:
    return float(np.mean(vals)) if len(vals) else float("nan")


def _cell(value: float, fmt: str = ".1f") -> str:
    return MISSING if not np.isfinite(value) else format(value, fmt)


def family_stats(rows: Sequence[dict[str, Any]], family: str, strategy: str) -> dict[str, Any]:
    """Counts and means of one family and strategy. Means are over the runs that finished
    (identified or stopped at a limit); a crashed run counts as not identified."""
    rs = [r for r in rows if r["family"] == family and r["strategy"] == strategy]
    done = [r for r in rs if r["status"] == "done"]
    ok = [r for r in done if r.get("identified")]
    return {
        "n": len(rs),
        "identified": len(ok),
        "rate": len(ok) / len(rs) if rs else float("nan"),
        "touches": _mean([r["touches"] for r in done]),
        "touches_ok": _mean([r["touches"] for r in ok]),
        "path": _mean([r["path_length_m"] for r in done]),
        "motion": _mean([r["motion_time_s"] for r in done]),
        "wall": _mean([r["wall_s"] for r in done if r["wall_s"] is not None]),
    }


def table_lines(
    rows: Sequence[dict[str, Any]], families: Sequence[str], strategies: Sequence[str]
) -> list[str]:
    """The per family and strategy table, with the touch ratio to the junction and both goals."""
    lines = [
        "| family | strategy | identified | ≥ 90 % | touches (all) | touches (ok) | path m | "
        "motion time s | wall s/run | touches / junction | ≤ 2× |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in strategies:
        ref = family_stats(rows, REFERENCE, s)
        for f in (*families, REFERENCE):
            st = family_stats(rows, f, s)
            if not st["n"]:
                continue
            met = "met" if st["rate"] >= IDENTIFIED_GOAL else "missed"
            ratio = st["touches"] / ref["touches"] if ref["n"] else float("nan")
            goal = MISSING
            if f in RATIO_GOAL_FAMILIES and np.isfinite(ratio):
                goal = "met" if ratio <= RATIO_GOAL else "missed"
            lines.append(
                f"| {f} | {s} | {st['identified']}/{st['n']} ({100 * st['rate']:.0f} %) | "
                f"{met} | {_cell(st['touches'])} | {_cell(st['touches_ok'])} | "
                f"{_cell(st['path'], '.2f')} | {_cell(st['motion'])} | "
                f"{_cell(st['wall'], '.0f')} | "
                f"{_cell(ratio, '.2f') if f != REFERENCE else '1'} | {goal} |"
            )
    return lines


def commit_lines(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Which commit of the code ran each family and strategy (a store can hold rows of
    several: a re-run of one strategy keeps the other's rows)."""
    seen: dict[str, set[str]] = {}
    for r in rows:
        key = f"{r['family']}/{r['strategy']}"
        full = r.get("commit") or "unknown"
        head, _, rest = full.partition("+")
        seen.setdefault(key, set()).add(head[:7] + (f"+{rest}" if rest else ""))
    by_commit: dict[str, list[str]] = {}
    for key, commits in sorted(seen.items()):
        by_commit.setdefault(", ".join(sorted(commits)), []).append(key)
    return ["", "Code measured (git commit, `+dirty`: with uncommitted changes): "
            + "; ".join(f"{c}: {', '.join(keys)}" for c, keys in sorted(by_commit.items()))
            + "."]


def failure_lines(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Every run that was not identified: crashed runs with their error, the others counted
    by stop reason."""
    reasons: dict[str, int] = {}
    crashed = []
    for r in rows:
        if r["status"] != "done":
            crashed.append(f"- {r['env']} / {r['strategy']}: {r['error']}")
        elif not r.get("identified"):
            key = f"{r['family']}/{r['strategy']}: {r['stop_reason']}"
            reasons[key] = reasons.get(key, 0) + 1
    out = []
    if reasons:
        out += ["", "Not identified, by stop reason: "
                + "; ".join(f"{k} ×{v}" for k, v in sorted(reasons.items())) + "."]
    if crashed:
        out += ["", "Runs that raised (stored with their error):", *crashed]
    return out


def near_miss_lines(rows: Sequence[dict[str, Any]], tolerance: float = 0.01) -> list[str]:
    """Of the runs not identified, per family and strategy: how many mapped every wall with
    its true kind, and the worst dimension error of each (what was left was the noise, not
    the kinds)."""
    out: dict[str, list[float]] = {}
    missed: dict[str, int] = {}
    for r in rows:
        if r["status"] != "done" or r.get("identified"):
            continue
        key = f"{r['family']}/{r['strategy']}"
        missed[key] = missed.get(key, 0) + 1
        walls = (r.get("walls") or {}).values()
        if walls and all(w.get("matched") and w.get("max_error") is not None for w in walls):
            out.setdefault(key, []).append(max(float(w["max_error"]) for w in walls))
    if not missed:
        return []
    parts = []
    for key in sorted(missed):
        errs = sorted(out.get(key, []))
        worst = f" (worst error {', '.join(f'{100 * e:.1f}' for e in errs)} %)" if errs else ""
        parts.append(f"{key}: {len(errs)} of {missed[key]}{worst}")
    return ["", "Not identified, but every wall mapped with its true kind (the worst dimension "
            f"error of each such run; the tolerance is {100 * tolerance:.0f} %): "
            + "; ".join(parts) + "."]


def report(args: argparse.Namespace, rows: Sequence[dict[str, Any]], n_planned: int) -> Path:
    """Write ``results/<args.report>.md`` from the stored rows."""
    draws = f"{args.first_draw}–{args.first_draw + args.draws - 1}"
    seen = [f"{d} ({', '.join(fams)})" for d, fams in sorted(DIAGNOSED.items())
            if args.first_draw <= d < args.first_draw + args.draws]
    fresh = ("fresh: never used to choose a setting" if not seen else
             "traced to diagnose failures that later changes fixed: " + ", ".join(seen)
             + "; the others never used to choose a setting")
    cmd = (
        f"python benchmarks/bench_fittings.py --draws {args.draws} --first-draw "
        f"{args.first_draw} --families {','.join(args.families)} --strategies "
        f"{','.join(args.strategies)} --max-touches {args.max_touches} --workers {args.workers}"
        + ("" if args.report == "fittings" else f" --report {args.report}")
    )
    lines = [
        "## Pipe fittings from random draws (issue 15)",
        "",
        f"Command: `{cmd}` ({len(rows)} of {n_planned} planned runs in the store).",
        "",
        f"Each family of the fittings library drawn with draw seeds {draws} ({fresh}), "
        "run seed = draw seed; the junction on the same run seeds is the "
        f"reference. 1 mm noise; stop when the oracle finds every wall within 1 %, or at "
        f"{args.max_touches} touches / 60 m of path. Means over the runs that finished "
        "(identified or not; \"ok\": identified only). Goals (issue 15): identified in ≥ 90 % "
        f"of the runs of every family; {', '.join(RATIO_GOAL_FAMILIES)} need ≤ 2× the "
        "junction's mean touches (all runs, same strategy).",
        "",
        *table_lines(rows, args.families, args.strategies),
        *failure_lines(rows),
        *near_miss_lines(rows),
        *commit_lines(rows),
    ]
    if len(rows) < n_planned:
        lines += ["", f"Incomplete: {n_planned - len(rows)} planned runs are not in the store "
                  "yet (run the same command again to resume)."]
    return write_report(args.report, lines)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--first-draw", type=int, default=100)
    ap.add_argument("--families", default=",".join(FITTING_FAMILIES))
    ap.add_argument("--strategies", default=",".join(STRATEGIES))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-touches", type=int, default=250)
    ap.add_argument("--store", type=Path, default=ROOT.parent / "out" / "bench_fittings.sqlite")
    ap.add_argument("--report", default="fittings", help="results/NAME.md to write")
    ap.add_argument("--retry-failed", action="store_true")
    ap.add_argument("--report-only", action="store_true")
    args = ap.parse_args(argv)
    from tactile_opt.exploration import STRATEGIES as ALL

    args.families = comma_names(args.families, list(FITTING_FAMILIES), "family")
    args.strategies = comma_names(args.strategies, list(ALL), "strategy")
    draws = range(args.first_draw, args.first_draw + args.draws)
    plan = cases(args.families, args.strategies, draws, args.max_touches)
    args.store.parent.mkdir(parents=True, exist_ok=True)
    with ResultStore(args.store) as store:
        if not args.report_only:
            summary = run_study(
                plan, store, workers=args.workers, resume=True,
                retry_failed=args.retry_failed, progress=True,
            )
            print(summary.describe())
        rows = load_rows(store, plan)
    report(args, rows, len(plan))


if __name__ == "__main__":
    main()
