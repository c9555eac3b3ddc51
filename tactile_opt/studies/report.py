r"""Numbers of the studies, computed from the results store only.

Means and sample standard deviations over the ``'done'`` cases of each group; rates (converged,
identified as a cylinder) with Wilson score intervals (scipy's
``binomtest(k, n).proportion_ci(method="wilson")``),

.. math:: \frac{\hat p + z^2/2n \pm z\sqrt{\hat p(1-\hat p)/n + z^2/4n^2}}{1 + z^2/n},

and Markdown tables that put the paper's numbers beside ours.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from tactile_opt._intervals import Z95
from tactile_opt._io import write_text
from tactile_opt.errors import InvalidInputError
from tactile_opt.studies.store import ResultStore, StoredCase

__all__ = [
    "PAPER",
    "Z95",
    "eccentricity_summary",
    "fig5_summary",
    "generic_markdown",
    "generic_summary",
    "irregular_summary",
    "markdown_table",
    "merge_report",
    "report_markdown",
    "table1_summary",
    "wilson_interval",
    "write_keeping_notes",
]


#: The paper's reported numbers (Mazzini et al. 2009, section III and Table I).
PAPER: dict[str, Any] = {
    "irregular_touches": {0.001: 39, 0.01: 51, 0.02: 59},
    "irregular_always_converges_up_to": 0.02,
    "eccentricity_rate": {0.5: 0.90},
    "table1": {
        "usd": {"touches": 68, "path_length_m": 8.1, "motion_time_s": 311},
        "best-cone": {"touches": 29, "path_length_m": 4.5, "motion_time_s": 180},
        "semi-random": {"touches": 67, "path_length_m": 8.9, "motion_time_s": 382},
    },
}


def write_keeping_notes(path: Path, generated: str, mark: str) -> Path:
    """Write a generated report to ``path`` and keep the hand-written notes of the file it
    replaces: ``generated`` ends with the line ``mark``, and whatever followed ``mark`` in
    the existing file is appended after it.

    Raises
    ------
    InvalidInputError
        If ``generated`` does not contain ``mark``.
    """
    if mark not in generated:
        raise InvalidInputError(f"the generated report does not contain its mark {mark!r}")
    head = generated[: generated.index(mark) + len(mark)] + "\n"
    path = Path(path)
    old = path.read_text() if path.is_file() else ""
    tail = old.split(mark, 1)[1].lstrip("\n") if mark in old else ""
    return write_text(path, head + tail)


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial rate at the two-sided level of the normal quantile
    ``z`` (``(nan, nan)`` for ``n = 0``).

    >>> lo, hi = wilson_interval(9, 10)
    >>> round(lo, 3), round(hi, 3)
    (0.596, 0.982)
    """
    if n < 0 or successes < 0 or successes > n:
        raise InvalidInputError(f"need 0 <= successes <= n, got {successes} of {n}")
    if not (math.isfinite(z) and z > 0):
        raise InvalidInputError(f"z must be a finite quantile > 0, got {z}")
    if n == 0:
        return (math.nan, math.nan)
    from scipy.stats import binomtest

    level = math.erf(z / math.sqrt(2.0))
    ci = binomtest(int(successes), int(n)).proportion_ci(confidence_level=level, method="wilson")
    return (max(0.0, float(ci.low)), min(1.0, float(ci.high)))


def _mean_sd(values: Iterable[float]) -> tuple[float, float]:
    v = np.asarray(list(values), dtype=float)
    if v.size == 0:
        return (math.nan, math.nan)
    return (float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0)


def _groups(
    store: ResultStore, study: str, key: Callable[[StoredCase], tuple]
) -> dict[tuple, list[StoredCase]]:
    out: dict[tuple, list[StoredCase]] = defaultdict(list)
    for row in store.iter_rows(study):
        out[key(row)].append(row)
    return dict(sorted(out.items()))


def _stats(rows: list[StoredCase], flag: str = "identified") -> dict[str, Any]:
    done = [r for r in rows if r.status == "done"]
    k = sum(bool(r.metrics.get(flag)) for r in done)
    lo, hi = wilson_interval(k, len(done))
    out: dict[str, Any] = {
        "n": len(done),
        "failed": len(rows) - len(done),
        "successes": k,
        "rate": k / len(done) if done else math.nan,
        "rate_lo": lo,
        "rate_hi": hi,
    }
    for metric in ("touches", "path_length_m", "motion_time_s"):
        out[f"{metric}_mean"], out[f"{metric}_sd"] = _mean_sd(r.metrics[metric] for r in done)
        ok = [r.metrics[metric] for r in done if r.metrics.get(flag)]
        out[f"{metric}_mean_ok"], out[f"{metric}_sd_ok"] = _mean_sd(ok)
    return out


def fig5_summary(store: ResultStore, study: str = "fig5") -> list[dict[str, Any]]:
    """Per environment and strategy: path length and touches (mean, sd), identification rate."""
    groups = _groups(store, study, lambda r: (r.case.env, r.case.strategy))
    return [{"env": e, "strategy": s, **_stats(rows)} for (e, s), rows in groups.items()]


def irregular_summary(store: ResultStore, study: str = "irregular") -> list[dict[str, Any]]:
    """Per wall irregularity: convergence rate (Wilson interval) and touches."""
    groups = _groups(store, study, lambda r: (r.case.irregularity, r.case.strategy))
    return [{"irregularity": i, "strategy": s, **_stats(rows)} for (i, s), rows in groups.items()]


def eccentricity_summary(store: ResultStore, study: str = "eccentricity") -> list[dict[str, Any]]:
    """Per eccentricity: the fraction of runs whose elliptic wall is identified
    (``bore_identified``: an elliptic cylinder with both semi-axes within tolerance, or the
    mean-radius cylinder), with its Wilson interval; the share identified as an elliptic
    cylinder (``elliptic_share``); and the ovality ``(a − b)/mean`` the map measures against
    the truth (``ovality_mean``, ``ovality_sd`` over the runs that matched the bore,
    ``ovality_true``). Stores of runs before the bore had an elliptic truth have only
    ``cylinder_identified``; it is used for them."""
    groups = _groups(store, study, lambda r: (r.case.eccentricity, r.case.strategy))
    out = []
    for (e, s), rows in groups.items():
        flag = "bore_identified" if any("bore_identified" in r.metrics for r in rows) else (
            "cylinder_identified")
        stats = _stats(rows, flag)
        done = [r.metrics for r in rows if r.status == "done"]
        ov = [m["ovality"] for m in done if m.get("ovality") is not None]
        elliptic = sum(bool(m.get(flag)) and m.get("bore_kind") == "elliptic_cylinder"
                       for m in done)
        stats["ovality_mean"], stats["ovality_sd"] = _mean_sd(ov)
        truths = [m["ovality_true"] for m in done if "ovality_true" in m]
        stats["ovality_true"] = float(np.mean(truths)) if truths else math.nan
        stats["elliptic_share"] = elliptic / len(done) if done else math.nan
        out.append({"eccentricity": e, "strategy": s, **stats})
    return out


def table1_summary(store: ResultStore, study: str = "table1") -> list[dict[str, Any]]:
    """Per strategy: touches, distance and motion time (mean, sd) and the identification rate."""
    groups = _groups(store, study, lambda r: (r.case.env, r.case.strategy))
    return [{"env": e, "strategy": s, **_stats(rows)} for (e, s), rows in groups.items()]


def generic_summary(store: ResultStore, study: str) -> list[dict[str, Any]]:
    """Any study (one of ours or a user's TOML sweep): per environment, strategy, noise,
    irregularity and eccentricity, the identification rate and the touches, path and time."""
    names = ("env", "strategy", "noise", "irregularity", "eccentricity")
    groups = _groups(store, study, lambda r: tuple(getattr(r.case, n) for n in names))
    return [{**dict(zip(names, k, strict=True)), **_stats(rows)} for k, rows in groups.items()]


def generic_markdown(store: ResultStore, study: str) -> str:
    """The Markdown section of any study in the store (see :func:`generic_summary`)."""
    rows = [
        [g["env"], g["strategy"], f"{1e3 * g['noise']:g}", f"{100 * g['irregularity']:g} %",
         f"{g['eccentricity']:g}", _pm(g["touches_mean"], g["touches_sd"]),
         _pm(g["path_length_m_mean"], g["path_length_m_sd"], ".2f"), _rate(g), str(g["failed"])]
        for g in generic_summary(store, study)
    ]  # fmt: skip
    head = ["environment", "strategy", "noise [mm]", "irregularity", "eccentricity", "touches",
            "path length [m]", "identified", "failed"]  # fmt: skip
    return f"## Study {study}\n\n" + markdown_table(head, rows)


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    """A GitHub Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def _pm(mean: float, sd: float, fmt: str = ".1f") -> str:
    return "–" if math.isnan(mean) else f"{mean:{fmt}} ± {sd:{fmt}}"


def _rate(g: dict[str, Any]) -> str:
    if not g["n"]:
        return "–"
    return (
        f"{g['successes']}/{g['n']} ({100 * g['rate']:.0f} %, CI {100 * g['rate_lo']:.0f}–"
        f"{100 * g['rate_hi']:.0f} %)"
    )


def _fig5_md(groups: list[dict[str, Any]]) -> str:
    rows = [
        [g["env"], g["strategy"], _pm(g["path_length_m_mean"], g["path_length_m_sd"], ".2f"),
         _pm(g["touches_mean"], g["touches_sd"]), _rate(g), str(g["failed"])]
        for g in groups
    ]  # fmt: skip
    head = ["environment", "strategy", "path length [m]", "touches", "identified", "failed"]
    return markdown_table(head, rows)


def _irregular_md(groups: list[dict[str, Any]]) -> str:
    paper = PAPER["irregular_touches"]
    rows = []
    for g in groups:
        i = g["irregularity"]
        ref = paper.get(i)
        rows.append([
            f"{100 * i:g} %", g["strategy"], _rate(g),
            _pm(g["touches_mean_ok"], g["touches_sd_ok"]), _pm(g["touches_mean"], g["touches_sd"]),
            "–" if ref is None else str(ref),
        ])  # fmt: skip
    head = ["irregularity", "strategy", "converged", "touches (converged)", "touches (all)",
            "paper touches"]  # fmt: skip
    return markdown_table(head, rows)


def _eccentricity_md(groups: list[dict[str, Any]]) -> str:
    paper = PAPER["eccentricity_rate"]
    rows = [
        [f"{g['eccentricity']:g}", g["strategy"], _rate(g),
         _pct(g.get("elliptic_share", math.nan)),
         _ovality(g.get("ovality_mean", math.nan), g.get("ovality_sd", math.nan)),
         _ovality(g.get("ovality_true", math.nan), math.nan),
         "–" if g["eccentricity"] not in paper else f"{100 * paper[g['eccentricity']]:.0f} %"]
        for g in groups
    ]  # fmt: skip
    head = ["eccentricity", "strategy", "bore identified", "as elliptic", "ovality mapped",
            "ovality true", "paper (as a cylinder)"]
    return markdown_table(head, rows)


def _pct(x: float) -> str:
    return "–" if not np.isfinite(x) else f"{100 * x:.0f} %"


def _ovality(mean: float, sd: float) -> str:
    if not np.isfinite(mean):
        return "–"
    return f"{100 * mean:.2f} %" if not np.isfinite(sd) else f"{100 * mean:.2f} ± {100 * sd:.2f} %"


def _table1_md(groups: list[dict[str, Any]]) -> str:
    paper = PAPER["table1"]
    rows = []
    for g in groups:
        ref = paper.get(g["strategy"], {})
        rows.append([
            g["strategy"],
            _pm(g["touches_mean"], g["touches_sd"]), str(ref.get("touches", "–")),
            _pm(g["path_length_m_mean"], g["path_length_m_sd"], ".2f"),
            str(ref.get("path_length_m", "–")),
            _pm(g["motion_time_s_mean"], g["motion_time_s_sd"], ".0f"),
            str(ref.get("motion_time_s", "–")),
            _rate(g),
        ])  # fmt: skip
    head = ["method", "touches", "paper", "distance [m]", "paper", "time [s]", "paper",
            "identified"]  # fmt: skip
    return markdown_table(head, rows)


#: Markdown section of each study: (title, summary function, table function).
SECTIONS = {
    "fig5": ("Figure 5: path length per strategy", fig5_summary, _fig5_md),
    "irregular": ("Irregular walls (Best Cone, junction)", irregular_summary, _irregular_md),
    "eccentricity": ("Elliptic bore (Best Cone, generic shape)", eccentricity_summary,
                     _eccentricity_md),
    "table1": ("Table I: laboratory junction, 2 % tolerance", table1_summary, _table1_md),
    "beyond_fig5": ("Beyond the paper: Figure 5's environments with info-gain and GPIS",
                    fig5_summary, _fig5_md),
    "beyond_irregular": ("Beyond the paper: irregular walls with info-gain and GPIS",
                         irregular_summary, _irregular_md),
    "beyond_table1": ("Beyond the paper: Table I's junction with info-gain and GPIS",
                      table1_summary, _table1_md),
    "irregular_arm": ("On the MuJoCo arm: irregular walls (Best Cone, junction)",
                      irregular_summary, _irregular_md),
    "eccentricity_arm": ("On the MuJoCo arm: elliptic bore (Best Cone, generic shape)",
                         eccentricity_summary, _eccentricity_md),
}  # fmt: skip


def study_markdown(store: ResultStore, study: str) -> str:
    """The Markdown table of one of the paper's studies (or of our ``beyond_*`` and ``*_arm``
    ones)."""
    if study not in SECTIONS:
        raise InvalidInputError(f"no table for study {study!r}; valid: {', '.join(SECTIONS)}")
    title, summary, table = SECTIONS[study]
    return f"## {title}\n\n" + table(summary(store, study))


def report_markdown(store: ResultStore) -> str:
    """Markdown tables of every paper (and ``beyond_*``, ``*_arm``) study present in the
    store."""
    present = set(store.studies())
    parts = [study_markdown(store, s) for s in SECTIONS if s in present]
    return "\n".join(parts) if parts else "No study results in the store.\n"


_HEADER = "# Study results\n\n"


def _sections(text: str) -> dict[str, str]:
    """The ``## `` sections of a report, by title, each ending in one newline."""
    out: dict[str, str] = {}
    for chunk in ("\n" + text).split("\n## ")[1:]:
        title = chunk.split("\n", 1)[0].strip()
        out[title] = "## " + chunk.rstrip() + "\n"
    return out


def merge_report(store: ResultStore, previous: str = "") -> str:
    """The ``results.md`` report: the section of every study the store holds, rebuilt from it
    (:func:`generic_markdown` for studies without a section of their own), and the sections of
    ``previous`` (the report being replaced) for the studies it does not hold, kept verbatim, in
    the order of :data:`SECTIONS`; sections of ``previous`` with titles we do not know go last,
    unchanged, and so does its text above the first section. Nothing the store cannot rebuild
    is lost.
    """
    present = set(store.studies())
    old = _sections(previous)
    parts = []
    for study, (title, _, _) in SECTIONS.items():
        if study in present:
            parts.append(study_markdown(store, study))
        elif title in old:
            parts.append(old.pop(title))
    for study in sorted(present - set(SECTIONS)):  # a user's sweeps: the generic table
        old.pop(f"Study {study}", None)
        parts.append(generic_markdown(store, study))
    known = {title for title, _, _ in SECTIONS.values()}
    parts += [text for title, text in old.items() if title not in known]
    preamble = ("\n" + previous).split("\n## ")[0].strip()
    head = preamble + "\n\n" if preamble else _HEADER
    return head + ("\n".join(parts) if parts else "No study results in the store.\n")
