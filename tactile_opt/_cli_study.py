"""``tactile-opt study``, ``reproduce`` and ``figures``: sweeps into the results store, and the
short results table a study ends with (one row per environment and strategy, with its options,
of the study's plan, from what the store holds)."""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

from tactile_opt._cli_support import in_range
from tactile_opt.runs import defaults as d
from tactile_opt.studies.plan import Case
from tactile_opt.studies.report import wilson_interval
from tactile_opt.studies.store import ResultStore

__all__ = ["DEFAULT_FIGURES", "DEFAULT_STORE", "add_study", "results_rows", "results_table"]

#: Default results store and figure folder of ``study``, ``figures`` and ``reproduce``.
DEFAULT_STORE = "results/studies.sqlite"
DEFAULT_FIGURES = "results"
#: Help of ``--out`` (see :func:`tactile_opt.studies.figures.figures_folder`).
OUT_HELP = (
    "figure folder: results (results/figures/, ignored by git), paper (paper/figures/, the "
    "tracked reproduction) or any FOLDER"
)


def _mean_sd(values: list[float]) -> tuple[float, float]:
    if not values:
        return math.nan, math.nan
    return statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else 0.0


def _strategy_label(case: Case) -> str:
    return case.id.split("/")[2]


def results_rows(store: ResultStore, cases: Sequence[Case]) -> list[dict[str, Any]]:
    """Per environment and strategy of ``cases``: runs done and failed, identified (count,
    rate and its 95 % Wilson interval), and mean ± sd (1σ over runs) of touches, path [m] and
    modelled motion time [s] over the runs done."""
    ids = {c.id: c for c in cases}
    groups: dict[tuple[str, str], list[Any]] = defaultdict(list)
    study = cases[0].study if cases else None
    for row in store.iter_rows(study):
        if row.id in ids:
            groups[(row.case.env, _strategy_label(row.case))].append(row)
    out = []
    for (env, strategy), rows in groups.items():
        done = [r for r in rows if r.status == "done"]
        k = sum(bool(r.metrics.get("identified")) for r in done)
        lo, hi = wilson_interval(k, len(done)) if done else (math.nan, math.nan)
        entry: dict[str, Any] = {
            "env": env,
            "strategy": strategy,
            "runs": len(done),
            "failed": len(rows) - len(done),
            "identified": k,
            "rate": k / len(done) if done else math.nan,
            "rate_ci95": [lo, hi],
        }
        for key in ("touches", "path_length_m", "motion_time_s"):
            mean, sd = _mean_sd([float(r.metrics[key]) for r in done])
            entry[key] = {"mean": mean, "sd_1sigma": sd}
        out.append(entry)
    return out


def results_table(study: str, rows: list[dict[str, Any]]) -> list[str]:
    """The rows of :func:`results_rows` as text lines, with a header saying what the numbers
    are."""
    if not rows:
        return [f"{study}: no finished cases in the store"]
    lines = [
        f"{study} results (identified: count, rate [95 % Wilson interval]; "
        "others: mean ± 1σ over the runs done; motion time modelled)",
        f"  {'env':10s} {'strategy':22s} {'runs':>4s}  {'identified':22s} "
        f"{'touches':>13s} {'path [m]':>13s} {'motion [s]':>13s}",
    ]
    for r in rows:
        lo, hi = r["rate_ci95"]
        rate = f"{100 * r['rate']:3.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"
        ident = f"{r['identified']}/{r['runs']} {rate}"
        cells = [
            f"{r[k]['mean']:6.1f} ± {r[k]['sd_1sigma']:4.1f}"
            if k != "path_length_m"
            else f"{r[k]['mean']:6.2f} ± {r[k]['sd_1sigma']:4.2f}"
            for k in ("touches", "path_length_m", "motion_time_s")
        ]
        failed = f"  ({r['failed']} failed)" if r["failed"] else ""
        lines.append(
            f"  {r['env']:10s} {r['strategy']:22s} {r['runs']:4d}  {ident:22s} "
            f"{cells[0]:>13s} {cells[1]:>13s} {cells[2]:>13s}{failed}"
        )
    return lines


def _study_configs(args: argparse.Namespace) -> list:
    from tactile_opt.studies import get_study
    from tactile_opt.studies.catalogue import ARM_STUDIES, EXTENSION_STUDIES, PAPER_STUDIES

    if args.name in ("all", "reproduce"):
        names: tuple[str, ...] = PAPER_STUDIES
    elif args.name == "beyond":
        names = EXTENSION_STUDIES
    elif args.name == "arm":
        names = ARM_STUDIES
    else:
        names = (args.name,)
    if getattr(args, "with_extensions", False):
        names = (*names, *EXTENSION_STUDIES)
    configs = []
    for name in names:
        config = get_study(name)
        changes = {}
        if args.trials is not None:
            changes["trials"] = args.trials
        if args.max_touches is not None:
            changes["max_touches"] = args.max_touches
        configs.append(config.replace(**changes) if changes else config)
    return configs


def _cmd_study(args: argparse.Namespace) -> int:
    from tactile_opt.studies import ResultStore, plan, run_study

    configs = _study_configs(args)
    plans = [plan(config) for config in configs]  # every plan is checked before any case runs
    as_json = getattr(args, "json", False)
    say = (lambda *_: None) if as_json else print
    failed, report = 0, []
    with ResultStore(args.store) as store:
        for config, cases in zip(configs, plans, strict=True):
            summary = run_study(
                config,
                store,
                workers=args.workers,
                executor=args.executor,
                scheduler=args.scheduler,
                resume=args.resume,
                progress=sys.stderr.isatty() and not (args.quiet or as_json),
            )
            say(summary.describe())
            for case_id, error in summary.failures:
                say(f"  failed: {case_id}: {error}")
            failed += summary.failed
            rows = results_rows(store, cases)
            say("\n".join(results_table(config.name, rows)))
            report.append(
                {
                    "study": config.name,
                    "cases": summary.total,
                    "already_done": summary.skipped,
                    "run": summary.done,
                    "failed": summary.failed,
                    "wall_s": summary.wall_s,
                    "failures": [list(f) for f in summary.failures],
                    "results": rows,
                }
            )
        if args.csv:
            store.export_csv(args.csv)
            say(f"CSV written to {args.csv}")
        if args.parquet:
            from tactile_opt.studies.export import export_parquet

            say(f"Parquet written to {export_parquet(store, args.parquet)}")
    say(f"results in {args.store}")
    if as_json:
        print(json.dumps({"store": args.store, "studies": report}, indent=2))
    if getattr(args, "out", None):
        _write_figures(args.store, args.out)
    return 1 if failed else 0


def _write_figures(store: str, out: str) -> None:
    from tactile_opt.studies import ResultStore, make_figures
    from tactile_opt.studies.figures import figures_folder

    with ResultStore(store) as db:
        for path in make_figures(db, figures_folder(out)):
            print(f"wrote {path}")


def _cmd_figures(args: argparse.Namespace) -> int:
    from pathlib import Path

    if not Path(args.store).is_file():
        print(f"tactile-opt: error: no results store {args.store}", file=sys.stderr)
        return 2
    _write_figures(args.store, args.out)
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    args.name = "all"
    status = _cmd_study(args)
    if args.out:
        from tactile_opt.studies.figures import figures_folder, make_figure8

        print(f"wrote {make_figure8(figures_folder(args.out))}")
    return status


def _add_sweep_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--trials",
        type=in_range(d.COUNT_RANGE),
        default=None,
        help="trials per case (default: the study's)",
    )
    p.add_argument(
        "--max-touches",
        type=in_range(d.COUNT_RANGE),
        default=None,
        help="override the touch limit (default: the study's)",
    )
    p.add_argument("--workers", type=in_range(d.COUNT_RANGE), default=1, help="worker processes")
    p.add_argument(
        "--executor",
        choices=["process", "dask", "serial"],
        default="process",
        help="local process pool, Dask distributed, or in-process",
    )
    p.add_argument("--scheduler", default=None, help="Dask scheduler ADDRESS (--executor dask)")
    p.add_argument("--resume", action="store_true", help="skip the cases already done")
    p.add_argument("--store", default=DEFAULT_STORE, help="SQLite results store")
    p.add_argument("--csv", default=None, help="also export the whole store to this CSV file")
    p.add_argument("--parquet", help="also export the whole store to this Parquet file (pyarrow)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


#: The output paths of a sweep, checked before it runs (dest → "file" or "dir").
_SWEEP_OUTPUTS = {"store": "file", "csv": "file", "parquet": "file"}


def add_study(sub: Any) -> None:
    from tactile_opt.studies.catalogue import ARM_STUDIES, EXTENSION_STUDIES, PAPER_STUDIES

    ps = sub.add_parser("study", help="run a study sweep into the results store")
    ps.add_argument(
        "name",
        help=f"{' | '.join(PAPER_STUDIES)} | all (those four, the paper's) | "
        f"{' | '.join(EXTENSION_STUDIES)} | beyond (those three) | {' | '.join(ARM_STUDIES)} | "
        "arm (those two, on the MuJoCo arm) | FILE.toml",
    )
    _add_sweep_options(ps)
    ps.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object (per study: counts and the results table)",
    )
    ps.set_defaults(func=_cmd_study, out=None, _outputs=_SWEEP_OUTPUTS)

    pr = sub.add_parser(
        "reproduce", help="run all four paper studies, then draw the figures and tables"
    )
    _add_sweep_options(pr)
    pr.add_argument("--out", default=DEFAULT_FIGURES, help=OUT_HELP)
    pr.add_argument(
        "--with-extensions",
        action="store_true",
        help="also run our beyond_* studies (info-gain and GPIS beside Best Cone in the "
        "Figure 5, irregular and Table I settings)",
    )
    pr.set_defaults(func=_cmd_reproduce, _outputs={**_SWEEP_OUTPUTS, "out": "dir"})

    pf = sub.add_parser("figures", help="draw the study figures and tables from the store")
    pf.add_argument("--store", default=DEFAULT_STORE, help="SQLite results store (read)")
    pf.add_argument("--out", default=DEFAULT_FIGURES, help=OUT_HELP)
    pf.set_defaults(func=_cmd_figures, _outputs={"out": "dir"})
