"""Every study in a results store on one self-contained HTML page (``tactile-opt report --html``).

For each study the store holds, in the order of :data:`~tactile_opt.studies.report.SECTIONS`
and then any other study (a user's TOML sweep): its table (the same numbers as ``results.md``)
and interactive charts: bars of path length and touches per environment and strategy (Figure 5,
Table I and sweeps of that shape), and rates with their 95 % Wilson bands over the irregularity
or the eccentricity (the robustness sweeps). Drawn from the store only.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np

from tactile_opt.studies import report
from tactile_opt.studies.store import ResultStore

__all__ = ["write_html_report"]

_NOTE = (
    "Means ± 1 sample standard deviation over the finished trials; rates with their 95 % "
    "Wilson score interval (CI). \"Identified\" is the oracle's verdict: every wall's "
    "dimensions within the study's tolerance of the truth."
)


def _md_to_html(markdown: str) -> str:
    """The first Markdown table in ``markdown`` as an HTML table."""
    from tactile_opt.plotting.html import html_table

    lines = [ln.strip() for ln in markdown.splitlines() if ln.strip().startswith("|")]
    cells = [[c.strip() for c in ln.strip("|").split("|")] for ln in lines]
    return html_table(cells[0], cells[2:]) if len(cells) >= 2 else ""


def _grid(rows: list[dict[str, Any]], key: str, metric: str) -> tuple[list, list, np.ndarray,
                                                                        np.ndarray]:  # fmt: skip
    """Rows of a summary as a (groups × strategies) grid of ``metric``'s mean and sd."""
    groups = list(dict.fromkeys(r[key] for r in rows))
    series = list(dict.fromkeys(r["strategy"] for r in rows))
    m = np.full((len(groups), len(series)), np.nan)
    s = np.full_like(m, np.nan)
    for r in rows:
        i, j = groups.index(r[key]), series.index(r["strategy"])
        m[i, j], s[i, j] = r[f"{metric}_mean"], r[f"{metric}_sd"]
    return groups, series, m, s


def _bar_charts(rows: list[dict[str, Any]], study: str) -> list[Any]:
    from tactile_opt.plotting.html import bars_figure

    out = []
    for metric, label in (("path_length_m", "path length [m]"), ("touches", "touches")):
        groups, series, m, s = _grid(rows, "env", metric)
        out.append(bars_figure([str(g) for g in groups], series, m, s,
                               title=f"{study}: {label} (mean ± sd)", ylabel=label))  # fmt: skip
    return out


def _level_charts(rows: list[dict[str, Any]], study: str, key: str) -> list[Any]:
    """Rates (Wilson band) and touches of the converged runs (± sd) against ``key``."""
    from tactile_opt.plotting.html import rate_figure

    percent = key == "irregularity"
    xlabel = "wall irregularity σ [% of radius]" if percent else "eccentricity of the body"
    flag = "converged" if percent else "identified as a cylinder"
    rates, touches = {}, {}
    xs: list[float] = []
    for strategy in dict.fromkeys(r["strategy"] for r in rows):
        mine = [r for r in rows if r["strategy"] == strategy]
        xs = [(100 if percent else 1) * r[key] for r in mine]
        rates[strategy] = tuple([r[k] for r in mine] for k in ("rate", "rate_lo", "rate_hi"))
        m = np.array([r["touches_mean_ok"] for r in mine])
        sd = np.array([r["touches_sd_ok"] for r in mine])
        touches[strategy] = (m, m - sd, m + sd)
    paper = report.PAPER["irregular_touches" if percent else "eccentricity_rate"]
    paper = {(100 if percent else 1) * k: v for k, v in paper.items()}
    return [
        rate_figure(xs, rates, title=f"{study}: fraction {flag}", xlabel=xlabel,
                    ylabel=f"fraction {flag}", reference=None if percent else paper),
        rate_figure(xs, touches, title=f"{study}: touches (converged runs)", xlabel=xlabel,
                    ylabel="touches", reference=paper if percent else None, band="± 1 sd"),
    ]  # fmt: skip


def _study_part(store: ResultStore, study: str, index: int) -> str:
    """The HTML of one study: heading, table, charts."""
    from tactile_opt.plotting.html import figure_div

    if study in report.SECTIONS:
        title, summary, _ = report.SECTIONS[study]
        rows = summary(store, study)
        markdown = report.study_markdown(store, study)
    else:
        title, summary = f"Study {study}", report.generic_summary
        rows = summary(store, study)
        markdown = report.generic_markdown(store, study)
    done, failed = store.count(study, "done"), store.count(study, "failed")
    if not rows:
        charts = []
    elif summary is report.irregular_summary:
        charts = _level_charts(rows, study, "irregularity")
    elif summary is report.eccentricity_summary:
        charts = _level_charts(rows, study, "eccentricity")
    else:
        charts = _bar_charts(rows, study)
    divs = "".join(
        f'<div class="chart">{figure_div(fig, f"study-{index}-{k}", height=380)}</div>'
        for k, fig in enumerate(charts)
    )
    return (
        f'<section id="{html.escape(study)}"><h2>{html.escape(title)}</h2>'
        f'<p class="note">study <code>{html.escape(study)}</code>: {done} cases done, '
        f"{failed} failed</p>{_md_to_html(markdown)}"
        f'<div class="charts">{divs}</div></section>'
    )


def write_html_report(store: ResultStore | str | Path, path: str | Path) -> Path:
    """Write every study of ``store`` to one self-contained HTML page at ``path`` (atomically,
    folders created); returns the path.

    Parameters
    ----------
    store : ResultStore or path
        The results store (read only).
    path : str or Path
        The ``.html`` file.
    """
    from tactile_opt.plotting.html import write_page

    owned = not isinstance(store, ResultStore)
    db = ResultStore(store) if owned else store
    try:
        present = db.studies()
        order = [s for s in report.SECTIONS if s in present]
        order += sorted(s for s in present if s not in report.SECTIONS)
        parts = [f'<p class="note">Results store <code>{html.escape(str(db.path))}</code>: '
                 f"{len(order)} studies. {html.escape(_NOTE)}</p>"]  # fmt: skip
        if order:
            links = " · ".join(f'<a href="#{html.escape(s)}">{html.escape(s)}</a>' for s in order)
            parts.append(f"<p>{links}</p>")
        else:
            parts.append("<p>No study results in the store.</p>")
        parts += [_study_part(db, s, k) for k, s in enumerate(order)]
        return write_page(path, "tactile-opt study report", parts)
    finally:
        if owned:
            db.close()
