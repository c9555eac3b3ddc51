"""Gather ``benchmarks/results/*.md`` into the top-level ``BENCHMARKS.md``.

Usage::

    python benchmarks/collect.py            # after running the bench_*.py scripts

Each benchmark script writes its own section (with the command that produced it and the
machine it ran on); this script only concatenates them in a fixed order.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent
ORDER = ["raycast", "fitting", "best_cone", "segmentation", "exploration", "info_gain", "mujoco"]


def main() -> Path:
    results = ROOT / "results"
    files = sorted(results.glob("*.md"), key=lambda p: (
        ORDER.index(p.stem) if p.stem in ORDER else len(ORDER), p.stem))
    parts = [
        "# Benchmarks\n",
        "Speed and accuracy of tactile_opt, measured on the project's 2-core machine. Each "
        "section names the command that produced it; rebuild this file with "
        "`python benchmarks/collect.py` after running the scripts in `benchmarks/`. Absolute "
        "times are noisy on shared machines; ratios measured side by side in one run are not.\n",
    ]
    for f in files:
        parts.append(f.read_text(encoding="utf-8").strip() + "\n")
    out = ROOT.parent / "BENCHMARKS.md"
    out.write_text("\n".join(parts), encoding="utf-8")
    return out


if __name__ == "__main__":
    print(f"wrote {main()}")
