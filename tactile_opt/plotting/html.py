"""Self-contained interactive HTML pages (plotly, the optional ``html`` extra, imported lazily).

A page is one file that opens in any browser without a network: plotly.js is inlined once in
its head, and every figure on it is a ``<div>`` drawn by an inline script. The charts here take
plain numbers, like :mod:`tactile_opt.plotting.studies`; the 3-D replay of a run is
:mod:`tactile_opt.plotting.run_html`.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tactile_opt.errors import MissingExtraError

__all__ = [
    "bars_figure",
    "figure_div",
    "html_table",
    "page",
    "plotly",
    "rate_figure",
    "write_page",
]

#: Colours of the series (matplotlib's default cycle, so PNGs and pages agree).
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip

_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f3f3f3; } p.note { color: #555; font-size: 0.9em; }
.charts { display: flex; flex-wrap: wrap; gap: 1em; } .chart { width: 530px; }
"""


def plotly() -> Any:
    """The ``plotly.graph_objects`` module, or a :class:`MissingExtraError` saying how to get
    it."""
    try:
        import plotly.graph_objects as go
    except ImportError as exc:  # pragma: no cover - the dev install has plotly
        raise MissingExtraError(
            "interactive HTML pages need plotly: pip install 'tactile_opt[html]'"
        ) from exc
    return go


def figure_div(fig: Any, div_id: str, *, height: int = 450) -> str:
    """The ``<div>`` and inline script that draw ``fig`` (no plotly.js: :func:`page` has it)."""
    return str(
        fig.to_html(
            full_html=False,
            include_plotlyjs=False,
            div_id=div_id,
            default_height=f"{height}px",
            config={"displaylogo": False, "responsive": True},
        )
    )


def html_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """An HTML table of strings (escaped)."""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def page(title: str, parts: Sequence[str]) -> str:
    """A whole HTML document: ``title``, then the HTML ``parts`` in order, with plotly.js
    inlined in the head (the page needs no network)."""
    plotly()
    from plotly.offline import get_plotlyjs

    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>"
        f'<script type="text/javascript">{get_plotlyjs()}</script></head>\n<body>'
        f"<h1>{html.escape(title)}</h1>\n" + "\n".join(parts) + "\n</body></html>\n"
    )


def write_page(path: str | Path, title: str, parts: Sequence[str]) -> Path:
    """Write :func:`page` to ``path`` atomically (folders created); returns the path."""
    from tactile_opt._io import write_text

    return write_text(path, page(title, parts))


def _layout(title: str, xlabel: str, ylabel: str) -> dict[str, Any]:
    return {
        "title": {"text": title},
        "xaxis": {"title": {"text": xlabel}},
        "yaxis": {"title": {"text": ylabel}},
        "template": "plotly_white",
        "margin": {"l": 60, "r": 20, "t": 50, "b": 50},
        "legend": {"orientation": "h", "y": -0.2},
    }


def bars_figure(
    groups: Sequence[str],
    series: Sequence[str],
    means: np.ndarray,
    sds: np.ndarray,
    *,
    title: str = "",
    xlabel: str = "",
    ylabel: str = "",
) -> Any:
    """Grouped bars of ``means`` (G groups × S series) with ±``sds`` error bars."""
    go = plotly()
    m = np.asarray(means, dtype=float).reshape(len(groups), len(series))
    s = np.asarray(sds, dtype=float).reshape(m.shape)
    fig = go.Figure(layout=_layout(title, xlabel, ylabel))
    for j, name in enumerate(series):
        fig.add_bar(
            x=list(groups), y=_nulls(m[:, j]), name=name,
            marker_color=PALETTE[j % len(PALETTE)],
            error_y={"type": "data", "array": _nulls(s[:, j]), "visible": True},
        )  # fmt: skip
    fig.update_layout(barmode="group")
    return fig


def rate_figure(
    x: Sequence[float],
    curves: dict[str, tuple[Sequence[float], Sequence[float], Sequence[float]]],
    *,
    title: str = "",
    xlabel: str = "",
    ylabel: str = "",
    reference: dict[float, float] | None = None,
    band: str = "95 % Wilson interval",
) -> Any:
    """Curves ``name -> (value, lo, hi)`` over ``x`` with their bands, and optional reference
    marks (the paper's values)."""
    go = plotly()
    fig = go.Figure(layout=_layout(title, xlabel, ylabel))
    xs = [float(v) for v in x]
    for k, (name, (val, lo, hi)) in enumerate(curves.items()):
        col = PALETTE[k % len(PALETTE)]
        fig.add_scatter(x=xs + xs[::-1], y=_nulls(hi) + _nulls(lo)[::-1], fill="toself",
                        line={"width": 0}, fillcolor=col, opacity=0.2, hoverinfo="skip",
                        name=f"{name}: {band}")  # fmt: skip
        fig.add_scatter(x=xs, y=_nulls(val), mode="lines+markers", name=name,
                        line={"color": col})  # fmt: skip
    if reference:
        star = {"symbol": "star", "size": 14, "color": "black"}
        fig.add_scatter(x=list(reference), y=list(reference.values()), mode="markers",
                        marker=star, name="paper")  # fmt: skip
    return fig


def _nulls(values: Sequence[float] | np.ndarray) -> list[float | None]:
    """Floats with NaN as None (JSON null: a gap in plotly, never the invalid ``NaN``)."""
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(values, dtype=float)]
