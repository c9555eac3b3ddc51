"""The map of an explored reducer holds it as one joint fit (relation ``reducer``, or
``eccentric-reducer`` for one flat on one side)."""

from __future__ import annotations

import pytest

from tactile_opt.runs import RunSpec
from tactile_opt.runs.execution import run


def _check_one_fitting(env: str, seed: int, relation: str) -> None:
    spec = RunSpec.from_flat({"env": env, "strategy": "info-gain", "stop": "oracle"})
    record = run(spec, seed)
    assert record.oracle_identified
    by_kind = {}
    for p in record.primitives:
        by_kind.setdefault(p.kind, []).append(p)
    (cone,) = by_kind["cone"]
    pipes = {p.id for p in by_kind["cylinder"] if any(r.relation == relation for r in p.relations)}
    assert {r.partner for r in cone.relations if r.relation == relation} == pipes
    assert len(pipes) == 2
    # the taper's touches are the cone's (a touch next to an edge may go to either piece)
    labels = [record.touch_labels[i] for i in cone.point_indices]
    assert labels.count("taper") >= 0.9 * len(labels)


@pytest.mark.slow
def test_an_explored_reducer_is_mapped_as_one_fitting() -> None:
    # a development draw (3012: 17° taper); the benchmarks' draws are 7100 and up
    _check_one_fitting("reducer@3012", 3012, "reducer")


@pytest.mark.slow
def test_an_explored_eccentric_reducer_is_mapped_as_one_fitting() -> None:
    # a development draw (3005: 6.4° taper, grown as a cylinder tilted off the pipes' axis
    # before the whole eccentric reducer; on 07d7010 it is not identified in 250 touches)
    _check_one_fitting("eccentric_reducer@3005", 3005, "eccentric-reducer")
