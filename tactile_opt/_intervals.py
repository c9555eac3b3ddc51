"""Confidence intervals of fitted dimensions as text: one formatter for every report.

``± x`` is the half-width of the two-sided 95 % interval of a fitted dimension, ``Z95`` times
its standard deviation; with the true value known, the error is in % of it.

>>> dimension_text({"radius": 0.1150}, {"radius": 0.0004}, {"radius": 0.115})
'radius 0.11500 ± 0.00078 (true 0.11500, error +0.00 %)'
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["Z95", "dimension_text"]

#: The two-sided 95 % quantile of the standard normal (1.96 σ).
Z95 = 1.959963984540054


def dimension_text(
    dimensions: Mapping[str, float],
    std: Mapping[str, float],
    true: Mapping[str, float] | None = None,
    *,
    label: str = "",
) -> str:
    """``"name value ± half-width[ label] (true t, error e %)"`` per dimension, joined by
    ``"; "``: ``std`` the 1σ of each dimension (NaN where missing), ``true`` the true values
    (the error where one is given), ``label`` what the interval is (e.g. ``"(95 %)"``)."""
    true = true or {}
    tag = f" {label}" if label else ""
    parts = []
    for k, v in dimensions.items():
        text = f"{k} {v:.5f} ± {Z95 * std.get(k, float('nan')):.5f}{tag}"
        if k in true:
            t = true[k]
            text += f" (true {t:.5f}, error {100 * (v - t) / abs(t):+.2f} %)"
        parts.append(text)
    return "; ".join(parts)
