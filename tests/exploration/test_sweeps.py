"""Wall sweeps under the truth-free stop (:mod:`tactile_opt.exploration.sweeps`).

A tee's branch mouth narrower than the touch coverage was passed over: the truth-free stop
fired with the run pipe alone mapped (12 of 20 tee runs, seeds 2000–2019 before sweeps). The
tip now slides along each bore and falls into the mouth. The draw: tee seed 2001 (run
0.142 m, branch 0.086 m), one of those false stops and one of the seeds the sweeps were built
on (the benchmark reports fresh seeds).
"""

from __future__ import annotations

import pytest

from tactile_opt.runs.execution import execute
from tactile_opt.runs.spec import RunSpec


def _truth_free(seed: int, **options: float) -> tuple[object, object]:
    spec = RunSpec.from_dict(
        {
            "environment": {"name": "tee"},
            "strategy": {"name": "info-gain", "options": dict(options)},
            "stop": "confidence",
            "limits": {"max_touches": 250, "max_path": 100.0},
        }
    )
    run = execute(spec, seed)
    return run.record, run


@pytest.mark.slow
def test_without_sweeps_the_truth_free_stop_passes_over_the_branch() -> None:
    """The defect the sweeps mend: without them the run stops with the branch unmapped."""
    record, _ = _truth_free(2001, sweep_pitch=0.0)
    assert record.stop_reason == "identified"  # the truth-free stop fired ...
    assert not record.oracle_identified  # ... a false stop: the branch is not mapped


@pytest.mark.slow
def test_with_sweeps_the_truth_free_stop_maps_the_branch() -> None:
    record, _ = _truth_free(2001)
    assert record.stop_reason == "identified"
    assert record.oracle_identified  # run and branch both within 1 % of the truth
