"""Touch logs recorded elsewhere: CSV or ``.npy`` of touch points, checked row by row.

Columns: ``x, y, z`` [m], then optionally an order (or time) column and an approach direction
``ax, ay, az`` (unit direction of travel at contact, which tells a wall's free side). A CSV may
start with a header naming them (``x,y,z``; ``t``, ``time`` or ``order``; ``ax,ay,az``); without
one the column count says which are there:

==========  ====================================
columns     meaning
==========  ====================================
3           x, y, z
4           x, y, z, order
6           x, y, z, ax, ay, az
7           x, y, z, order, ax, ay, az
==========  ====================================

A bad row (a non-numeric or non-finite value, the wrong number of columns, a duplicate of an
earlier touch) is a :class:`~tactile_opt.errors.TouchLogError` naming the row, or with
``skip_bad_rows`` is dropped with a :class:`~tactile_opt.errors.TouchLogWarning`. Rows are put
in order of the order column when there is one (stable), else kept in file order.
"""

from __future__ import annotations

import csv
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import InvalidInputError, TouchLogError, TouchLogWarning

__all__ = ["COLUMNS", "TouchLog", "read_touch_log", "touch_log_from_array"]

#: The column layouts by count (see the module docstring).
COLUMNS: dict[int, tuple[str, ...]] = {
    3: ("x", "y", "z"),
    4: ("x", "y", "z", "order"),
    6: ("x", "y", "z", "ax", "ay", "az"),
    7: ("x", "y", "z", "order", "ax", "ay", "az"),
}
_ALIASES = {"t": "order", "time": "order", "order": "order", "index": "order"}
#: Two touches closer than this are the same touch [m].
DUPLICATE_DISTANCE = 1e-9


@dataclass(frozen=True, eq=False)
class TouchLog:
    """A checked touch log.

    Parameters
    ----------
    points : (N, 3) ndarray
        Touch points (tip centres) [m], in order.
    approach : (N, 3) ndarray or None
        Approach directions (normalised), when the log has them.
    rows : (N,) ndarray of int
        The row each point came from (CSV: 1-based line; array: 0-based row).
    dropped : tuple of (int, str)
        Rows dropped under ``skip_bad_rows`` and why.
    """

    points: FloatArray
    approach: FloatArray | None
    rows: np.ndarray
    dropped: tuple[tuple[int, str], ...] = ()


def _layout(header: list[str] | None, n: int, source: object, row: int) -> tuple[str, ...]:
    if header is not None:
        names = tuple(_ALIASES.get(h.strip().lower(), h.strip().lower()) for h in header)
        if not {"x", "y", "z"} <= set(names):
            raise TouchLogError(source, row, f"header {header} must name x, y and z")
        return names
    if n not in COLUMNS:
        raise TouchLogError(source, row, f"{n} columns; expected {sorted(COLUMNS)} (see docs)")
    return COLUMNS[n]


def _is_header(cells: list[str]) -> bool:
    try:
        [float(c) for c in cells]
    except ValueError:
        return True
    return False


def _check_rows(
    table: list[tuple[int, list[str]]], names: tuple[str, ...], source: object, skip: bool
) -> tuple[list[int], list[list[float]], list[tuple[int, str]]]:
    """The rows that parse (line numbers and values), and the dropped ones with reasons."""
    rows, values, dropped = [], [], []
    for line, cells in table:
        try:
            if len(cells) != len(names):
                raise ValueError(
                    f"{len(cells)} columns, expected {len(names)} ({', '.join(names)})"
                )
            try:
                vals = [float(c) for c in cells]
            except ValueError:
                raise ValueError(f"non-numeric value in {cells}") from None
            if not np.all(np.isfinite(vals)):
                raise ValueError(f"non-finite value in {cells}")
        except ValueError as exc:
            if not skip:
                raise TouchLogError(source, line, str(exc)) from None
            dropped.append((line, str(exc)))
            continue
        rows.append(line)
        values.append(vals)
    return rows, values, dropped


def _assemble(
    rows: list[int],
    values: list[list[float]],
    names: tuple[str, ...],
    source: object,
    skip: bool,
    dropped: list[tuple[int, str]],
) -> TouchLog:
    """Order, de-duplicate and split the checked rows into points and approach directions."""
    arr = np.asarray(values, dtype=float).reshape(len(values), len(names))
    col = {n: i for i, n in enumerate(names)}
    order = (
        np.argsort(arr[:, col["order"]], kind="stable") if "order" in col else np.arange(len(arr))
    )
    arr, line_of = arr[order], np.asarray(rows, dtype=int)[order]
    pts = arr[:, [col["x"], col["y"], col["z"]]]
    keep = np.ones(len(pts), dtype=bool)
    for i in range(1, len(pts)):
        d = np.linalg.norm(pts[:i][keep[:i]] - pts[i], axis=1)
        if d.size and float(d.min()) <= DUPLICATE_DISTANCE:
            if not skip:
                raise TouchLogError(
                    source, int(line_of[i]), f"duplicate of an earlier touch {pts[i].tolist()}"
                )
            keep[i] = False
            dropped.append((int(line_of[i]), "duplicate of an earlier touch"))
    approach = None
    if {"ax", "ay", "az"} <= set(col):
        approach = arr[keep][:, [col["ax"], col["ay"], col["az"]]]
        norms = np.linalg.norm(approach, axis=1, keepdims=True)
        approach = np.where(norms > 0, approach / np.where(norms > 0, norms, 1.0), np.nan)
    if dropped:
        text = "; ".join(f"row {r}: {why}" for r, why in sorted(dropped))
        warnings.warn(
            f"{source}: dropped {len(dropped)} bad row(s): {text}", TouchLogWarning, stacklevel=3
        )
    if not keep.any():
        raise TouchLogError(source, None, "no valid touches")
    return TouchLog(pts[keep], approach, line_of[keep], tuple(sorted(dropped)))


def read_touch_log(path: str | Path, *, skip_bad_rows: bool = False) -> TouchLog:
    """Read a CSV or ``.npy`` touch log (module docstring).

    Raises
    ------
    TouchLogError
        A bad row (unless ``skip_bad_rows``), an unreadable file, or no valid touch.
    """
    p = Path(path)
    if p.suffix.lower() == ".npy":
        try:
            arr = np.load(p, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise TouchLogError(p, None, f"cannot read: {exc}") from None
        return touch_log_from_array(arr, source=p, skip_bad_rows=skip_bad_rows)
    try:
        with p.open(newline="", encoding="utf-8-sig") as f:
            table = [
                (i + 1, row) for i, row in enumerate(csv.reader(f)) if any(c.strip() for c in row)
            ]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise TouchLogError(p, None, f"cannot read: {exc}") from None
    if not table:
        raise TouchLogError(p, None, "no rows")
    header = table[0][1] if _is_header(table[0][1]) else None
    body = table[1:] if header is not None else table
    if not body:
        raise TouchLogError(p, table[0][0], "no touches after the header")
    names = _layout(header, len(body[0][1]), p, body[0][0])
    rows, values, dropped = _check_rows(body, names, p, skip_bad_rows)
    return _assemble(rows, values, names, p, skip_bad_rows, dropped)


def touch_log_from_array(
    array: object, *, source: object = "<array>", skip_bad_rows: bool = False
) -> TouchLog:
    """Check a numeric array of touches, shape (N, 3 | 4 | 6 | 7) (module docstring); rows are
    numbered from 0."""
    arr = np.asarray(array)
    if arr.ndim != 2 or arr.shape[1] not in COLUMNS or not np.issubdtype(arr.dtype, np.number):
        raise InvalidInputError(
            f"{source}: a touch log must be a numeric (N, {'|'.join(map(str, COLUMNS))}) array, "
            f"got {arr.dtype} of shape {arr.shape}"
        )
    names = COLUMNS[arr.shape[1]]
    table = [(i, [repr(float(v)) for v in row]) for i, row in enumerate(arr)]
    rows, values, dropped = _check_rows(table, names, source, skip_bad_rows)
    return _assemble(rows, values, names, source, skip_bad_rows, dropped)
