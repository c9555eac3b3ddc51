"""``tactile-opt explore --prober arm``: the map is the wall (the tip-centre fits offset by the
tip radius), judged against the true walls, so a 2 % run on the laboratory tank can succeed."""

from __future__ import annotations

import json

import pytest

from tactile_opt.cli import main
from tactile_opt.environments import lab_tank

pytestmark = pytest.mark.sim


@pytest.mark.slow
def test_explore_on_the_arm_maps_the_true_walls(
    capsys: pytest.CaptureFixture,
) -> None:
    argv = ["explore", "--env", "lab_tank", "--strategy", "best-cone", "--prober", "arm",
            "--tolerance", "0.02", "--seed", "0", "--max-touches", "60", "--json"]  # fmt: skip
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["identified"], out
    env = lab_tank()
    tip = 0.005  # MujocoProber's default ball tip
    for p in out["primitives"]:
        if p["matched_label"] is None:
            continue
        real = env.ground_truth[p["matched_label"]].radius
        # the wall map is within 2 % of the real wall ...
        assert abs(p["dimensions"]["radius"] - real) <= 0.02 * real
        # ... and the tip-centre surface, one tip radius inside, stays available to the arm
        assert p["side"] == 1 and p["tip_params"][-1] == pytest.approx(p["params"][-1] - tip)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--prober", "arm", "--medium", "honey"], "argument --medium: invalid choice: 'honey'"),
        (["--medium", "water"], "--medium water needs --prober arm"),
    ],
)
def test_explore_rejects_a_bad_medium(capsys: pytest.CaptureFixture, extra, message) -> None:
    argv = ["explore", "--env", "lab_tank", "--max-touches", "3", *extra]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


@pytest.mark.slow
def test_explore_on_the_arm_in_water(capsys: pytest.CaptureFixture) -> None:
    argv = ["explore", "--env", "lab_tank", "--strategy", "best-cone", "--prober", "arm",
            "--medium", "water", "--seed", "0", "--max-touches", "6", "--json"]  # fmt: skip
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["medium"] == "water"
    assert out["touches"] == 6 and out["simulated_time"] > 0.0
