"""Info-gain's optimality criteria side by side (issue 15): D against the c-optimal C.

Usage::

    python benchmarks/bench_info_criteria.py [--draws 10] [--first-draw 7200] [--workers 2]
        [--envs reducer,eccentric_reducer,elbow45,elbow90,junction,generic] [--criteria D,C]
        [--max-touches 250] [--store out/bench_info_criteria.sqlite] [--report-only]

``D`` values a touch by the decrease of ``½ log det Σ`` of the primitive it lands on; ``C`` by
the decrease of ``½ log`` of the marginal variance of the one judged dimension farthest from
the tolerance (:mod:`tactile_opt.exploration.information`): a reducer's taper is judged on its
half-angle, an elbow's bend on its radii, and C spends no touch on their pose. Each
environment family of the fittings library is drawn with draw seeds ``first-draw ..
first-draw + draws - 1`` (run seed = draw seed); the built-in junction and generic shape run
with the same run seeds. 1 mm noise, 1 % tolerance, the oracle stop. Both criteria run on the
same cases in one sweep (a resumable SQLite store, as ``bench_fittings``);
``benchmarks/results/info_criteria.md`` is written from the store alone.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from _run_tables import MISSING, comma_names, write_report

from tactile_opt.environments import FITTING_FAMILIES
from tactile_opt.exploration.information import CRITERIA
from tactile_opt.runs import RunSpec
from tactile_opt.studies import ResultStore, run_study
from tactile_opt.studies.plan import Case

ROOT = Path(__file__).resolve().parent
STUDY = "bench_info_criteria"
BUILT_IN = ("junction", "generic")
ENVS = ("reducer", "eccentric_reducer", "elbow45", "elbow90", *BUILT_IN)


def cases(
    envs: Sequence[str], criteria: Sequence[str], draws: Sequence[int], max_touches: int
) -> list[Case]:
    """The plan: every environment × criterion × draw (trial = index of the draw)."""
    out = []
    for criterion in criteria:
        for env in envs:
            for trial, draw in enumerate(draws):
                spec = RunSpec.from_flat(
                    {
                        "env": env if env in BUILT_IN else f"{env}@{draw}",
                        "strategy": "info-gain",
                        "strategy_options": {"criterion": criterion},
                        "noise": 0.001,
                        "tolerance": 0.01,
                        "stop": "oracle",
                        "max_touches": max_touches,
                    }
                )
                out.append(Case(STUDY, trial, draw, spec))
    return out


def load_rows(store: ResultStore, plan: Sequence[Case]) -> list[dict[str, Any]]:
    """One flat row per planned case in the store: family, criterion, status and metrics."""
    wanted = {c.id for c in plan}
    rows = []
    for row in store.iter_rows(STUDY):
        if row.id not in wanted:
            continue
        options = dict(row.case.spec.strategy.options)
        rows.append(
            {
                "family": row.case.env.split("@", 1)[0],
                "criterion": options.get("criterion", "D"),
                "status": row.status,
                "commit": row.git_commit,
                **row.metrics,
            }
        )
    return rows


def table_lines(
    rows: Sequence[dict[str, Any]], envs: Sequence[str], criteria: Sequence[str]
) -> list[str]:
    """Per environment: identified and mean touches / path of each criterion, and C / D."""
    head = "| environment | " + " | ".join(
        f"{c}: identified | {c}: touches | {c}: path m" for c in criteria
    )
    lines = [head + " |", "|---" * (1 + 3 * len(criteria)) + "|"]
    for env in envs:
        cells = [env]
        for c in criteria:
            rs = [r for r in rows if r["family"] == env and r["criterion"] == c
                  and r["status"] == "done"]
            ok = sum(bool(r.get("identified")) for r in rs)
            touches = [float(r["touches"]) for r in rs]
            path = [float(r["path_length_m"]) for r in rs]
            cells += [
                f"{ok}/{len(rs)}" if rs else MISSING,
                f"{np.mean(touches):.1f}" if rs else MISSING,
                f"{np.mean(path):.2f}" if rs else MISSING,
            ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def report(args: argparse.Namespace, rows: Sequence[dict[str, Any]], n_planned: int) -> Path:
    """Write ``results/info_criteria.md`` from the stored rows."""
    cmd = (
        f"python benchmarks/bench_info_criteria.py --draws {args.draws} --first-draw "
        f"{args.first_draw} --envs {','.join(args.envs)} --criteria {','.join(args.criteria)} "
        f"--max-touches {args.max_touches} --workers {args.workers}"
    )
    commits = sorted({str(r["commit"]) for r in rows})
    lines = [
        "## Info-gain: the D-optimal against the c-optimal criterion (issue 15)",
        "",
        f"Command: `{cmd}` ({len(rows)} of {n_planned} planned runs in the store; code "
        f"{', '.join(commits)}).",
        "",
        f"Draw and run seeds {args.first_draw}–{args.first_draw + args.draws - 1}; 1 mm noise, "
        f"1 % tolerance, the oracle stop, at most {args.max_touches} touches. Touches and path "
        "are means over all finished runs (identified or not).",
        "",
        *table_lines(rows, args.envs, args.criteria),
    ]
    if len(rows) < n_planned:
        lines += ["", f"Incomplete: {n_planned - len(rows)} planned runs are not in the store "
                  "yet (run the same command again to resume)."]
    return write_report("info_criteria", lines)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=10)
    ap.add_argument("--first-draw", type=int, default=7200)
    ap.add_argument("--envs", default=",".join(ENVS))
    ap.add_argument("--criteria", default="D,C")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-touches", type=int, default=250)
    ap.add_argument(
        "--store", type=Path, default=ROOT.parent / "out" / "bench_info_criteria.sqlite"
    )
    ap.add_argument("--report-only", action="store_true")
    args = ap.parse_args(argv)
    args.envs = comma_names(args.envs, [*FITTING_FAMILIES, *BUILT_IN], "environment")
    args.criteria = comma_names(args.criteria, list(CRITERIA), "criterion")
    draws = range(args.first_draw, args.first_draw + args.draws)
    plan = cases(args.envs, args.criteria, draws, args.max_touches)
    args.store.parent.mkdir(parents=True, exist_ok=True)
    with ResultStore(args.store) as store:
        if not args.report_only:
            summary = run_study(plan, store, workers=args.workers, resume=True, progress=True)
            print(summary.describe())
        rows = load_rows(store, plan)
    report(args, rows, len(plan))


if __name__ == "__main__":
    main()
