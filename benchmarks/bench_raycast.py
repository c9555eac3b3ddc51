"""Batched ray casts per second in a junction-like solid, exact and with perturbed walls.

The solid is the free space of the paper's junction: the union of a main bore (cylinder of
radius 0.115 m along z) and a lateral bore (radius 0.09 m, axis tilted 5°, axes intersecting),
intersected with a slab between two planes 2 m apart. Rays start at random interior points
(uniform in a 0.1 m cube about the axes' intersection) in isotropic random directions, with no
distance limit. The perturbed case displaces all four walls by 1 % of the main radius
(σ = 1.15 mm) with correlation length 0.05 m.

Run ``python benchmarks/bench_raycast.py``; it writes ``benchmarks/results/raycast.md``.
"""

from __future__ import annotations

import platform
import time
from pathlib import Path

import numpy as np

from tactile_opt.geometry import Cylinder, PerturbedSurface, Plane
from tactile_opt.geometry.csg import Solid, intersection, leaf, union

MAIN_RADIUS = 0.115  # [m]
LATERAL_RADIUS = 0.09  # [m]
TILT = np.deg2rad(5.0)  # [rad]
HALF_LENGTH = 1.0  # [m]
FRACTION = 0.01
CORRELATION_LENGTH = 0.05  # [m]
GOALS = {"exact": 1e5, "perturbed": 1e4}
RESULTS = Path(__file__).parent / "results" / "raycast.md"


def junction(perturbed: bool, seed: int = 0) -> Solid:
    walls = {
        "main": Cylinder([0, 0, 0], [0, 0, 1], MAIN_RADIUS),
        "lateral": Cylinder([0, 0, 0], [np.sin(TILT), 0, np.cos(TILT)], LATERAL_RADIUS),
        "bottom": Plane([0, 0, -HALF_LENGTH], [0, 0, -1]),
        "top": Plane([0, 0, HALF_LENGTH], [0, 0, 1]),
    }
    seeds = np.random.SeedSequence(seed).spawn(len(walls))
    leaves = []
    for (name, wall), s in zip(walls.items(), seeds, strict=True):
        if perturbed:
            wall = PerturbedSurface.relative(
                wall,
                FRACTION,
                correlation_length=CORRELATION_LENGTH,
                seed=s,
                reference_size=MAIN_RADIUS,
            )
        leaves.append(leaf(wall, name))
    return intersection(union(leaves[0], leaves[1]), leaves[2], leaves[3])


def rays_per_second(solid: Solid, n: int, repeats: int, rng: np.random.Generator) -> list[float]:
    rates = []
    for _ in range(repeats):
        origins = rng.uniform(-0.05, 0.05, (n, 3))
        directions = rng.normal(size=(n, 3))
        start = time.perf_counter()
        hits = solid.cast_rays(origins, directions)
        elapsed = time.perf_counter() - start
        assert hits.hit.all(), "every ray from inside a bounded solid must hit"
        rates.append(n / elapsed)
    return rates


def main() -> None:
    rng = np.random.default_rng(20090101)
    cases = {
        "exact": (junction(False), 100_000, 7),
        "perturbed": (junction(True), 20_000, 5),
    }
    rows = []
    for name, (solid, n, repeats) in cases.items():
        rays_per_second(solid, min(n, 2000), 1, rng)  # warm-up
        rates = rays_per_second(solid, n, repeats, rng)
        best, median = max(rates), float(np.median(rates))
        met = "yes" if median >= GOALS[name] else "no"
        rows.append(
            f"| {name} | {n} | {repeats} | {median:,.0f} | {best:,.0f} | "
            f"{GOALS[name]:,.0f} | {met} |"
        )
    text = "\n".join(
        [
            "# Ray casting benchmark",
            "",
            "Command: `python benchmarks/bench_raycast.py` (from the repository root).",
            "",
            "Junction-like solid: (main bore r = 0.115 m ∪ lateral bore r = 0.09 m, 5° tilt) ∩ "
            "slab 2 m; random interior starts, isotropic directions, no distance limit. "
            "Perturbed: all four walls, σ = 1 % of 0.115 m, ℓ = 0.05 m, 64 modes.",
            "",
            "| case | rays per batch | batches | median rays/s | best rays/s | goal | met |",
            "|---|---|---|---|---|---|---|",
            *rows,
            "",
            f"Machine: {platform.machine()}, {platform.python_implementation()} "
            f"{platform.python_version()}, numpy {np.__version__}; the 2 cores are shared, "
            "so rates vary with the load.",
            "",
        ]
    )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(text, encoding="utf-8")
    print(text)  # a script, not library code


if __name__ == "__main__":
    main()
