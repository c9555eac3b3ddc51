"""Benchmark of the MuJoCo arm: simulation speed and encoder-only contact error in the junction.

Run from the repository root::

    python benchmarks/bench_mujoco.py [--touches 200] [--seed 0] [--gains paper/gains/gains.json]
        [--control-period 0.004] [--medium vacuum] [--no-buoyancy-compensation]
        [--out benchmarks/results/mujoco.md] [--json out.json]

Writes ``benchmarks/results/mujoco.md`` (or ``--out``); ``--gains`` takes the ``"tuned"`` gains
of a ``tune-gains`` output. Each touch starts from a random free point of the
junction (``z`` in [-1.2, -0.2] m, within 6 cm of the main axis) and moves in a random
direction (mostly across the bore) until the encoder-only detector fires. Errors are against
MuJoCo's true tip centre at detection (the encoder/backlash chain), and against the exact
geometric wall (the tip-centre surface: what a fitted map sees). Speed is simulated time over
wall-clock time of whole motions (planning, tile placement, control loop, evaluation).
``--medium`` puts the arm in a fluid preset (:data:`tactile_opt.sim.medium.MEDIA`); the touch
time is the simulated time per touch (all motions, those that ended without one included).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import time
from pathlib import Path

import numpy as np

from tactile_opt.environments import junction
from tactile_opt.sim import ImpedanceGains, MujocoProber
from tactile_opt.sim.medium import MEDIA

RESULTS = Path(__file__).parent / "results" / "mujoco.md"


def _raw_steps_per_second(pr: MujocoProber, n: int = 5000) -> float:
    import mujoco

    t = time.perf_counter()
    mujoco.mj_step(pr.model, pr.data, nstep=n)
    return n / (time.perf_counter() - t)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--touches", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--gains", type=Path, default=None, help="gains.json of tune-gains")
    ap.add_argument("--control-period", type=float, default=0.004)
    ap.add_argument("--medium", choices=sorted(MEDIA), default="vacuum")
    ap.add_argument("--no-buoyancy-compensation", action="store_true")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--json", type=Path, default=None, help="also write the figures as JSON")
    args = ap.parse_args()
    env = junction()
    rng = np.random.default_rng(args.seed)
    gains = ImpedanceGains()
    if args.gains is not None:
        gains = dataclasses.replace(gains, **json.loads(args.gains.read_text())["tuned"])
    pr = MujocoProber(env, rng=np.random.default_rng(args.seed + 1), gains=gains,
                      control_period=args.control_period, medium=args.medium,
                      compensate_buoyancy=not args.no_buoyancy_compensation)  # fmt: skip
    free = env.eroded(pr.tip_radius + 0.01)
    rows, sim, wall, tries = [], 0.0, 0.0, 0
    while len(rows) < args.touches and tries < 3 * args.touches:
        tries += 1
        rho, phi = 0.06 * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
        start = np.array([rho * np.cos(phi), rho * np.sin(phi), rng.uniform(-1.2, -0.2)])
        if not free.contains(start[None])[0]:
            continue
        pr.reset(start)
        d = rng.normal(size=3)
        d[2] *= 0.3
        d /= np.linalg.norm(d)
        e0, t0 = pr.elapsed, time.perf_counter()
        r = pr.move_line(d)
        wall += time.perf_counter() - t0
        sim += pr.elapsed - e0
        ev = pr.evaluations[-1]
        if r.status != "contact":
            continue
        rows.append((ev.error, ev.wall_distance, ev.slide, ev.detection_delay))
    pr.reset()
    raw = _raw_steps_per_second(pr)
    a = np.array(rows)
    missed = sum(1 for ev in pr.evaluations if ev.first_center is not None and not ev.detected)
    detected = [ev for ev in pr.evaluations if ev.detected]
    false = sum(1 for ev in detected if ev.first_center is None)
    pct = (50, 90, 99, 100)

    def line(name: str, col: int, scale: float, unit: str) -> str:
        vals = np.nanpercentile(a[:, col], pct) * scale
        return f"| {name} [{unit}] | " + " | ".join(f"{v:.4g}" for v in vals) + " |"

    extra = (f" --gains {args.gains}" if args.gains else "") + (
        f" --control-period {args.control_period:g}" if args.control_period != 0.004 else ""
    ) + (f" --medium {args.medium}" if args.medium != "vacuum" else "") + (
        " --no-buoyancy-compensation" if args.no_buoyancy_compensation else ""
    )
    med = pr.medium
    if args.json is not None:
        err = a[:, 0] if len(rows) else np.array([np.nan])
        summary = {
            "medium": med.name, "density": med.density, "viscosity": med.viscosity,
            "buoyancy_compensated": not args.no_buoyancy_compensation,
            "touches": len(rows), "motions": tries, "simulated_s": sim, "wall_s": wall,
            "time_per_touch_s": sim / max(len(rows), 1),
            "error_p50_mm": float(np.nanpercentile(err, 50) * 1e3),
            "error_p90_mm": float(np.nanpercentile(err, 90) * 1e3),
            "wall_p50_mm": float(np.nanpercentile(a[:, 1], 50) * 1e3) if len(rows) else None,
            "delay_p50_ms": float(np.nanpercentile(a[:, 3], 50) * 1e3) if len(rows) else None,
            "delay_p90_ms": float(np.nanpercentile(a[:, 3], 90) * 1e3) if len(rows) else None,
            "missed": missed, "false": false, "detections": len(detected),
            "seed": args.seed,
        }  # fmt: skip
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(summary, indent=2))
    text = f"""# MuJoCo arm: speed and encoder-only contact error

Command: `PYTHONPATH=. python benchmarks/bench_mujoco.py \\
  --touches {args.touches} --seed {args.seed}{extra}`
Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()},
one core (shared). Junction (field dimensions), 4-DOF arm, tip radius {pr.tip_radius * 1e3:g} mm,
speed {pr.speed * 100:g} cm/s, K_x {pr.gains.stiffness:g} N/m, D_x {pr.gains.damping:g} N·s/m,
physics step {pr.options.timestep * 1e3:g} ms, control period {pr.control_period * 1e3:g} ms,
encoders {2 * np.pi / pr.encoder.resolution:.0f} counts/rev at the joint, backlash
{np.degrees(pr.encoder.backlash):g}° (compensated), tile pool {pr.options.n_tiles}.
Medium: {med.name} (ρ = {med.density:g} kg/m³, μ = {med.viscosity:g} Pa·s; buoyancy
{"compensated" if pr.compensate_buoyancy else "not compensated"}).

## Speed

- {len(rows)} touches in {tries} motions: {sim:.1f} s simulated in {wall:.1f} s wall clock:
  **{sim / wall:.1f}× real time** (aim >= 20×), controller and detector included.
- Raw `mj_step` with the tile pool parked: {raw:,.0f} steps/s
  ({raw * pr.options.timestep:.0f}× real time at the {pr.options.timestep * 1e3:g} ms step).

## Contact error over {len(rows)} touches (percentiles 50 / 90 / 99 / 100)

| quantity | p50 | p90 | p99 | max |
|---|---|---|---|---|
{line("encoder estimate vs MuJoCo tip centre", 0, 1e3, "mm")}
{line("estimate vs exact wall (tip-centre surface)", 1, 1e3, "mm")}
{line("slide on the wall, first contact → detection", 2, 1e3, "mm")}
{line("detection delay", 3, 1e3, "ms")}

Aim: median <= 1 mm. Missed detections (MuJoCo touched, detector silent): {missed}.
False touches (detector fired, MuJoCo had no contact in the motion): **{false} of
{len(detected)} detections ({100 * false / max(len(detected), 1):.1f} %)** (aim 0 %).
"""
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)


if __name__ == "__main__":
    main()
