"""The ``tactile-opt`` command line.

Subcommands import their heavy dependencies lazily, so ``tactile-opt --help`` stays fast.
Library code never prints; this module is where results meet the terminal.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from tactile_opt._cli_views import add_explore_view_options, add_report_command, write_run_page
from tactile_opt.errors import TactileOptError

if TYPE_CHECKING:
    from tactile_opt.exploration.record import MappedSummary
    from tactile_opt.geometry import Primitive

__all__ = ["main", "study_script"]

log = logging.getLogger("tactile_opt")


def _environment(args: argparse.Namespace):
    from tactile_opt.environments import get

    env = get(args.env, seed=getattr(args, "seed", None))  # a fitting family draws with --seed
    if getattr(args, "irregular", 0.0):
        env = env.with_irregular_walls(
            args.irregular, correlation_length=args.correlation_length, seed=args.seed
        )
    if getattr(args, "eccentricity", 0.0):
        label = "main_bore" if "main_bore" in env.labels else env.walls[0].label
        env = env.with_elliptic_bore(label, args.eccentricity)
    return env


def _cmd_env(args: argparse.Namespace) -> int:
    from tactile_opt.environments import describe, dumps, get
    from tactile_opt.environments.describe import catalogue, render, render_catalogue

    if args.action == "list":
        rows = catalogue()
        print(json.dumps(rows, indent=2) if args.json else render_catalogue(rows))
        return 0
    if args.name is None:
        raise SystemExit(f"tactile-opt env {args.action}: give an environment name or FILE.toml")
    env = get(args.name, seed=args.seed)
    if args.action == "export":
        text = dumps(env)
        if args.output:
            from tactile_opt._io import write_text

            write_text(args.output, text)
        else:
            sys.stdout.write(text)
        return 0
    info = describe(env)
    print(json.dumps(info, indent=2) if args.json else render(info))
    return 0


def _cmd_probe(args: argparse.Namespace) -> int:
    from tactile_opt.probing import GeometricProbe, MotionTimeModel

    env = _environment(args)
    rng = np.random.default_rng(args.seed)
    probe = GeometricProbe(env, rng=rng, noise=args.noise, tip_radius=args.tip_radius)
    results = []
    progress = None
    if not args.json and args.paths >= 200 and sys.stderr.isatty():
        from tqdm import tqdm

        progress = tqdm(total=args.paths, unit="path", desc="probing")
    away = None  # after a touch, draw directions from the hemisphere facing away from the wall
    for _ in range(args.paths):
        d = rng.normal(size=3)
        if away is not None and d @ away < 0:
            d = -d
        r = probe.move_line(d / np.linalg.norm(d))
        results.append(r)
        away = None if r.touch is None else -r.touch.approach
        if progress is not None:
            progress.update()
    if progress is not None:
        progress.close()
    touches = [r.touch for r in results if r.touch is not None]
    length = sum(r.length for r in results)
    timing = MotionTimeModel()
    summary = {
        "env": env.name,
        "paths": len(results),
        "touches": len(touches),
        "path_length_m": length,
        "motion_time_s": timing.time(length, len(touches)),
        "by_label": {lab: sum(t.label == lab for t in touches) for lab in env.labels},
        "touch_points": [
            {"label": t.label, "point": t.point.tolist(), "true_point": t.true_point.tolist()}
            for t in touches
        ],
    }
    if args.figure:
        from tactile_opt.plotting import plot_probe_run

        plot_probe_run(env, results, args.figure, seed=args.seed)
        summary["figure"] = str(args.figure)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(
        f"{env.name}: {len(results)} random probe paths from {env.start.tolist()} "
        f"(seed {args.seed})"
    )
    print(f"{'#':>3s}  {'status':10s} {'label':14s} {'x':>9s} {'y':>9s} {'z':>9s}  {'travel':>7s}")
    for i, r in enumerate(results):
        if r.touch is not None:
            x, y, z = r.touch.point
            print(
                f"{i:3d}  contact    {r.touch.label or '-':14s} {x:9.4f} {y:9.4f} {z:9.4f}"
                f"  {r.length:7.3f}"
            )
        else:
            print(f"{i:3d}  {r.status:10s} {'-':14s} {'':>9s} {'':>9s} {'':>9s}  {r.length:7.3f}")
    per = ", ".join(f"{k}: {v}" for k, v in summary["by_label"].items() if v)
    print(
        f"{len(touches)} touches ({per}); path {length:.3f} m; "
        f"motion time {summary['motion_time_s']:.1f} s at {timing.speed * 100:.1f} cm/s"
    )
    if args.figure:
        print(f"figure written to {args.figure}")
    return 0


def _cmd_explore(args: argparse.Namespace) -> int:
    from tactile_opt.exploration import explore

    env = _environment(args)
    options = {}
    if args.spacing is not None:
        options["spacing"] = args.spacing
    progress = None
    if not args.json and sys.stderr.isatty():
        from tqdm import tqdm

        progress = tqdm(total=args.max_touches, unit="touch", desc=f"{args.strategy}")

    def tick(info: dict) -> None:
        if progress is not None:
            progress.n = info["touches"]
            progress.set_postfix(path=f"{info['path_length']:.2f} m", refresh=False)
            progress.refresh()

    prober = None
    if args.prober == "arm":
        from tactile_opt.sim import MujocoProber

        prober = MujocoProber(env, rng=np.random.default_rng(args.seed), medium=args.medium)
    elif args.medium != "vacuum":
        from tactile_opt.errors import InvalidInputError

        raise InvalidInputError(
            f"--medium {args.medium} needs --prober arm (the geometric probe has no dynamics)"
        )
    # The map is of the ball tip's centres: judge it against the walls eroded by the tip
    # radius (each radius less the tip radius), as the arm-driven Table I does.
    truth_env = env if prober is None else env.eroded(prober.tip_radius)
    record = explore(
        truth_env,
        args.strategy,
        seed=args.seed,
        noise=args.noise,
        tolerance=args.tolerance,
        stop=args.stop,
        prober=prober,
        strategy_options=options,
        max_touches=args.max_touches,
        max_path=args.max_path,
        callback=tick,
    )
    if progress is not None:
        progress.close()
    if args.figure:
        from tactile_opt.plotting import plot_runs

        plot_runs(env, [record], args.figure, seed=args.seed, truth=args.truth)
    html = write_run_page(env, record, args)
    if args.json:
        out = record.summary()
        out["primitives"] = [
            {
                "kind": p.kind,
                "params": p.params.tolist(),
                "dimensions": p.dimensions,
                "std": p.std,
                "n_points": p.n_points,
                "matched_label": p.matched_label,
                "closest_label": p.closest_label,
                "closest_error": p.closest_error,
                "relations": list(p.relations),
                "point_indices": list(p.point_indices),
            }
            for p in record.primitives
        ]
        out["touch_labels"] = list(record.touch_labels)  # true wall of each touch, in order
        if args.figure:
            out["figure"] = str(args.figure)
        if html:
            out["html"] = html
        if prober is not None:
            out["simulated_time"] = prober.elapsed
            out["medium"] = prober.medium.name
        print(json.dumps(out, indent=2))
        return 0
    verdict = "identified" if record.identified else f"NOT identified ({record.stop_reason})"
    print(
        f"{env.name} / {args.strategy} / seed {args.seed}: {verdict} "
        f"(stop rule: {args.stop}, tolerance {args.tolerance:g})"
    )
    print(
        f"  touches {record.n_touches}, path {record.path_length:.3f} m, "
        f"motion time {record.motion_time:.1f} s, "
        f"median compute {1e3 * float(np.median(record.compute_times)):.1f} ms per step"
    )
    if prober is not None:
        print(f"  arm: simulated time {prober.elapsed:.1f} s in {prober.medium.name}")
    truth = truth_env.ground_truth
    if prober is not None:
        print(f"  (map of the tip centre, tip radius {1e3 * prober.tip_radius:g} mm: true "
              "dimensions below are of the walls eroded by it)")
    for p in record.primitives:
        # a wall it identifies (within tolerance), else "~wall" for the closest one
        label = p.matched_label or (f"~{p.closest_label}" if p.closest_label else "-")
        wall = p.matched_label or p.closest_label
        known = wall is not None and wall in truth
        if p.kind == "plane":
            dims, ref = _plane_line(p, truth[wall] if known else None)
        else:
            dims = ", ".join(
                f"{k} {v:.5f} ± {1.96 * p.std.get(k, float('nan')):.5f}"
                for k, v in p.dimensions.items()
            )
            ref = ""
            if known:
                true_dims = truth[wall].dimensions()
                ref = "  (true " + ", ".join(f"{k} {v:.5f}" for k, v in true_dims.items()) + ")"
        print(f"  #{p.id:<3d} {p.kind:9s} {p.n_points:3d} pts  -> {label:13s} {dims}{ref}")
    if args.figure:
        print(f"figure written to {args.figure}")
    if html:
        print(f"interactive page written to {html}")
    return 0


def _plane_line(summary: MappedSummary, truth: Primitive | None) -> tuple[str, str]:
    """The explore report's text of a fitted plane: its normal with the 95 % cone (the largest
    angle of the normal's confidence ellipse) [°], and the angle to the true normal."""
    from tactile_opt.geometry.frames import axis_angle
    from tactile_opt.segmentation import confidence_quantiles

    normal = np.asarray(summary.params[3:6], dtype=float)
    cone = float("nan")
    if summary.covariance is not None:
        cov = np.asarray(summary.covariance, dtype=float)[3:6, 3:6]
        if np.all(np.isfinite(cov)):
            top = max(float(np.linalg.eigvalsh(cov)[-1]), 0.0)
            cone = confidence_quantiles(0.95, 1)[1] * np.sqrt(top)
    text = "normal (" + ", ".join(f"{c:+.4f}" for c in normal) + f") ± {np.degrees(cone):.2f}°"
    if truth is None:
        return text, ""
    true_normal = np.asarray(truth.to_params()[3:6], dtype=float)
    return text, f"  (true normal {np.degrees(axis_angle(normal, true_normal)):.2f}° away)"


#: Default results store and figure folder of ``study``, ``figures`` and ``reproduce``.
DEFAULT_STORE = "results/studies.sqlite"
DEFAULT_FIGURES = "results"
_OUT_HELP = ("figure folder: results (default: results/figures/, ignored by git), paper "
             "(paper/figures/, the tracked reproduction) or any FOLDER")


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
    for config in configs:  # every config and plan is checked before any case runs
        plan(config)
    failed = 0
    with ResultStore(args.store) as store:
        for config in configs:
            summary = run_study(
                config,
                store,
                workers=args.workers,
                executor=args.executor,
                scheduler=args.scheduler,
                resume=args.resume,
                progress=sys.stderr.isatty() and not args.quiet,
            )
            print(summary.describe())
            for case_id, error in summary.failures:
                print(f"  failed: {case_id}: {error}")
            failed += summary.failed
        if args.csv:
            store.export_csv(args.csv)
            print(f"CSV written to {args.csv}")
        if args.parquet:
            from tactile_opt.studies.export import export_parquet

            print(f"Parquet written to {export_parquet(store, args.parquet)}")
    print(f"results in {args.store}")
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
    p.add_argument("--trials", type=int, default=None, help="trials per case (default: study's)")
    p.add_argument("--max-touches", type=int, default=None, help="override the touch limit")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument(
        "--executor",
        choices=["process", "dask", "serial"],
        default="process",
        help="local process pool (default), Dask distributed, or in-process",
    )
    p.add_argument("--scheduler", default=None, help="Dask scheduler ADDRESS (--executor dask)")
    p.add_argument("--resume", action="store_true", help="skip the cases already done")
    p.add_argument("--store", default=DEFAULT_STORE, help=f"SQLite store (default {DEFAULT_STORE})")
    p.add_argument("--csv", default=None, help="also export the whole store to this CSV file")
    p.add_argument("--parquet", help="also export the whole store to this Parquet file (pyarrow)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def _cmd_tune_gains(args: argparse.Namespace) -> int:
    from pathlib import Path

    from tactile_opt.control.study import StudyConfig, run_gain_study

    config = StudyConfig.quick(args.seed) if args.quick else StudyConfig(seed=args.seed)
    res = run_gain_study(Path(args.out), config)
    d, t = res["mujoco"]["default"], res["mujoco"]["tuned"]
    print(f"tuned gains written to {Path(args.out) / 'gains.json'}")
    for method, run in res["runs"].items():
        g = run["gains"]
        print(
            f"  {method:7s} loss {run['loss']:.4f} after {run['n_evaluations']} evaluations "
            f"(default {res['default']['loss']:.4f}): K {g['stiffness']:.1f} N/m, "
            f"D {g['damping']:.2f} N·s/m"
        )
    for name, m in (("default", d), ("tuned", t)):
        print(
            f"  MuJoCo {name:7s}: time/touch {m['time_median']:.3f} s, "
            f"peak force {m['peak_force_median']:.2f} N, "
            f"error {1e3 * m['error_median']:.4f} mm, "
            f"false touches {m['false_touches']}/{len(m['time'])}"
        )
    for fig in res["figures"]:
        print(f"figure written to {fig}")
    return 0


def _parser() -> argparse.ArgumentParser:
    from tactile_opt import __version__

    p = argparse.ArgumentParser(
        prog="tactile-opt",
        description="Tactile robotic mapping of unknown surfaces (Mazzini et al., ROSE 2009).",
    )
    p.add_argument("--version", action="version", version=f"tactile-opt {__version__}")
    p.add_argument("-v", "--verbose", action="count", default=0, help="more logging")
    sub = p.add_subparsers(dest="command", required=True)

    pe = sub.add_parser("env", help="list, show or export environments")
    pe.add_argument("action", choices=["list", "show", "export"])
    pe.add_argument(
        "name", nargs="?", help="junction | generic | lab-tank | FAMILY[@SEED] | FILE.toml"
    )
    pe.add_argument("-o", "--output", help="write the export to this file")
    pe.add_argument("--json", action="store_true", help="print JSON (show, list)")
    pe.add_argument("--seed", type=int, default=None, help="draw of a fitting family (default 0)")
    pe.set_defaults(func=_cmd_env)

    pp = sub.add_parser("probe", help="cast random probe paths and report the touches")
    pp.add_argument("--env", default="junction", help="junction | generic | lab-tank | FILE.toml")
    pp.add_argument("--paths", type=int, default=20, help="number of straight probe motions")
    pp.add_argument("--seed", type=int, default=0, help="seed of directions, noise and walls")
    pp.add_argument("--noise", type=float, default=0.001, help="contact noise sigma [m]")
    pp.add_argument("--tip-radius", type=float, default=0.0, help="ball tip radius [m]")
    pp.add_argument(
        "--irregular",
        type=float,
        default=0.0,
        help="wall irregularity as a fraction of the radius (0.01 = 1 %%)",
    )
    pp.add_argument(
        "--correlation-length",
        type=float,
        default=0.05,
        help="correlation length of irregular walls [m]",
    )
    pp.add_argument(
        "--eccentricity",
        type=float,
        default=0.0,
        help="make the main bore elliptic with this eccentricity",
    )
    pp.add_argument("--json", action="store_true", help="print one JSON object")
    pp.add_argument("--figure", help="write a 3-D picture (PNG) here")
    pp.set_defaults(func=_cmd_probe)

    px = sub.add_parser("explore", help="map an environment by touch with a strategy")
    px.add_argument("--env", default="junction", help="junction | generic | lab-tank | FILE.toml")
    px.add_argument(
        "--strategy", default="best-cone", help="usd | random | semi-random | best-cone"
    )
    px.add_argument("--seed", type=int, default=0, help="seed of the run")
    px.add_argument("--noise", type=float, default=0.001, help="touch noise sigma [m]")
    px.add_argument(
        "--tolerance",
        type=float,
        default=0.01,
        help="relative identification tolerance (0.01 = 1 %%)",
    )
    px.add_argument(
        "--stop",
        choices=["oracle", "confidence"],
        default="oracle",
        help=(
            "oracle: the paper's ground-truth rule; "
            "confidence: the map's own simultaneous 95 %% CIs"
        ),
    )
    px.add_argument("--spacing", type=float, default=None, help="USD lattice spacing [m]")
    px.add_argument(
        "--prober",
        choices=["geometric", "arm"],
        default="geometric",
        help="geometric: exact contacts plus noise; arm: the MuJoCo arm (encoder-only touches, "
        "simulated time)",
    )
    px.add_argument(
        "--medium",
        default="vacuum",
        help="fluid around the arm (with --prober arm): vacuum | air | water | sucrose "
        "(60 wt %% sucrose, a viscous well fluid); see tactile_opt.sim.medium",
    )
    px.add_argument("--max-touches", type=int, default=250)
    px.add_argument("--max-path", type=float, default=60.0, help="[m]")
    px.add_argument(
        "--irregular",
        type=float,
        default=0.0,
        help="wall irregularity as a fraction of the radius (0.01 = 1 %%)",
    )
    px.add_argument(
        "--correlation-length",
        type=float,
        default=0.05,
        help="correlation length of irregular walls [m]",
    )
    px.add_argument(
        "--eccentricity",
        type=float,
        default=0.0,
        help="make the main bore elliptic with this eccentricity",
    )
    px.add_argument("--json", action="store_true", help="print one JSON object")
    px.add_argument("--figure", help="write a Figure 8-style 3-D picture (PNG) here")
    add_explore_view_options(px)
    px.set_defaults(func=_cmd_explore)

    ps = sub.add_parser("study", help="run a study sweep into the results store")
    ps.add_argument(
        "name",
        help="fig5 | irregular | eccentricity | table1 | all (the paper's four) | "
        "beyond_fig5 | beyond_irregular | beyond_table1 | beyond (those three) | "
        "irregular_arm | eccentricity_arm | arm (those two, on the MuJoCo arm) | FILE.toml",
    )
    _add_sweep_options(ps)
    ps.set_defaults(func=_cmd_study, out=None)

    pr = sub.add_parser(
        "reproduce", help="run all four paper studies, then draw the figures and tables"
    )
    _add_sweep_options(pr)
    pr.add_argument("--out", default=DEFAULT_FIGURES, help=_OUT_HELP)
    pr.add_argument(
        "--with-extensions",
        action="store_true",
        help="also run our beyond_* studies (info-gain and GPIS beside Best Cone in the "
        "Figure 5, irregular and Table I settings)",
    )
    pr.set_defaults(func=_cmd_reproduce)

    pf = sub.add_parser("figures", help="draw the study figures and tables from the store")
    pf.add_argument("--store", default=DEFAULT_STORE, help=f"SQLite store ({DEFAULT_STORE})")
    pf.add_argument("--out", default=DEFAULT_FIGURES, help=_OUT_HELP)
    pf.set_defaults(func=_cmd_figures)
    add_report_command(sub, DEFAULT_STORE)
    pg = sub.add_parser(
        "tune-gains", help="tune the impedance gains by JAX gradients and validate in MuJoCo"
    )
    pg.add_argument("--quick", action="store_true", help="a small run (a few minutes)")
    pg.add_argument("--out", default="paper/gains", help="output folder (JSON and figures)")
    pg.add_argument("--seed", type=int, default=0)
    pg.set_defaults(func=_cmd_tune_gains)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``tactile-opt``; returns the exit status."""
    args = _parser().parse_args(argv)
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    if getattr(args, "paths", 1) < 1:
        print("tactile-opt: error: --paths must be >= 1", file=sys.stderr)
        return 2
    try:
        return int(args.func(args))
    except TactileOptError as exc:
        print(f"tactile-opt: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into `head`: not an error of ours
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


def study_script(name: str, argv: Sequence[str] | None = None) -> int:
    """``python studies/NAME.py [options]``: the same as ``tactile-opt study NAME [options]``."""
    rest = list(sys.argv[1:] if argv is None else argv)
    return main(["study", name, *rest])


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
