"""Benchmark of how a fit scales with the number of points: sphere and cylinder fits of 10³,
10⁴ and 10⁵ points (issue 18 item 5).

Run from the repository root::

    python benchmarks/bench_scaling.py [--repeats 3] [--seed 2026]

Writes ``benchmarks/results/scaling.md``. Each point set is a fresh random draw (radius, pose
and patch of each kind drawn from ``--seed``; 1 mm Gaussian noise along the normal). A fit's
time is the wall time of one :func:`tactile_opt.fitting.fit` call with the automatic
initialisation, after a warm-up fit of the same size that builds the CasADi solvers (their
one-off build is reported apart); the table gives the median over ``--repeats`` draws. All
sizes run side by side in one process, so their ratios are comparable even on a shared
machine. The goals: time per point at 10⁵ at most 1.5× that at 10³, and a 10⁵-point fit
under 2 s.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from tactile_opt.fitting import fit
from tactile_opt.geometry.frames import orthonormal_frame

SIZES = (1_000, 10_000, 100_000)
NOISE = 1e-3  # [m]
RESULTS = Path(__file__).parent / "results" / "scaling.md"


def _random_pose(rng: np.random.Generator) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """A radius 0.05-0.3 m, an origin in the 2 m cube, a random direction and a frame of its
    normal plane (two unit vectors)."""
    radius = rng.uniform(0.05, 0.3)
    origin = rng.uniform(-1.0, 1.0, 3)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    return radius, origin, direction, np.array(orthonormal_frame(direction)[:2])


def sphere_patch(rng: np.random.Generator, n: int) -> tuple[np.ndarray, float]:
    """``n`` noisy points on a cap (half-angle 60-90°) of a random sphere; its radius [m]."""
    radius, centre, pole, (u, v) = _random_pose(rng)
    cap = np.deg2rad(rng.uniform(60.0, 90.0))
    cos_t = rng.uniform(np.cos(cap), 1.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    ring = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
    normal = cos_t[:, None] * pole + np.sqrt(1.0 - cos_t**2)[:, None] * ring
    r = radius + rng.normal(0.0, NOISE, n)
    return centre + r[:, None] * normal, radius


def cylinder_patch(rng: np.random.Generator, n: int) -> tuple[np.ndarray, float]:
    """``n`` noisy points on a random cylinder (a 120-360° sector, length 2-4 radii)."""
    radius, point, axis, (u, v) = _random_pose(rng)
    sector = np.deg2rad(rng.uniform(120.0, 360.0))
    phi = rng.uniform(0.0, sector, n)
    t = rng.uniform(0.0, rng.uniform(2.0, 4.0) * radius, n)
    normal = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
    r = radius + rng.normal(0.0, NOISE, n)
    return point + t[:, None] * axis + r[:, None] * normal, radius


DRAWS = {"sphere": sphere_patch, "cylinder": cylinder_patch}


def time_fit(points: np.ndarray, kind: str) -> tuple[float, float]:
    """Wall time [s] of one automatic fit, and its radius [m]."""
    t0 = time.perf_counter()
    res = fit(points, kind)
    return time.perf_counter() - t0, float(res.primitive.radius)


def run(repeats: int, seed: int) -> dict[str, dict[int, dict[str, float]]]:
    """Median time, time per point and worst radius error per kind and size."""
    seeds = iter(np.random.SeedSequence(seed).spawn(len(DRAWS) * len(SIZES) * (repeats + 1)))
    out: dict[str, dict[int, dict[str, float]]] = {}
    for kind, draw in DRAWS.items():
        out[kind] = {}
        for n in SIZES:
            warm, _ = time_fit(draw(np.random.default_rng(next(seeds)), n)[0], kind)
            times, errors = [], []
            for _ in range(repeats):
                pts, radius = draw(np.random.default_rng(next(seeds)), n)
                dt, r_fit = time_fit(pts, kind)
                times.append(dt)
                errors.append(abs(r_fit - radius))
            med = float(np.median(times))
            out[kind][n] = {"first": warm, "median": med, "per_point": med / n,
                            "radius_error": max(errors)}
            print(f"{kind} {n}: first {warm:.3f} s, median {med:.3f} s, "
                  f"|Δr| max {max(errors) * 1e3:.3f} mm")
    return out


def write(
    table: dict[str, dict[int, dict[str, float]]], repeats: int, seed: int,
    load: tuple[float, float, float],
) -> None:
    lo, hi = SIZES[0], SIZES[-1]
    lines = [
        "## Fit scaling with the number of points\n",
        f"Command: `python benchmarks/bench_scaling.py --repeats {repeats} --seed {seed}` "
        f"({platform.processor() or platform.machine()}, shared 2-core machine; load average "
        f"{load[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the end). Sphere and "
        "cylinder fits (automatic initialisation) of fresh random draws: random radius "
        "0.05-0.3 m and pose, sphere caps of 60-90° half-angle, cylinder sectors of 120-360° "
        "and 2-4 radii long, 1 mm Gaussian noise. Median wall time of one `fit` over "
        f"{repeats} draws per size, after a first fit of that size (whose time, including any "
        "solver build, is the *first* column). All sizes measured side by side in one run.\n",
        "Goals: time per point at 10⁵ ≤ 1.5× the time per point at 10³; a 10⁵-point fit "
        "< 2 s.\n",
        "| kind | points | first fit [s] | median fit [s] | time per point [µs] | "
        "ratio to 10³ | max radius error [mm] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for kind, rows in table.items():
        base = rows[lo]["per_point"]
        for n, r in rows.items():
            lines.append(
                f"| {kind} | {n} | {r['first']:.3f} | {r['median']:.3f} | "
                f"{r['per_point'] * 1e6:.2f} | {r['per_point'] / base:.3f} | "
                f"{r['radius_error'] * 1e3:.3f} |"
            )
    lines.append("")
    for kind, rows in table.items():
        ratio = rows[hi]["per_point"] / rows[lo]["per_point"]
        ok = ratio <= 1.5 and rows[hi]["median"] < 2.0
        lines.append(
            f"- {kind}: time per point at {hi} / at {lo} = {ratio:.3f}; {hi}-point fit "
            f"{rows[hi]['median']:.3f} s: goal {'met' if ok else 'missed'}."
        )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    tmp = RESULTS.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    tmp.replace(RESULTS)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=2026)
    args = parser.parse_args()
    load = os.getloadavg()
    write(run(args.repeats, args.seed), args.repeats, args.seed, load)
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
