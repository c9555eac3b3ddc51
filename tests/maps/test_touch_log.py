"""``tactile-opt map`` and :func:`tactile_opt.map_touches` on touch logs recorded elsewhere: a
junction run's log reproduces its map, in any order; bad rows are typed errors naming the row."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from map_runs import NOISE, mapped_run

import tactile_opt
from tactile_opt.cli import main
from tactile_opt.environments import load
from tactile_opt.errors import TouchLogError, TouchLogWarning
from tactile_opt.maps import read_touch_log
from tactile_opt.maps.touch_log import touch_log_from_array


def _write_csv(path, points, *, order=None, header="x,y,z") -> None:
    rows = [header] if header else []
    for i, p in enumerate(points):
        cells = [*(repr(float(c)) for c in p), *([str(order[i])] if order is not None else [])]
        rows.append(",".join(cells))
    path.write_text("\n".join(rows) + "\n")


def _dims(primitives) -> list[tuple[str, dict]]:
    return sorted(
        ((p["kind"], p["dimensions"]) for p in primitives),
        key=lambda t: (t[0], sorted(t[1].items())),
    )


def test_a_junction_log_reproduces_the_runs_final_map(tmp_path, capsys) -> None:
    record = mapped_run("junction")
    csv = tmp_path / "touches.csv"
    _write_csv(csv, record.touch_points)
    out_map = tmp_path / "map.toml"
    argv = ["map", str(csv), "--sigma", str(NOISE), "--json", "--map-out", str(out_map)]
    assert main(argv) == 0
    got = json.loads(capsys.readouterr().out)
    want = [p.to_dict() for p in record.primitives]
    assert [k for k, _ in _dims(got["surfaces"])] == [k for k, _ in _dims(want)]
    for (_, g), (_, w) in zip(_dims(got["surfaces"]), _dims(want), strict=True):
        for k, v in w.items():
            assert g[k] == pytest.approx(v, rel=1e-3)  # within 0.1 %
    assert load(out_map).labels == tuple(s["label"] for s in got["surfaces"])
    assert main(["map", str(csv)]) == 0  # the text report: dimensions with labelled intervals
    text = capsys.readouterr().out
    assert "(95 %)" in text and "radius" in text


def test_a_shuffled_log_with_an_order_column_is_put_back_in_order(tmp_path) -> None:
    record = mapped_run("junction")
    n = len(record.touch_points)
    perm = np.random.default_rng(3).permutation(n)
    csv = tmp_path / "shuffled.csv"
    _write_csv(csv, record.touch_points[perm], order=perm, header="x,y,z,t")
    log = read_touch_log(csv)
    assert np.array_equal(log.points, record.touch_points)


def test_a_shuffled_log_without_order_maps_the_same_kinds() -> None:
    record = mapped_run("junction")
    perm = np.random.default_rng(4).permutation(len(record.touch_points))
    fitted = tactile_opt.map_touches(record.touch_points[perm], sigma=NOISE)
    assert fitted.kinds == sorted(p.kind for p in record.primitives)
    want = sorted(p.dimensions["radius"] for p in record.primitives)
    got = sorted(s.dimensions["radius"] for s in fitted.surfaces)
    # another order, another segmentation history: the same walls within the run's tolerance
    assert got == pytest.approx(want, rel=record.tolerance)


BAD_ROWS = [
    ("0.1,0.2,nan", 3, "non-finite"),
    ("0.1,0.2,abc", 3, "non-numeric"),
    ("0.1,0.2", 3, "2 columns, expected 3"),
    ("0.1,0.0,0.0", 3, "duplicate"),
]


@pytest.mark.parametrize(("row", "line", "message"), BAD_ROWS)
def test_a_bad_row_is_a_typed_error_naming_the_row(tmp_path, capsys, row, line, message) -> None:
    csv = tmp_path / "bad.csv"
    good = ["0.1,0.0,0.0", "0.0,0.1,0.0", "0.0,0.0,0.1", "0.1,0.1,0.0"]
    csv.write_text("\n".join(["x,y,z", good[0], row, *good[1:]]) + "\n")
    with pytest.raises(TouchLogError, match=rf"row {line}: .*{message}") as info:
        read_touch_log(csv)
    assert info.value.row == line
    assert main(["map", str(csv)]) == 2
    assert f"row {line}" in capsys.readouterr().err
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = read_touch_log(csv, skip_bad_rows=True)
    assert [r for r, _ in log.dropped] == [line]
    assert len(log.points) == 4 and any(issubclass(w.category, TouchLogWarning) for w in caught)


def test_npy_logs_with_approach_directions(tmp_path) -> None:
    record = mapped_run("junction")
    arr = np.hstack([record.touch_points, record.approach])
    np.save(tmp_path / "log.npy", arr)
    log = read_touch_log(tmp_path / "log.npy")
    assert np.allclose(log.points, record.touch_points) and log.approach.shape == arr[:, 3:].shape
    bad = arr.copy()
    bad[5, 1] = np.inf
    with pytest.raises(TouchLogError, match="row 5"):
        touch_log_from_array(bad)
    with pytest.raises(tactile_opt.InvalidInputError, match="numeric"):
        touch_log_from_array(np.zeros((4, 5)))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (None, "cannot read"),
        ("", "no rows"),
        ("x,y,z\n", "no touches after the header"),
        ("a,b,c\n0.1,0.2,0.3\n", "must name x, y and z"),
        ("0.1,0.2,0.3,0.4,0.5\n", "5 columns"),
    ],
)
def test_a_bad_file_is_a_typed_error(tmp_path, text, message) -> None:
    path = tmp_path / "log.csv"
    if text is not None:
        path.write_text(text)
    with pytest.raises(TouchLogError, match=message):
        read_touch_log(path)
