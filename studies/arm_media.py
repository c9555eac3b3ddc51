"""Submerged operation: the MuJoCo arm's touches in each fluid preset, in the junction.

For each preset of :data:`tactile_opt.sim.medium.MEDIA` (and the viscous fluid once more with
the buoyancy left out of the gravity compensation, to show what it costs) this runs
``benchmarks/bench_mujoco.py --touches N --medium M --json ...`` (the same random touches in the
junction for every medium: the seed fixes starts and directions) and writes the table to
``paper/arm_media.md``: time per touch (simulated), encoder-only contact error (median, p90),
detection delay, missed and false touches, and the wall-clock time of each run (and the
simulation speed it gives). Text below the marker line in the output is kept.

Run ``python studies/arm_media.py [--touches 60] [--seed 0]`` from the repository root.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "paper" / "arm_media.md"
BENCH = ROOT / "benchmarks" / "bench_mujoco.py"
#: The generated text ends here; what follows this line in ``OUT`` (the analysis) is kept.
MARK = "<!-- end of generated table -->"
#: (medium, compensate buoyancy) rows of the table.
RUNS = (("vacuum", True), ("air", True), ("water", True), ("sucrose", True), ("sucrose", False))


def _measure(medium: str, compensate: bool, touches: int, seed: int, tmp: Path) -> dict:
    out = tmp / f"{medium}-{int(compensate)}.json"
    cmd = [sys.executable, str(BENCH), "--touches", str(touches), "--seed", str(seed),
           "--medium", medium, "--out", str(tmp / f"{medium}-{int(compensate)}.md"),
           "--json", str(out)]  # fmt: skip
    if not compensate:
        cmd.append("--no-buoyancy-compensation")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    subprocess.run(cmd, check=True, env=env, cwd=ROOT, stderr=subprocess.DEVNULL)
    return json.loads(out.read_text())


def _drag_lines() -> str:
    """MuJoCo's fluid force on the arm moving its tip at 3 and 30 cm/s along each axis, as the
    equivalent tip force ``J⁻ᵀ qfrc_fluid`` (a mid-workspace pose), and the buoyancy per link."""
    import mujoco
    import numpy as np

    from tactile_opt.probing import Workspace
    from tactile_opt.sim import MEDIA, ArmKinematics, ModelOptions, arm_mjcf

    arm = ArmKinematics.from_workspace(Workspace(shoulder=(0.0, 0.0, 0.0)))
    q = np.array([0.3, 0.8, 1.2])
    jac = arm.jacobian(q)
    opt = ModelOptions()
    l1, l2 = arm.link_lengths
    r, rs, rt = opt.link_radius, 0.3 * opt.tip_radius, opt.tip_radius
    vol = (np.pi * r * r * l1,
           np.pi * r * r * (l2 - opt.stylus_length) + np.pi * rs * rs * (opt.stylus_length - rt),
           4.0 / 3.0 * np.pi * rt**3)  # fmt: skip
    out = ["| medium | tip speed | drag x / y / z [N] | buoyancy upper / fore / tip [N] |",
           "|---|---|---|---|"]  # fmt: skip
    for name in ("water", "sucrose"):
        med = MEDIA[name]
        m = mujoco.MjModel.from_xml_string(arm_mjcf(arm, ModelOptions(n_tiles=1, medium=med)))
        d = mujoco.MjData(m)
        lift = " / ".join(f"{med.density * v * 9.81:.3f}" for v in vol)
        for speed in (0.03, 0.3):
            forces = []
            for axis in np.eye(3):
                d.qpos[:] = q
                d.qvel[:] = np.linalg.solve(jac, speed * axis)
                mujoco.mj_forward(m, d)
                forces.append(float(np.linalg.norm(np.linalg.solve(jac.T, d.qfrc_fluid))))
            drag = " / ".join(f"{f:.4f}" for f in forces)
            out.append(f"| {name} | {100 * speed:g} cm/s | {drag} | {lift} |")
    return "\n".join(out)


def _f(v: object, fmt: str) -> str:
    return "–" if v is None or v != v else format(v, fmt)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--touches", type=int, default=60)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        rows = [_measure(m, c, args.touches, args.seed, Path(tmp)) for m, c in RUNS]
    lines = [
        "| medium | ρ [kg/m³] | μ [Pa·s] | buoyancy comp. | touches / motions | time per touch [s]"
        " | error p50 [mm] | error p90 [mm] | delay p50 / p90 [ms] | missed | false | wall [s]"
        " | × real time |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['medium']} | {r['density']:g} | {r['viscosity']:.3g} | "
            f"{'yes' if r['buoyancy_compensated'] else '**no**'} | "
            f"{r['touches']} / {r['motions']} | {r['time_per_touch_s']:.2f} | "
            f"{_f(r['error_p50_mm'], '.3f')} | {_f(r['error_p90_mm'], '.3f')} | "
            f"{_f(r['delay_p50_ms'], '.0f')} / {_f(r['delay_p90_ms'], '.0f')} | "
            f"{r['missed']} | {r['false']} of {r['detections']} | {r['wall_s']:.1f} | "
            f"{r['simulated_s'] / r['wall_s']:.1f} |"
        )
    table = "\n".join(lines)
    text = f"""# The arm submerged: touches in air, water and a viscous well fluid

Generated by `python studies/arm_media.py --touches {args.touches} --seed {args.seed}` (each row
is `benchmarks/bench_mujoco.py --touches {args.touches} --seed {args.seed} --medium M`: the same
random motions in the junction, 4-DOF arm, 3 cm/s, K_x 300 N/m, encoder-only detector with the
residual confirmation). Error: encoder-only tip-centre estimate against MuJoCo's true tip
centre at detection. Delay: detection time less MuJoCo's first contact. Time per touch: the
simulated time of all motions over the touches. *False*: the detector fired and MuJoCo had no
contact in that motion; *missed*: MuJoCo touched and the detector stayed silent.

{table}

Media (20 °C): air ρ 1.204 kg/m³, μ 1.81e-5 Pa·s; water ρ 998.2 kg/m³, μ 1.002e-3 Pa·s;
*sucrose* — 60 wt % aqueous sucrose, ρ 1286.5 kg/m³, μ 58.9e-3 Pa·s (CRC Handbook of Chemistry
and Physics, concentrative properties of aqueous sucrose), the paper's laboratory stand-in for a
well fluid; its density and viscosity lie in a water-based drilling mud's range (1.1–2.0 g/cm³,
plastic viscosity 10–60 mPa·s). *vacuum* is the model without fluid forces (the default).

Model: drag is MuJoCo's ellipsoid fluid model (`fluidshape="ellipsoid"` on the link tubes of
radius 10 mm, the stylus and the tip ball); MuJoCo has no buoyancy, so the simulator applies
Archimedes' force at each link's centre, and the controller's gravity compensation subtracts
the same displaced masses (the well's fluid density is known). The last row leaves the
buoyancy out of the compensation.

Fluid forces at a mid-workspace pose (q = 0.3, 0.8, 1.2 rad; drag as the equivalent tip
force, from MuJoCo's `qfrc_fluid`; buoyancy ρ V |g| per link):

{_drag_lines()}

{MARK}
"""
    from tactile_opt.studies.report import write_keeping_notes

    write_keeping_notes(args.out, text, MARK)


if __name__ == "__main__":
    main()
