"""``run(spec, seed)``: deterministic, the spec stored with the record, and the same record as
``explore`` called by hand with the same parts."""

from __future__ import annotations

import json

from tactile_opt.environments import lab_tank
from tactile_opt.exploration import explore
from tactile_opt.runs import RunSpec, execute, run

SPEC = RunSpec.from_flat({"env": "lab_tank", "tolerance": 0.02, "max_touches": 12})


def _stored(record) -> str:
    full = record.to_dict(include_path=True)
    full.pop("compute_times_s")
    full.pop("median_compute_s")
    full.pop("extra")
    return json.dumps(full, sort_keys=True)


def test_run_is_deterministic_and_stores_its_spec() -> None:
    a, b = run(SPEC, 5), run(SPEC, 5)
    assert _stored(a) == _stored(b)
    assert RunSpec.from_dict(a.extra["spec"]) == SPEC
    assert a.n_touches <= 12


def test_run_is_explore_with_the_specs_parts() -> None:
    by_hand = explore(lab_tank(), "best-cone", seed=5, tolerance=0.02, max_touches=12)
    assert _stored(run(SPEC, 5)) == _stored(by_hand)


def test_the_outcome_judges_every_wall() -> None:
    outcome = execute(SPEC, 5)
    metrics = outcome.metrics()
    assert set(metrics["walls"]) == set(lab_tank().ground_truth)
    assert metrics["touches"] == outcome.record.n_touches and outcome.wall_time > 0
    assert set(outcome.result()) == {"metrics", "record", "timing"}


def test_progress_reaches_the_last_touch() -> None:
    seen: list[int] = []
    spec = SPEC.replace(max_touches=60)  # seed 0 identifies the tank in 21 touches
    outcome = execute(spec, 0, callback=lambda info: seen.append(info["touches"]))
    assert outcome.record.identified  # the identifying path is reported too (no off-by-one)
    assert seen[-1] == outcome.record.n_touches and len(seen) == outcome.record.extra["motions"]
