"""``tactile-opt explore``'s printed report: a fitted plane shows its normal, its 95 % cone and
its angle to the true normal (not an empty "(true )")."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from tactile_opt.cli import main
from tactile_opt.environments import generic
from tactile_opt.exploration import explore
from tactile_opt.geometry.frames import axis_angle
from tactile_opt.segmentation import confidence_quantiles

ARGV = ["explore", "--env", "generic", "--strategy", "info-gain", "--seed", "0"]


def test_a_plane_line_reports_its_normal_cone_and_error(capsys: pytest.CaptureFixture) -> None:
    assert main([*ARGV, "--json"]) == 0
    plane = next(p for p in json.loads(capsys.readouterr().out)["primitives"]
                 if p["kind"] == "plane")
    assert "normal_error_deg" in plane and "normal_cone95_deg" in plane
    assert main(ARGV) == 0
    line = next(s for s in capsys.readouterr().out.splitlines() if " plane " in s)
    m = re.search(r"normal \(([^)]*)\) ± ([0-9.]+)° \(true normal ([0-9.]+)° away\)", line)
    assert m, line
    normal = np.asarray(plane["params"][3:6])
    printed = np.array([float(c) for c in m.group(1).split(",")])
    assert np.allclose(printed, normal, atol=5e-5)
    truth = np.asarray(generic().ground_truth[plane["matched_label"]].to_params()[3:6])
    assert float(m.group(3)) == pytest.approx(np.degrees(axis_angle(normal, truth)), abs=0.005)
    # the same run through the library, for the covariance the JSON report does not carry
    rec = explore(generic(), "info-gain", seed=0)
    mp = next(p for p in rec.primitives if p.kind == "plane")
    assert np.allclose(mp.params[3:6], normal)
    cov = np.asarray(mp.covariance)[3:6, 3:6]
    cone = confidence_quantiles(0.95, 1)[1] * np.sqrt(np.linalg.eigvalsh(cov)[-1])
    assert float(m.group(2)) == pytest.approx(np.degrees(cone), abs=0.005)
