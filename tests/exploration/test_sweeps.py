"""Wall sweeps under the truth-free stop (:mod:`tactile_opt.exploration.sweeps`).

A tee's branch mouth narrower than the touch coverage was passed over: the truth-free stop
fired with the run pipe alone mapped (12 of 20 tee runs, seeds 2000–2019 before sweeps). The
tip now slides along each bore and falls into the mouth. The draw: tee seed 2001 (run
0.142 m, branch 0.086 m), one of those false stops and one of the seeds the sweeps were built
on (the benchmark reports fresh seeds).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import junction
from tactile_opt.exploration import InfoGainSearch, Outcome, View
from tactile_opt.geometry import Cylinder
from tactile_opt.probing.touch import ProbeResult
from tactile_opt.runs.execution import execute
from tactile_opt.runs.spec import RunSpec
from tactile_opt.segmentation import MapState

SIGMA = 0.001  # touch noise [m]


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


def _bore_map(rng: np.random.Generator) -> MapState:
    """The map of 30 touches (1 mm noise) spread over a 0.12 m bore along z, 0.3 m long."""
    m = MapState(sigma=SIGMA)
    th = rng.uniform(0.0, 2 * np.pi, 30)
    z = rng.uniform(-0.15, 0.15, 30)
    pts = np.column_stack([0.12 * np.cos(th), 0.12 * np.sin(th), z])
    for p in pts + rng.normal(0.0, SIGMA, pts.shape):
        m.add(p)
    return m


def _slid(strategy: InfoGainSearch, held: np.ndarray, n_points: int) -> None:
    """Book a slide that read ``held`` (K, 3) along its whole path, ``n_points`` touches in
    the map."""
    strategy._sweep_plan = (0, held, np.tile([1.0, 0.0, 0.0], (len(held), 1)), 1)
    result = ProbeResult("slid", None, held, 0.1, held[-1] * 0.95, held=held)
    assert strategy.observe_sweep(Outcome([result], None), n_points)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), off=st.floats(0.003, 0.01))
def test_a_slide_that_reads_the_wall_off_the_map_asks_for_a_touch(seed: int, off: float) -> None:
    """A stretch of a slide that read the wall ``off`` (3-10 mm, beyond 2 sigma) behind the
    fitted bore is a disagreement; one on the bore (1 mm noise) is not; a touch there later
    settles it."""
    rng = np.random.default_rng(seed)
    m = _bore_map(rng)
    assert [p.kind for p in m.primitives] == ["cylinder"]
    view = View(m, np.zeros(3), junction().workspace, 0.01, lambda pid: True, True)
    s = InfoGainSearch(rng=rng, sweep_pitch=1.0, coverage_mode=True)
    th = np.linspace(0.0, 0.5, 40)
    on = np.column_stack([0.12 * np.cos(th), 0.12 * np.sin(th), np.zeros_like(th)])
    _slid(s, on + rng.normal(0.0, SIGMA, on.shape), m.n_points)
    assert len(s.disagreements(view)) == 0
    _slid(s, on * (0.12 + off) / 0.12, m.n_points)
    flagged = s.disagreements(view)
    assert len(flagged) == 2  # both stretches of 20 readings
    m.add(flagged[0])  # a touch taken there settles it (and the one next to it)
    assert len(s.disagreements(view)) == 0


def test_a_helix_point_is_a_wall_only_clear_of_a_joined_bore() -> None:
    """Points of bore 0 within ``union_margin`` of the bore it is joined to (either side of
    the seam) are not slid: just inside the joined bore there is no wall of bore 0, and at a
    shallow seam the approach runs on 15–30 mm to the joined bore's wall (junction seed 2005,
    before: 21 slides stopped at once, 87 touches; after: 53). Bores along z, 0.12 m and
    0.09 m, axes 0.05 m apart; both free sides inside (signed distance < 0)."""
    rng = np.random.default_rng(0)
    m = _bore_map(rng)
    lateral = Cylinder([0.05, 0.0, 0.0], [0.0, 0.0, 1.0], 0.09)
    s = InfoGainSearch(rng=rng, sweep_pitch=1.0, coverage_mode=True)
    prims = [m.primitives[0], SimpleNamespace(primitive=lateral, id=99)]
    view = SimpleNamespace(map=SimpleNamespace(primitives=prims))
    s.sections = lambda v: [[], []]  # type: ignore[method-assign]
    s.free_sides = lambda v, from_touches=False: [-1.0, -1.0]  # type: ignore[method-assign]
    s.unions = lambda v, sides: [[1], [0]]  # type: ignore[method-assign]
    th = np.linspace(-np.pi, np.pi, 721)
    ring = np.column_stack([0.12 * np.cos(th), 0.12 * np.sin(th), np.zeros_like(th)])
    keep = s._can_be_wall(view, 0, ring)  # type: ignore[arg-type]
    depth = -lateral.signed_distance(ring)  # > 0: inside the lateral bore's free space
    assert np.all(depth[keep] <= -s.union_margin)
    assert np.all(keep[depth < -s.union_margin - 1e-9])  # the rest of the ring is slid
