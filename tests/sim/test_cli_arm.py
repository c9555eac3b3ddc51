"""``tactile-opt explore --prober arm``: the map of the tip centre is judged against the walls
eroded by the tip radius, so a 2 % run on the laboratory tank can succeed."""

from __future__ import annotations

import json

import pytest

from tactile_opt.cli import main
from tactile_opt.environments import lab_tank

pytestmark = pytest.mark.sim


def test_explore_on_the_arm_is_judged_against_the_tip_centre_walls(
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
        # within 2 % of the tip-centre radius, and hence not of the real wall (the tip is 5 %+)
        assert abs(p["dimensions"]["radius"] - (real - tip)) <= 0.02 * (real - tip)
        assert abs(p["dimensions"]["radius"] - real) > 0.02 * real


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


def test_explore_on_the_arm_in_water(capsys: pytest.CaptureFixture) -> None:
    argv = ["explore", "--env", "lab_tank", "--strategy", "best-cone", "--prober", "arm",
            "--medium", "water", "--seed", "0", "--max-touches", "6", "--json"]  # fmt: skip
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["medium"] == "water"
    assert out["touches"] == 6 and out["simulated_time"] > 0.0
