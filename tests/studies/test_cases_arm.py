"""Study cases on the MuJoCo arm: run through ``run_case`` and judged against the walls eroded
by the tip radius (the map is of the ball tip's centres)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from studies_helpers import tiny_config

from tactile_opt.environments import get
from tactile_opt.studies import build_environment, plan, run_case
from tactile_opt.studies.cases import judged_environment

TIP = 0.005  # MujocoProber's default ball tip [m]


def test_judged_environment_erodes_the_walls_and_the_mean_circle() -> None:
    case = plan(tiny_config(environments=("generic",), eccentricities=(0.5,), prober="arm"))[0]
    env = build_environment(case)
    judged = judged_environment(case, env, TIP)
    truth, real = judged.ground_truth["body"], get("generic").surface_spec("body").primitive
    assert truth.kind == "elliptic_cylinder"
    assert truth.mean_radius == pytest.approx(real.radius - TIP, abs=1e-12)
    # the probed (elliptic) wall is eroded too: its semi-axes shrink by the tip radius
    ell, eroded = env.surface_spec("body").primitive, judged.surface_spec("body").primitive
    assert eroded.semi_major == pytest.approx(ell.semi_major - TIP)
    assert judged_environment(case, env, 0.0) is env
    plain = plan(tiny_config(prober="arm"))[0]
    radii = judged_environment(plain, build_environment(plain), TIP).ground_truth
    for label, p in get("lab_tank").ground_truth.items():
        assert radii[label].radius == pytest.approx(p.radius - TIP)


@pytest.mark.slow
@pytest.mark.sim
def test_a_tiny_arm_case_runs_through_run_case() -> None:
    config = tiny_config(strategies=("best-cone",), trials=1, max_touches=5, prober="arm")
    (case,) = plan(config)
    out = run_case(case)
    json.dumps(out)
    m = out["metrics"]
    assert m["touches"] == 5  # 2 % on the tank needs more than 5 touches
    assert m["arm_time"] > 0.0 and m["false_touches"] == 0
    assert m["median_contact_error"] < 1e-3  # encoder-only estimate vs MuJoCo's tip centre
    # the arm reports the tip centre: every touch lies one tip radius inside the real wall
    env = build_environment(case)
    pts = np.asarray(out["record"]["touch_points"])
    sd = env.signed_distance(pts)
    np.testing.assert_allclose(sd, -TIP, atol=5e-4)
    # and the same case on the geometric probe differs (another prober, another run)
    geo = run_case(case.replace(prober="geometric"))
    assert "arm_time" not in geo["metrics"]
