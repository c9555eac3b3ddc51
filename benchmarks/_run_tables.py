"""The tail shared by the exploration benchmarks' reports: failures by stop reason, the
machine line, and writing ``results/NAME.md``."""

from __future__ import annotations

import platform
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"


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
