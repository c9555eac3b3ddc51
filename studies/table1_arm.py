"""Table I on the MuJoCo arm: the laboratory tank, stop when both radii are within 2 %.

USD, Best Cone and Semi-random driven by :class:`~tactile_opt.sim.MujocoProber` (encoder-only
touches), a few trials each; touches, distance and time (the arm's simulated time and the
motion-time model's) beside the paper's hardware. Writes ``paper/table1_arm.md``.

Run ``python studies/table1_arm.py [--trials 3] [--seed 0]`` from the repository root.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "paper" / "table1_arm.md"
PAPER = {"usd": (68, 8.1, 311), "best-cone": (29, 4.5, 180), "semi-random": (67, 8.9, 382)}
NAMES = {"usd": "USD", "best-cone": "Best Cone", "semi-random": "Semi-random"}


def main(argv: list[str] | None = None) -> int:
    from tactile_opt.environments import lab_tank
    from tactile_opt.exploration import explore
    from tactile_opt.sim import MujocoProber

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-touches", type=int, default=250)
    ap.add_argument("--strategies", nargs="+", default=list(PAPER), choices=list(PAPER))
    args = ap.parse_args(argv)
    seeds = np.random.SeedSequence(args.seed).spawn(args.trials)
    rows = []
    for name in args.strategies:
        runs = []
        for k, ss in enumerate(seeds):
            env = lab_tank()
            pr = MujocoProber(env, rng=np.random.default_rng(ss))
            # the map is fitted to tip *centres*: it is compared with the tip-centre surfaces
            # (radii less the tip radius; 2 % of those is within 2 % of the real radii once
            # the map is offset by the tip radius)
            truth = env.eroded(pr.tip_radius)
            tic = time.perf_counter()
            rec = explore(truth, name, seed=int(ss.generate_state(1)[0]), prober=pr,
                          tolerance=0.02, noise=0.0001, max_touches=args.max_touches)  # fmt: skip
            evs = pr.evaluations
            false = sum(1 for ev in evs if ev.detected and ev.first_center is None)
            runs.append((rec.identified, rec.stop_reason, rec.n_touches, rec.path_length,
                         pr.elapsed, rec.motion_time, false,
                         time.perf_counter() - tic))  # fmt: skip
            print(f"{name} trial {k}: {runs[-1]}", file=sys.stderr)
        rows.append((name, runs))
    lines = [
        "# Table I on the MuJoCo arm (lab tank, both radii within 2 %)",
        "",
        f"Command: `PYTHONPATH=. python studies/table1_arm.py --trials {args.trials} "
        f"--seed {args.seed}`",
        "",
        "| strategy | identified | touches | distance [m] | arm time [s] | model time [s] | "
        "false touches | paper (touches / m / s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, runs in rows:
        a = np.array([r[2:7] for r in runs], dtype=float)
        ok = sum(r[0] for r in runs)
        reasons = ", ".join(sorted({r[1] for r in runs if not r[0]}))
        m = a.mean(axis=0)
        p = PAPER[name]
        lines.append(
            f"| {NAMES[name]} | {ok}/{len(runs)}{f' ({reasons})' if reasons else ''} | "
            f"{m[0]:.1f} | {m[1]:.2f} | {m[2]:.0f} | {m[3]:.0f} | {int(a[:, 4].sum())} | "
            f"{p[0]} / {p[1]} / {p[2]} |"
        )
    lines += ["", "Means over the trials (all trials, identified or not).", ""]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
