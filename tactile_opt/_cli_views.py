"""The command line's wiring of the interactive views: ``explore --html/--truth`` and the
``report`` subcommand (kept here, apart from :mod:`tactile_opt.cli`, so that it is re-wired in
one place: each flag calls one library function).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_explore_view_options", "add_report_command", "write_run_page"]


def add_explore_view_options(p: argparse.ArgumentParser) -> None:
    """``--html FILE`` (:func:`tactile_opt.plotting.run_html.run_page`) and
    ``--truth/--no-truth`` (the true walls in ``--figure`` and ``--html``)."""
    p.add_argument("--html", help="write an interactive page (3-D map, replay slider) here")
    p.add_argument("--truth", action=argparse.BooleanOptionalAction, default=True,
                   help="draw the true walls in --figure and --html")  # fmt: skip


def write_run_page(env: Any, record: Any, args: argparse.Namespace) -> str | None:
    """Write ``explore --html``'s page (if asked for); returns its path."""
    if not args.html:
        return None
    from tactile_opt.plotting.run_html import run_page

    return str(run_page(env, record, args.html, seed=args.seed, truth=args.truth))


def _cmd_report(args: argparse.Namespace) -> int:
    from tactile_opt.studies import ResultStore, report
    from tactile_opt.studies.html_report import write_html_report

    if not Path(args.store).is_file():
        print(f"tactile-opt: error: no results store {args.store}", file=sys.stderr)
        return 2
    with ResultStore(args.store) as db:
        if not args.html:
            sys.stdout.write(report.merge_report(db))
            return 0
        print(f"report written to {write_html_report(db, args.html)}")
    return 0


def add_report_command(sub: Any, default_store: str) -> None:
    """``tactile-opt report [--store S] [--html FILE]``: every study of the store as Markdown
    on stdout, or on one self-contained page
    (:func:`tactile_opt.studies.html_report.write_html_report`)."""
    pt = sub.add_parser("report", help="every study in the store: Markdown on stdout, or --html")
    pt.add_argument("--store", default=default_store, help=f"SQLite store ({default_store})")
    pt.add_argument("--html", help="write one self-contained interactive page here")
    pt.set_defaults(func=_cmd_report)
