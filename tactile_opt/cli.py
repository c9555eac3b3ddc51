"""The ``tactile-opt`` command line.

Subcommands import their heavy dependencies lazily, so ``tactile-opt --help`` stays fast.
Library code never prints; this module is where results meet the terminal. Every subcommand
is one ``_cmd_*`` function and one ``_add_*`` parser function; a run is built from its
arguments as a :class:`~tactile_opt.runs.RunSpec` and run through :func:`tactile_opt.runs.execute`,
the same front door the studies use. Errors are one line on stderr (exit status 2), Ctrl-C is
one line (exit status 130), and output paths are checked before anything is computed.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from tactile_opt._cli_explore import add_environment_args, add_explore
from tactile_opt._cli_map import add_map
from tactile_opt._cli_study import DEFAULT_STORE, add_study
from tactile_opt._cli_support import Parser, check_outputs, env_help, in_range
from tactile_opt._cli_views import add_report_command
from tactile_opt.errors import TactileOptError
from tactile_opt.runs import defaults as d

__all__ = ["main", "study_script"]

log = logging.getLogger("tactile_opt")


def _environment(args: argparse.Namespace):
    """The environment of ``probe``'s arguments, built as a run builds it (the irregular
    walls drawn from the seed's wall stream; an elliptic bore judged against its elliptic truth
    or its mean-radius cylinder)."""
    from tactile_opt.runs.build import build_environment
    from tactile_opt.runs.spec import EnvironmentSpec

    spec = EnvironmentSpec(args.env, args.irregular, args.correlation_length, args.eccentricity)
    return build_environment(spec, args.seed)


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


def _cmd_tune_gains(args: argparse.Namespace) -> int:
    from pathlib import Path

    from tactile_opt.control.study import GainStudyConfig, run_gain_study

    config = GainStudyConfig.quick(args.seed) if args.quick else GainStudyConfig(seed=args.seed)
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


def _add_probe(sub: Any) -> None:
    pp = sub.add_parser("probe", help="cast random probe paths and report the touches")
    add_environment_args(pp)
    pp.add_argument(
        "--paths", type=in_range(d.COUNT_RANGE), default=20, help="number of straight probe motions"
    )
    pp.add_argument(
        "--seed",
        type=in_range(d.SEED_RANGE),
        default=d.SEED,
        help="seed of directions, noise and walls",
    )
    pp.add_argument(
        "--noise", type=in_range(d.NOISE_RANGE), default=d.NOISE, help="contact noise sigma [m]"
    )
    pp.add_argument(
        "--tip-radius", type=in_range(d.Range(0.0, None)), default=0.0, help="ball tip radius [m]"
    )
    pp.add_argument("--json", action="store_true", help="print one JSON object")
    pp.add_argument("--figure", help="write a 3-D picture (PNG) here")
    pp.set_defaults(func=_cmd_probe, _outputs={"figure": "file"})


def _add_tune_gains(sub: Any) -> None:
    pg = sub.add_parser(
        "tune-gains", help="tune the impedance gains by JAX gradients and validate in MuJoCo"
    )
    pg.add_argument("--quick", action="store_true", help="a small run (a few minutes)")
    pg.add_argument("--out", default="paper/gains", help="output folder (JSON and figures)")
    pg.add_argument("--seed", type=in_range(d.SEED_RANGE), default=0, help="seed of the study")
    pg.set_defaults(func=_cmd_tune_gains, _outputs={"out": "dir"})


def _parser() -> argparse.ArgumentParser:
    from tactile_opt import __version__

    p = Parser(
        prog="tactile-opt",
        description="Tactile robotic mapping of unknown surfaces (Mazzini et al., ROSE 2009).",
    )
    p.add_argument("--version", action="version", version=f"tactile-opt {__version__}")
    p.add_argument("-v", "--verbose", action="count", default=0, help="more logging")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)

    pe = sub.add_parser("env", help="list, show or export environments")
    pe.add_argument("action", choices=["list", "show", "export"])
    pe.add_argument("name", nargs="?", help=env_help())
    pe.add_argument("-o", "--output", help="write the export to this file")
    pe.add_argument("--json", action="store_true", help="print JSON (show, list)")
    pe.add_argument(
        "--seed",
        type=in_range(d.SEED_RANGE),
        default=None,
        help="draw of a fitting family named without @SEED (default 0)",
    )
    pe.set_defaults(func=_cmd_env, _outputs={"output": "file"})

    _add_probe(sub)
    add_explore(sub)
    add_map(sub)
    add_study(sub)
    add_report_command(sub, DEFAULT_STORE)
    _add_tune_gains(sub)
    return p


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``tactile-opt``; returns the exit status (0 done, 1 a study had failed
    cases, 2 bad input or an error, 130 interrupted)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already printed
        return int(exc.code or 0)
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    sub = parser._subparsers._group_actions[0].choices[args.command]  # type: ignore[union-attr]
    args._parser, args._argv = sub, argv
    try:
        check_outputs(parser, args)
        return int(args.func(args))
    except KeyboardInterrupt:
        print("tactile-opt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. piped into `head`: not an error of ours
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (TactileOptError, OSError) as exc:
        print(f"tactile-opt: error: {_one_line(exc)}", file=sys.stderr)
        return 2


def study_script(name: str, argv: Sequence[str] | None = None) -> int:
    """``python studies/NAME.py [options]``: the same as ``tactile-opt study NAME [options]``."""
    rest = list(sys.argv[1:] if argv is None else argv)
    return main(["study", name, *rest])


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
