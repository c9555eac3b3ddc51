"""The map of an explored concentric reducer holds it as one joint fit (relation ``reducer``)."""

from __future__ import annotations

import pytest

from tactile_opt.runs import RunSpec
from tactile_opt.runs.execution import run


@pytest.mark.slow
def test_an_explored_reducer_is_mapped_as_one_fitting() -> None:
    # a development draw (3012: 17° taper); the benchmarks' draws are 7100 and up
    spec = RunSpec.from_flat({"env": "reducer@3012", "strategy": "info-gain", "stop": "oracle"})
    record = run(spec, 3012)
    assert record.oracle_identified
    by_kind = {}
    for p in record.primitives:
        by_kind.setdefault(p.kind, []).append(p)
    (cone,) = by_kind["cone"]
    pipes = {p.id for p in by_kind["cylinder"] if any(r.relation == "reducer" for r in p.relations)}
    assert {r.partner for r in cone.relations if r.relation == "reducer"} == pipes
    assert len(pipes) == 2
    # the taper's touches are the cone's (a touch next to an edge may go to either piece)
    labels = [record.touch_labels[i] for i in cone.point_indices]
    assert labels.count("taper") >= 0.9 * len(labels)
