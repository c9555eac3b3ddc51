"""The ``map`` subcommand: the map of a touch log recorded elsewhere, and ``--map-out``."""

from __future__ import annotations

import argparse
import json
import warnings
from typing import Any

from tactile_opt.runs import defaults as d

__all__ = ["add_map", "cmd_map", "write_map"]


def write_map(fitted: Any, path: str) -> str:
    """Write ``fitted`` (a :class:`~tactile_opt.maps.FittedMap`) as an environment TOML file."""
    from tactile_opt.maps import save_map

    return str(save_map(fitted, path))


def _figure(fitted: Any, path: str) -> None:
    """A 3-D picture of the map: its touches and walls."""
    import numpy as np

    from tactile_opt.exploration.record import RunRecord
    from tactile_opt.plotting import plot_runs

    env = fitted.with_frame().to_environment()
    n = len(fitted.touches)
    record = RunRecord(
        env=env.name,
        strategy={"name": "touch log"},
        seed=0,
        noise=fitted.sigma,
        tolerance=fitted.tolerance,
        stop_rule="confidence",
        identified=False,
        oracle_identified=False,
        confidence_identified=bool(fitted.extra.get("confidence_identified")),
        stop_reason="touch log",
        touch_points=fitted.touches,
        true_points=fitted.touches,
        touch_labels=(None,) * n,
        path=fitted.touches,
        path_length=0.0,
        motion_time=0.0,
        compute_times=np.zeros(0),
        primitives=tuple(fitted.extra.get("summaries", ())),
    )
    plot_runs(env, [record], path, truth=False)


def cmd_map(args: argparse.Namespace) -> int:
    from tactile_opt.errors import TouchLogWarning
    from tactile_opt.maps import map_json, map_lines, map_touches, read_touch_log

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TouchLogWarning)
        log = read_touch_log(args.touches, skip_bad_rows=args.skip_bad_rows)
    fitted = map_touches(
        log.points,
        args.sigma,
        tolerance=args.tolerance,
        tip_radius=args.tip_radius,
        approach=log.approach,
        source=str(args.touches),
    )
    notes = [str(w.message) for w in caught]
    if args.map_out:
        write_map(fitted, args.map_out)
    if args.figure:
        _figure(fitted, args.figure)
    if args.json:
        out = map_json(fitted)
        out["dropped_rows"] = [{"row": r, "reason": why} for r, why in log.dropped]
        out.update({k: v for k, v in (("map_out", args.map_out), ("figure", args.figure)) if v})
        print(json.dumps(out, indent=2))
        return 0
    print("\n".join([*map_lines(fitted), *(f"  warning: {n}" for n in notes)]))
    if args.map_out:
        print(f"map written to {args.map_out} (tactile-opt env show {args.map_out})")
    if args.figure:
        print(f"figure written to {args.figure}")
    return 0


def add_map(sub: Any) -> None:
    """The ``map`` subcommand's parser."""
    from tactile_opt._cli_support import in_range

    pm = sub.add_parser(
        "map",
        help="map a touch log (CSV or .npy of x, y, z [m]) recorded elsewhere",
        description="Segment, fit (constrained where related) and report touches recorded "
        "elsewhere. Columns: x, y, z, then optionally an order/time column and an approach "
        "direction ax, ay, az (a header may name them).",
    )
    pm.add_argument("touches", help="the touch log (.csv or .npy)")
    pm.add_argument(
        "--sigma", type=in_range(d.NOISE_RANGE), default=d.NOISE, help="touch noise σ [m]"
    )
    pm.add_argument(
        "--tolerance",
        type=in_range(d.TOLERANCE_RANGE),
        default=d.TOLERANCE,
        help="relative tolerance of the truth-free verdict",
    )
    pm.add_argument(
        "--tip-radius",
        type=float,
        default=0.0,
        help="radius of the ball tip [m]: the map is offset by it to the wall",
    )
    pm.add_argument("--skip-bad-rows", action="store_true", help="drop bad rows with a warning")
    pm.add_argument("--json", action="store_true", help="print one JSON object")
    pm.add_argument("--figure", help="write a 3-D picture (PNG) here")
    pm.add_argument("--map-out", metavar="FILE", help="write the map as an environment TOML file")
    pm.set_defaults(func=cmd_map, _outputs={"figure": "file", "map_out": "file"})
