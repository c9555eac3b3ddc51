"""Run records: a primitive is *matched* to a wall only within tolerance; the closest wall and
its error are given beside it; every touch carries its true wall."""

from __future__ import annotations

import json

import pytest

from tactile_opt.cli import main
from tactile_opt.environments import generic
from tactile_opt.exploration import explore


def test_matched_label_means_within_tolerance() -> None:
    # 5 mm noise against a 1e-6 tolerance: the fits lie on their walls (the oracle pairs them)
    # but none is within tolerance
    rec = explore(generic(), "usd", seed=1, noise=0.005, tolerance=1e-6, max_touches=40)
    paired = [p for p in rec.primitives if p.closest_label is not None]
    assert paired, "the oracle paired no primitive with a wall"
    for p in rec.primitives:
        if p.matched_label is not None:
            assert p.matched_label == p.closest_label
            assert p.closest_error <= rec.tolerance
        elif p.closest_label is not None:
            assert p.closest_error > rec.tolerance
    assert all(p.matched_label is None for p in paired)
    assert not rec.oracle_identified
    d = rec.primitives[0].to_dict()
    assert {"matched_label", "closest_label", "closest_error"} <= set(d)


def test_explore_json_has_true_labels_and_closest_walls(capsys: pytest.CaptureFixture) -> None:
    argv = ["explore", "--env", "generic", "--strategy", "usd", "--seed", "1"]
    assert main([*argv, "--max-touches", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["touch_labels"]) == out["touches"] == 20
    assert set(out["touch_labels"]) <= {"body", "cap", "top"}
    for p in out["primitives"]:
        assert {"closest_label", "closest_error", "point_indices"} <= set(p)
        labels = {out["touch_labels"][i] for i in p["point_indices"]}
        if p["matched_label"] is not None:
            assert p["matched_label"] in labels
