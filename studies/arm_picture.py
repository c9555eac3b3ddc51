"""A picture of the MuJoCo arm touching the lateral bore of the junction (paper/arm_junction.png).

The arm starts in the main bore at ``z = -1.2 m`` and moves towards the side pocket of the
lateral bore until the encoder-only detector declares the touch; the scene at that moment is
rendered offscreen by MuJoCo (EGL, else OSMesa), with the wall tiles on the camera's side cut
away. Where no GL backend works (or with ``--backend matplotlib``) it is drawn with matplotlib
from the model's geometry instead (links from forward kinematics, the wall tiles' centres).

Run ``python studies/arm_picture.py [--backend auto|mujoco|matplotlib] [--out PATH]`` from the
repository root.
"""

from __future__ import annotations

import argparse
import logging
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "paper" / "arm_junction.png"

_log = logging.getLogger("arm_picture")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", choices=("auto", "mujoco", "matplotlib"), default="auto")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    # the GL backend is chosen when mujoco is first imported: before any tactile_opt.sim use
    os.environ.setdefault("MUJOCO_GL", "egl")
    import numpy as np

    from tactile_opt.environments import junction
    from tactile_opt.sim import MujocoProber
    from tactile_opt.sim.render import (
        ArmView,
        RenderingUnavailableError,
        arm_drawing_data,
        arm_scene_tiles,
        render_arm,
    )

    env = junction()
    pr = MujocoProber(env, rng=np.random.default_rng(args.seed), start=(0.04, 0.0, -1.2))
    result = pr.move_line([1.0, 0.0, 0.0])
    if result.status != "contact":
        raise SystemExit(f"expected a touch on the lateral bore, the motion ended: {result.status}")
    # show the arm at the touch, before the back-off
    touch = result.touch
    _log.info("touch on %s at %s (true %s)", touch.label, touch.point, touch.true_point)
    q_touch = pr.arm.inverse(touch.true_point, s=float(pr.data.qpos[0]), q_ref=pr.data.qpos)
    pr.data.qpos[:] = q_touch
    sh = pr.arm.points(q_touch)[0]
    view = ArmView(tuple(0.5 * (sh + touch.true_point) + np.array([0.03, 0.0, 0.0])),
                   distance=0.95, azimuth=70.0, elevation=-18.0)  # fmt: skip
    out = args.out
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.backend in ("auto", "mujoco"):
        try:
            tic = time.perf_counter()
            img = render_arm(pr, view, reach=0.3, spacing=0.008)
            _log.info("rendered with MuJoCo (%s) in %.2f s", os.environ["MUJOCO_GL"],
                      time.perf_counter() - tic)  # fmt: skip
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            from tactile_opt._io import atomic_path

            with atomic_path(out) as tmp:
                plt.imsave(tmp, img, format=out.suffix[1:] or "png")
            return
        except RenderingUnavailableError as exc:
            if args.backend == "mujoco":
                raise
            _log.warning("%s: drawing with matplotlib instead", exc)
    from tactile_opt.plotting.arm_picture import plot_arm_scene

    centers, _, labels = arm_scene_tiles(pr, view, reach=0.3, spacing=0.008)
    plot_arm_scene(arm_drawing_data(pr), centers, labels, out, tip_radius=pr.tip_radius,
                   title=f"The arm touching the {touch.label} (junction)")  # fmt: skip


if __name__ == "__main__":
    main()
