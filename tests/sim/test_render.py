"""Pictures of the arm: offscreen MuJoCo rendering (in a subprocess with ``MUJOCO_GL=egl``,
skipped when no GL backend works) and the matplotlib drawing (always)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tactile_opt.environments import junction
from tactile_opt.errors import InvalidInputError
from tactile_opt.plotting.arm_picture import plot_arm_scene
from tactile_opt.sim import MujocoProber
from tactile_opt.sim.render import ArmView, arm_drawing_data, arm_scene_tiles

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]

_RENDER = """
import sys
import numpy as np
from tactile_opt.environments import junction
from tactile_opt.sim import MujocoProber
from tactile_opt.sim.render import ArmView, RenderingUnavailableError, render_arm
pr = MujocoProber(junction(), rng=np.random.default_rng(0), start=(0.04, 0.0, -1.2))
try:
    img = render_arm(pr, ArmView(tuple(pr.position), distance=0.6), width=160, height=120,
                     reach=0.1, spacing=0.01)
except RenderingUnavailableError as exc:
    print("UNAVAILABLE", exc)
    sys.exit(0)
np.save(sys.argv[1], img)
"""


def _prober() -> MujocoProber:
    return MujocoProber(junction(), rng=np.random.default_rng(0), start=(0.04, 0.0, -1.2))


def test_offscreen_render_shows_the_arm_and_the_wall(tmp_path: Path) -> None:
    out = tmp_path / "img.npy"
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
               PYTHONPATH=str(ROOT))  # fmt: skip
    run = subprocess.run([sys.executable, "-c", _RENDER, str(out)], env=env, cwd=ROOT,
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    if "UNAVAILABLE" in run.stdout or (run.returncode != 0 and "GL" in run.stderr):
        pytest.skip(f"no offscreen GL backend: {run.stdout.strip() or run.stderr[-200:]}")
    assert run.returncode == 0, run.stderr
    img = np.load(out)
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    # not blank: the light background, the grey-blue wall and the red-orange arm all appear
    flat = img.reshape(-1, 3).astype(int)
    assert len(np.unique(flat // 16, axis=0)) > 10
    reddish = (flat[:, 0] > 150) & (flat[:, 0] - flat[:, 2] > 80)
    assert reddish.sum() > 20  # the links


def test_scene_tiles_lie_on_the_far_wall() -> None:
    pr = _prober()
    view = ArmView(tuple(pr.position), azimuth=90.0, elevation=0.0)
    centers, rots, labels = arm_scene_tiles(pr, view, reach=0.1, spacing=0.01)
    assert len(centers) > 50 and set(labels) <= {"main_bore", "lateral_bore"}
    # the tiles' inner faces lie on the wall; the camera (looking along +y) sees the far side
    faces = centers - 0.005 * rots[:, :, 2]  # column 2 points into the wall
    sd = np.abs(pr.env.signed_distance(faces))
    assert np.median(sd) < 1e-3
    assert np.all((centers - view.lookat) @ view.forward > -0.011)


def test_matplotlib_drawing_of_the_arm(tmp_path: Path) -> None:
    pr = _prober()
    joints = arm_drawing_data(pr)
    assert joints.shape == (4, 3)
    np.testing.assert_allclose(joints[-1], pr.true_position, atol=1e-9)  # FK = MuJoCo's site
    centers, _, labels = arm_scene_tiles(pr, ArmView(tuple(pr.position)), reach=0.08,
                                         spacing=0.01)  # fmt: skip
    out = plot_arm_scene(joints, centers, labels, tmp_path / "arm.png", tip_radius=pr.tip_radius)
    assert out.stat().st_size > 10_000
    with pytest.raises(InvalidInputError, match="labels has 1 entries"):
        plot_arm_scene(joints, centers, labels[:1], tmp_path / "x.png")
