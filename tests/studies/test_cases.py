"""The case function: environment variants and JSON-ready, reproducible results."""

from __future__ import annotations

import json

import numpy as np
import pytest
from studies_helpers import tiny_config

from tactile_opt.environments import get
from tactile_opt.studies import EvaluatedEnvironment, build_environment, plan, run_case


def test_plain_case_builds_the_named_environment() -> None:
    case = plan(tiny_config())[0]
    env = build_environment(case)
    assert env.name == "lab_tank" and not isinstance(env, EvaluatedEnvironment)
    assert all(s.irregular is None for s in env.surfaces)


def test_irregular_walls_are_seeded_by_the_case() -> None:
    a, b = plan(tiny_config(irregularities=(0.01,)))[:2]
    wa, wb = build_environment(a), build_environment(b)
    irr_a = [s.irregular for s in wa.walls if s.irregular is not None]
    assert irr_a and all(w.fraction == 0.01 for w in irr_a)
    seeds_a = [w.seed for w in irr_a]
    assert seeds_a == [s.irregular.seed for s in build_environment(a).walls if s.irregular]
    assert seeds_a != [s.irregular.seed for s in wb.walls if s.irregular is not None]


def test_elliptic_bore_is_judged_against_its_elliptic_truth() -> None:
    case = plan(tiny_config(environments=("generic",), eccentricities=(0.5,)))[0]
    env = build_environment(case)
    assert not isinstance(env, EvaluatedEnvironment)
    truth = env.ground_truth["body"]
    original = get("generic").surface_spec("body").primitive
    assert truth.kind == "elliptic_cylinder" and truth.mean_radius == pytest.approx(original.radius)
    assert np.allclose(truth.axis, original.axis)
    assert set(env.ground_truth) == set(get("generic").ground_truth)


def test_run_case_is_json_ready_and_reproducible() -> None:
    case = plan(tiny_config(max_touches=8))[0]
    first, second = run_case(case), run_case(case)
    json.dumps(first)
    m = first["metrics"]
    assert m["touches"] <= 8 and m["seed"] == case.seed and "median_compute_s" not in m
    assert set(m["walls"]) == {"main_bore", "lateral_bore"}
    assert first["metrics"] == second["metrics"] and first["record"] == second["record"]
    assert len(first["record"]["touch_points"]) == m["touches"]
    assert first["timing"]["median_compute_s"] >= 0
