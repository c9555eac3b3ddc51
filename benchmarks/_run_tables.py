"""Pieces shared by the exploration benchmarks' reports: per-run compute windows and their
table cells, failures by stop reason, the machine line, and writing ``results/NAME.md``."""

from __future__ import annotations

import platform
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"

#: A table cell with no value (never ``nan``: a note under the table says why).
MISSING = "–"


def window_median(times: Sequence[float], start: int, stop: int) -> float:
    """Median of one run's per-step times at steps ``start .. stop - 1`` (0-based).

    NaN unless the run took at least ``stop`` steps: a partial window would sample only its
    cheaper, earlier steps, so runs are compared over the same map sizes only.
    """
    ct = np.asarray(times, dtype=float)
    if not 0 <= start < stop:
        raise ValueError(f"window needs 0 <= start < stop, got {start}, {stop}")
    return float(np.median(ct[start:stop])) if ct.size >= stop else float("nan")


def median_ms_cell(values_s: Sequence[float]) -> str:
    """Median of the finite values [s] as milliseconds with one decimal; :data:`MISSING` when
    none is finite (e.g. no run reached the end of its window)."""
    finite = [v for v in values_s if np.isfinite(v)]
    return f"{1e3 * float(np.median(finite)):.1f}" if finite else MISSING


def failure_lines(
    rows: Sequence[dict[str, Any]], group: Callable[[dict[str, Any]], str]
) -> list[str]:
    """``Failures by stop reason: GROUP: REASON ×N; ...`` over the unidentified runs (none if
    every run identified)."""
    reasons: dict[str, int] = {}
    for r in rows:
        if not r["identified"]:
            key = f"{group(r)}: {r['stop_reason']}"
            reasons[key] = reasons.get(key, 0) + 1
    if not reasons:
        return []
    return [
        "",
        "Failures by stop reason: "
        + "; ".join(f"{k} ×{v}" for k, v in sorted(reasons.items()))
        + ".",
    ]


def write_report(name: str, lines: list[str]) -> Path:
    """Append the machine line, write ``results/NAME.md`` and echo it."""
    lines = [
        *lines,
        "",
        f"Machine: {platform.machine()}, CPython {platform.python_version()}, "
        f"numpy {np.__version__}; shared 2-core machine.",
        "",
    ]
    out = RESULTS / f"{name}.md"
    out.parent.mkdir(exist_ok=True)
    out.write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return out


def comma_names(text: str, valid: Sequence[str], what: str) -> list[str]:
    """The comma-separated names of a command-line option, each one of ``valid`` (else exit
    with a message naming the bad ones and the valid ones)."""
    names = [t.strip() for t in text.split(",") if t.strip()]
    bad = [n for n in names if n not in valid]
    if bad or not names:
        raise SystemExit(f"unknown {what} {bad}; valid: {', '.join(valid)}")
    return names
