"""Benchmark of tactile_opt.fitting against what a user would otherwise reach for.

Same data sets for every method, in one run: cylinders (radius 0.115 and 0.09 m, arcs of
60°, 120°, 200°, 12 cm tall) and sphere caps (50°, 90°), 8–40 points, 1 mm Gaussian noise,
random poses. Methods:

* ``ours`` — :func:`tactile_opt.fitting.fit`, automatic initialisation (cold);
* ``ours-warm`` / ``ours-ipopt-warm`` — the same, warm-started from the fit without the last
  point (what the mapping loop does when a touch arrives), Gauss–Newton SQP vs IPOPT;
* ``scipy`` — ``scipy.optimize.least_squares`` on the same geometric residual over the natural
  parameters, started from PCA (largest principal direction as the axis) — what a user writes;
  ``scipy-warm`` — started from the same previous fit as ``ours-warm``;
* ``pyransac3d`` and ``scikit-spatial`` — skipped cleanly if not installed
  (``pip install tactile_opt[bench]``).

A fit *converges* if its radius error is below 5 Cramér–Rao standard deviations and (for
cylinders) its axis error below 5 CRB angular standard deviations.

A second part measures the **automatic initialisation of torus, cone and elliptic cylinder**
(no guess) on random partial patches drawn by each kind's ``random_patch`` (random dimensions,
pose and coverage; 8–40 points; 1 mm noise) from ``--init-seed``, a seed never used while the
starts were developed (development used seeds 99, 1000–1013 and 3000–3099). The
*least-squares optimum* of a patch is the lowest cost among the automatic fit, a fit
warm-started at the truth and a dense multi-start (``DENSE_STARTS`` random primitives of the
kind through the points' centroid, each solved by the same solver), counting only solves that
stop at a minimum (a solve that runs off to a degenerate limit finds an infimum, reported
apart); the automatic fit *reaches* it when its Δχ² = (cost − optimum) / σ² is at most
``OPTIMUM_DCHI2``. It also reports the noise-free full-ring tori (40/60/100/200 points) and
the peers' test tori (geomfitty, pyRANSAC-3D/Open3D). Writes ``benchmarks/results/fitting.md``.

Run from the repository root: ``python -m benchmarks.bench_fitting [--trials N] [--seed S]
[--cases C] [--init-seed S2]``
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import platform
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import numpy as np
import scipy.optimize

from tactile_opt.errors import InvalidInputError, TactileOptError
from tactile_opt.fitting import crb, fit
from tactile_opt.fitting.nls import _compiled, _solve_starts, prepare_points
from tactile_opt.fitting.parameterisations import minimal_from_primitive
from tactile_opt.geometry import Cylinder, Primitive, Sphere, Torus, axis_angle
from tactile_opt.kinds import lookup
from tactile_opt.kinds.patches import random_pose

RESULTS = Path(__file__).parent / "results" / "fitting.md"
INIT_RESULTS = RESULTS.with_name("fitting_init.md")
NOISE = 1e-3
log = logging.getLogger("bench_fitting")


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


# -- comparators: each returns (radius, axis or None) or raises ---------------------------
def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def scipy_cylinder(pts: np.ndarray, x0: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    if x0 is None:  # what a user would write: PCA axis, centroid, mean distance
        m = pts.mean(axis=0)
        _, _, vt = np.linalg.svd(pts - m)
        a = vt[0]
        rad = pts - m - np.outer((pts - m) @ a, a)
        x0 = np.concatenate([m, a, [np.mean(np.linalg.norm(rad, axis=1))]])

    def res(x: np.ndarray) -> np.ndarray:
        a = x[3:6] / np.linalg.norm(x[3:6])
        q = pts - x[:3]
        return np.linalg.norm(q - np.outer(q @ a, a), axis=1) - x[6]

    sol = scipy.optimize.least_squares(res, x0, method="lm")
    return abs(float(sol.x[6])), _unit(sol.x[3:6])


def scipy_sphere(pts: np.ndarray, x0: np.ndarray | None = None) -> tuple[float, None]:
    if x0 is None:
        m = pts.mean(axis=0)
        x0 = np.concatenate([m, [np.mean(np.linalg.norm(pts - m, axis=1))]])
    sol = scipy.optimize.least_squares(
        lambda x: np.linalg.norm(pts - x[:3], axis=1) - x[3], x0, method="lm"
    )
    return abs(float(sol.x[3])), None


def pyransac_cylinder(pts: np.ndarray) -> tuple[float, np.ndarray]:
    import pyransac3d

    r = pyransac3d.Cylinder().fit(pts, thresh=3 * NOISE, maxIteration=200)
    return float(r[2]), _unit(np.asarray(r[1], dtype=float))


def pyransac_sphere(pts: np.ndarray) -> tuple[float, None]:
    import pyransac3d

    r = pyransac3d.Sphere().fit(pts, thresh=3 * NOISE, maxIteration=200)
    return float(r[1]), None


def skspatial_cylinder(pts: np.ndarray) -> tuple[float, np.ndarray]:
    from skspatial.objects import Cylinder as SkCylinder

    c = SkCylinder.best_fit(pts)
    return float(c.radius), _unit(np.asarray(c.vector, dtype=float))


def skspatial_sphere(pts: np.ndarray) -> tuple[float, None]:
    from skspatial.objects import Sphere as SkSphere

    return float(SkSphere.best_fit(pts).radius), None


def _available(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


Fitted = tuple[float, np.ndarray | None]


def _run_methods(
    kind: str, pts: np.ndarray, have_ransac: bool, have_sk: bool
) -> dict[str, tuple[float, np.ndarray | None, float]]:
    """Run every method on one data set: ``name -> (radius, axis or None, seconds)``."""
    prev = fit(pts[:-1], kind)  # the state before the last touch (outside the timings)
    scipy_fit = scipy_cylinder if kind == "cylinder" else scipy_sphere

    def ours(**kw: object) -> Fitted:
        res = fit(pts, kind, **kw)  # type: ignore[arg-type]
        return res.primitive.radius, getattr(res.primitive, "axis", None)  # type: ignore[attr-defined]

    methods: dict[str, Callable[[], Fitted]] = {
        "ours": ours,
        "ours-warm": lambda: ours(initial=prev),
        "ours-ipopt-warm": lambda: ours(initial=prev, method="ipopt"),
        "scipy": lambda: scipy_fit(pts),
        "scipy-warm": lambda: scipy_fit(pts, prev.primitive.to_params()),
    }
    if have_ransac:
        ransac = pyransac_cylinder if kind == "cylinder" else pyransac_sphere
        methods["pyransac3d"] = lambda: ransac(pts)
    if have_sk:
        sk = skspatial_cylinder if kind == "cylinder" else skspatial_sphere
        methods["scikit-spatial"] = lambda: sk(pts)
    out = {}
    for name, fn in methods.items():
        t0 = time.perf_counter()
        try:
            r_fit, a_fit = fn()
        except (TactileOptError, ValueError, np.linalg.LinAlgError, IndexError):
            r_fit, a_fit = float("nan"), None
        out[name] = (r_fit, a_fit, time.perf_counter() - t0)
    return out


# -- the run ---------------------------------------------------------------------------------
def run(trials: int, seed: int) -> str:
    seeds = np.random.SeedSequence(seed)
    cells = []
    for radius in (0.115, 0.09):
        for arc in (60, 120, 200):
            for n in (8, 12, 20, 40):
                cells.append(("cylinder", radius, arc, n))
    for cap in (50, 90):
        for n in (8, 12, 20, 40):
            cells.append(("sphere", 0.09, cap, n))
    have_ransac, have_sk = _available("pyransac3d"), _available("skspatial")
    rows = []
    agg: dict[str, list] = defaultdict(list)
    for cell, ss in zip(cells, seeds.spawn(len(cells)), strict=True):
        kind, radius, cover, n = cell
        rng = np.random.default_rng(ss)
        stats: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
        for _ in range(trials):
            rot, shift = _random_rotation(rng), rng.normal(0.0, 0.3, 3)
            if kind == "cylinder":
                truth = Cylinder([0, 0, 0], [0, 0, 1], radius).transformed(rot, shift)
                half = np.radians(cover) / 2
                nominal = truth.sample(
                    rng, n, angle_range=(-half, half), height_range=(-0.06, 0.06)
                )
            else:
                truth = Sphere([0, 0, 0], radius).transformed(rot, shift)
                nominal = truth.sample(rng, n, direction=rot[:, 2], cap_angle=np.radians(cover) / 2)
            pts = nominal + rng.normal(0.0, NOISE, nominal.shape)
            bound = crb(truth, nominal, NOISE)
            r_sd = bound.std["radius"]
            a_sd = float(np.sqrt(np.trace(bound.covariance[3:6, 3:6]))) if kind == "cylinder" else 0
            stats["_crb"]["r_sd"].append(r_sd)

            for name, (r_fit, a_fit, dt) in _run_methods(kind, pts, have_ransac, have_sk).items():
                err = r_fit - radius
                axis_ok = kind != "cylinder" or (
                    a_fit is not None and axis_angle(a_fit, truth.axis) < 5 * a_sd
                )
                if np.isfinite(r_fit) and abs(err) < 5 * r_sd and axis_ok:
                    stats[name]["err2"].append(err * err)
                    stats[name]["crb2"].append(r_sd * r_sd)
                    stats[name]["ok"].append(1)
                else:
                    stats[name]["ok"].append(0)
                stats[name]["time"].append(dt)
        for name, st in stats.items():
            if name == "_crb":
                continue
            conv = float(np.mean(st["ok"]))
            ratio = (
                float(np.sqrt(np.sum(st["err2"]) / np.sum(st["crb2"]))) if st["err2"] else np.nan
            )
            med = float(np.median(st["time"])) * 1e3
            rows.append((kind, radius, cover, n, name, conv, ratio, med))
            agg[name].append((kind, cover, n, conv, ratio, med, st["ok"], st["err2"], st["crb2"]))
        log.info("done %s", cell)
    return _report(rows, agg, trials, seed, have_ransac, have_sk)


def _warm_timing(repeats: int, seed: int) -> dict[str, float]:
    """Median warm time of a 30-point 120° cylinder fit: ours (GN / IPOPT) vs scipy."""
    rng = np.random.default_rng(seed)
    truth = Cylinder([0.1, 0.2, 0.3], [0.2, 0.3, 1.0], 0.115)
    out: dict[str, list[float]] = defaultdict(list)
    for _ in range(repeats):
        pts = truth.sample(rng, 30, angle_range=(0, 2 * np.pi / 3), height_range=(-0.06, 0.06))
        pts = pts + rng.normal(0, NOISE, pts.shape)
        prev = fit(pts[:-1], "cylinder")
        calls: tuple[tuple[str, Callable[..., object], tuple, dict], ...] = (
            ("ours-warm (Gauss-Newton SQP)", fit, (pts, "cylinder"), {"initial": prev}),
            (
                "ours-warm (IPOPT)",
                fit,
                (pts, "cylinder"),
                {"initial": prev, "method": "ipopt"},
            ),
            ("ours cold (auto-init)", fit, (pts, "cylinder"), {}),
            ("scipy least_squares warm", scipy_cylinder, (pts, prev.primitive.to_params()), {}),
        )
        for name, fn, args, kwargs in calls:
            t0 = time.perf_counter()
            fn(*args, **kwargs)
            out[name].append(time.perf_counter() - t0)
    return {k: float(np.median(v)) * 1e3 for k, v in out.items()}


def _report(rows, agg, trials, seed, have_ransac, have_sk) -> str:  # type: ignore[no-untyped-def]
    warm = _warm_timing(200, seed + 1)
    lines = [
        "# Fitting benchmark",
        "",
        f"Command: `python -m benchmarks.bench_fitting --trials {trials} --seed {seed} "
        "--cases C --init-seed S` (C and S in the initialisation section)  ",
        f"Machine: {platform.machine()}, {platform.processor() or 'cpu'}, Python "
        f"{sys.version.split()[0]}, shared 2-core box; times are wall-clock medians.",
        "",
        "Skipped comparators: "
        + (
            ", ".join(
                n for n, h in (("pyransac3d", have_ransac), ("scikit-spatial", have_sk)) if not h
            )
            or "none"
        ),
        "",
        "A fit converges if |radius error| < 5 CRB sd and (cylinders) axis error < 5 CRB sd.",
        "RMSE/CRB is the radius RMSE over the converged trials divided by the RMS Cramér–Rao",
        "standard deviation of the same trials.",
        "",
        "## Goals",
        "",
    ]
    ours = agg["ours"]
    cyl = [a for a in ours if a[0] == "cylinder"]
    conv = np.mean([x for a in cyl for x in a[6]])
    lines.append(
        f"- Convergence from automatic initialisation on 60°–200° cylinder arcs (8–40 points): "
        f"**{100 * conv:.1f} %** (goal ≥ 99 %)."
    )
    sph = [a for a in ours if a[0] == "sphere"]
    lines.append(
        f"- Same on 50°/90° sphere caps: **{100 * np.mean([x for a in sph for x in a[6]]):.1f} %**."
    )
    big = [a for a in cyl if a[2] >= 12]
    pooled = np.sqrt(sum(np.sum(a[7]) for a in big) / sum(np.sum(a[8]) for a in big))
    worst = max(a[4] for a in big)
    lines.append(
        f"- Cylinder radius RMSE / CRB for n ≥ 12: pooled **{pooled:.3f}**, worst cell "
        f"**{worst:.3f}** (goal ≤ 1.1; a cell of {trials} trials has a sampling error of "
        f"about ±{100 / np.sqrt(2 * trials):.0f} % on this ratio)."
    )
    lines.append(
        f"- Warm 30-point cylinder fit: ours **{warm['ours-warm (Gauss-Newton SQP)']:.2f} ms** vs "
        f"scipy **{warm['scipy least_squares warm']:.2f} ms** (goal: no slower)."
    )
    lines += [
        "",
        "## Warm timing, 30-point 120° cylinder (200 repeats)",
        "",
        "| method | median [ms] |",
        "|---|---|",
    ]
    lines += [f"| {k} | {v:.3f} |" for k, v in warm.items()]
    lines += ["", "## Summary by method (all cells)", ""]
    lines += [
        "| method | kind | convergence | RMSE/CRB (n ≥ 12, pooled) | median time [ms] |",
        "|---|---|---|---|---|",
    ]
    for name, items in agg.items():
        for kind in ("cylinder", "sphere"):
            it = [a for a in items if a[0] == kind]
            c = np.mean([x for a in it for x in a[6]])
            bigs = [a for a in it if a[2] >= 12]
            num = sum(np.sum(a[7]) for a in bigs)
            den = sum(np.sum(a[8]) for a in bigs)
            ratio = np.sqrt(num / den) if den > 0 else float("nan")
            med = np.median([a[5] for a in it])
            lines.append(f"| {name} | {kind} | {100 * c:.1f} % | {_ratio(ratio)} | {med:.2f} |")
    lines += [
        "",
        "## Per cell",
        "",
        "| kind | radius [m] | coverage [°] | n | method | converged | RMSE/CRB | median [ms] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for kind, radius, cover, n, name, conv_, ratio, med in rows:
        lines.append(
            f"| {kind} | {radius} | {cover} | {n} | {name} | {100 * conv_:.0f} % "
            f"| {_ratio(ratio)} | {med:.2f} |"
        )
    lines += ["", "RMSE/CRB is \"–\" where no fit converged (no error to compare)."]
    return "\n".join(lines) + "\n"


# -- automatic initialisation of torus, cone, elliptic cylinder -----------------------------
INIT_KINDS = ("torus", "cone", "elliptic_cylinder")
#: Random starts of the dense multi-start reference, per patch.
DENSE_STARTS = 24  # see the module docstring
#: Largest Δχ² = (cost − optimum) / σ² of a fit that reaches the least-squares optimum.
OPTIMUM_DCHI2 = 1e-3


def _dense_start(kind: str, pts: np.ndarray, rng: np.random.Generator) -> Primitive:
    """A random primitive of ``kind`` (dimensions and orientation from the kind's
    ``random_patch``) moved so that its surface passes through the points' centroid: a start
    that never looks at the truth."""
    prim, _ = lookup(kind).random_patch(rng, 1)
    centre = pts.mean(axis=0)
    return prim.transformed(np.eye(3), centre - prim.project(centre)[0])


def _dense_costs(
    kind: str, pts: np.ndarray, rng: np.random.Generator
) -> tuple[list[float], list[float]]:
    """Costs [m²] of ``DENSE_STARTS`` random starts, each solved once (no fallback): of the
    solves that stopped at a minimum (solver success) and of those that ran away (iteration
    cap: an infimum at a degenerate limit, e.g. an elliptic cylinder kilometres wide)."""
    prep = prepare_points(pts, kind)
    cf = _compiled(kind, prep, "gauss-newton")
    starts = []
    for _ in range(DENSE_STARTS):
        try:
            starts.append(minimal_from_primitive(_dense_start(kind, pts, rng), prep.frame))
        except InvalidInputError:
            continue
    scale2 = prep.frame.scale**2
    solved = [c for c in _solve_starts(cf, prep, starts) if c.primitive is not None]
    minima = [c.out.cost * scale2 for c in solved if c.out.success]
    return minima, [c.out.cost * scale2 for c in solved if not c.out.success]


def _init_case(kind: str, n: int, rng: np.random.Generator) -> dict[str, float | bool]:
    truth, pts = lookup(kind).random_patch(rng, n)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    costs, runaway = _dense_costs(kind, pts, rng)
    try:
        warm = fit(pts, kind, sigma=NOISE, initial=truth)
        (costs if warm.solver_success else runaway).append(warm.cost)
    except TactileOptError:
        pass
    t0 = time.perf_counter()
    try:
        res = fit(pts, kind, sigma=NOISE)
    except TactileOptError:
        return {"error": True, "time": time.perf_counter() - t0}
    dt = time.perf_counter() - t0
    best = min([res.cost, *costs])
    return {
        "runaway": min(runaway, default=np.inf) < best - OPTIMUM_DCHI2 * NOISE**2,
        "error": False,
        "time": dt,
        "dchi2": (res.cost - best) / NOISE**2,
        "strict": res.cost <= best * (1 + 1e-6),
        "converged": res.converged,
        "rms_over": res.rms > 3 * NOISE,
    }


def _ring_cases(rng: np.random.Generator) -> dict[int, tuple[int, int]]:
    """Noise-free full rings (R 0.3, r 0.1): n -> (right, converged with wrong parameters)."""
    out = {}
    for n in (40, 60, 100, 200):
        right = wrong = 0
        for _ in range(10):
            truth = Torus([0, 0, 0], [0, 0, 1], 0.3, 0.1).transformed(*random_pose(rng))
            res = fit(truth.sample(rng, n), "torus")
            ok = res.primitive.isclose(truth, atol=1e-6)
            right += ok and res.converged
            wrong += res.converged and not ok
        out[n] = (right, wrong)
    return out


def _peer_tori() -> list[tuple[str, Torus, np.ndarray]]:
    """geomfitty's 16-point test torus and the 600 vertices of Open3D's default torus mesh
    (pyRANSAC-3D's test torus), built here from their definitions."""
    quarter = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]], dtype=float)
    rings = [np.column_stack([k * quarter, np.full(4, z)]) for k, z in ((1, 0), (3, 0))]
    rings += [np.column_stack([2 * quarter, np.full(4, z)]) for z in (1.0, -1.0)]
    geomfitty = np.vstack(rings) + np.array([1.0, 1.0, 0.0])
    u = np.repeat(np.arange(30) * 2 * np.pi / 30, 20)
    v = np.tile(np.arange(20) * 2 * np.pi / 20, 30)
    rad = 5.0 + 0.5 * np.cos(v)
    o3d = np.column_stack([rad * np.cos(u), rad * np.sin(u), 0.5 * np.sin(v)])
    o3d_torus = Torus([0, 0, 0], [0, 0, 1], 5, 0.5)
    return [
        ("geomfitty (16 exact points, R 2, r 1)", Torus([1, 1, 0], [0, 0, 1], 2, 1), geomfitty),
        ("pyRANSAC-3D / Open3D (600 vertices, R 5, r 0.5)", o3d_torus, o3d),
    ]


def run_init(cases: int, seed: int) -> list[str]:
    """The initialisation part of the report (markdown lines)."""
    seqs = np.random.SeedSequence(seed).spawn(len(INIT_KINDS) + 1)
    lines = [
        "## Automatic initialisation: torus, cone, elliptic cylinder",
        "",
        f"`--cases {cases} --init-seed {seed}` (fresh: development used seeds 99, 1000–1013 "
        f"and 3000–3099; seeds 2026 and 2027 checked the χ² widening of the torus shortlist, "
        f"chosen on one CI example). Random partial patches from each kind's `random_patch` "
        f"(its docstring gives the ranges), n ~ U{{8..40}}, σ = {NOISE * 1e3:g} mm, σ given "
        f"to the fit. The "
        f"least-squares optimum is the lowest cost of the automatic fit and of the solves that "
        f"stop at a minimum (solver success) from a warm start at the truth and from "
        f"{DENSE_STARTS} random starts of the same solver; *reached* means Δχ² = (cost − "
        f"optimum)/σ² ≤ {OPTIMUM_DCHI2:g} (*strict*: cost ≤ optimum·(1 + 1e-6)). *Runaway*: "
        f"patches where a reference solve lowered the cost further by running off to a "
        f"degenerate limit (iteration cap; e.g. semi-axes of kilometres) — an infimum, not a "
        f"minimum, so not the optimum.",
        "",
        "| kind | patches | reach the optimum | strict | errors | converged "
        "| converged with RMS > 3σ | runaway | median auto fit [ms] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for kind, ss in zip(INIT_KINDS, seqs, strict=False):
        rng = np.random.default_rng(ss)
        rows = [_init_case(kind, int(rng.integers(8, 41)), rng) for _ in range(cases)]
        ok = [r for r in rows if not r["error"]]
        reach = sum(r["dchi2"] <= OPTIMUM_DCHI2 for r in ok)
        lines.append(
            f"| {kind} | {cases} | **{100 * reach / cases:.1f} %** ({reach}) "
            f"| {sum(bool(r['strict']) for r in ok)} | {cases - len(ok)} "
            f"| {sum(bool(r['converged']) for r in ok)} "
            f"| **{sum(bool(r['converged'] and r['rms_over']) for r in ok)}** "
            f"| {sum(bool(r['runaway']) for r in ok)} "
            f"| {1e3 * np.median([r['time'] for r in rows]):.1f} |"
        )
        log.info("init %s done", kind)
    rings = _ring_cases(np.random.default_rng(seqs[-1]))
    lines += [
        "",
        "Noise-free tori sampled around the whole ring (R 0.3, r 0.1, random poses, 10 sets "
        "each; right = within 1e-6 m of the truth and converged):",
        "",
        "| points | right | converged with wrong parameters |",
        "|---|---|---|",
    ]
    lines += [f"| {n} | {r}/10 | {w} |" for n, (r, w) in rings.items()]
    lines += ["", "| peer test torus | R | r | converged | max abs residual [m] |"]
    lines += ["|---|---|---|---|---|"]
    for name, _, pts in _peer_tori():
        res = fit(pts, "torus")
        t = res.primitive
        lines.append(
            f"| {name} | {t.major_radius:.9g} | {t.minor_radius:.9g} | {res.converged} "  # type: ignore[attr-defined]
            f"| {np.max(np.abs(res.residuals)):.1e} |"
        )
    return lines


def _ratio(x: float) -> str:
    """An RMSE/CRB cell: three decimals, or "–" when undefined (nothing converged)."""
    return f"{x:.3f}" if np.isfinite(x) else "–"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=40)
    parser.add_argument("--seed", type=int, default=2009)
    parser.add_argument("--cases", type=int, default=300, help="patches per kind (init part)")
    parser.add_argument("--init-seed", type=int, default=2015)
    parser.add_argument(
        "--init-only",
        action="store_true",
        help=f"only the initialisation part, into {INIT_RESULTS.name}",
    )
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    init = run_init(args.cases, args.init_seed)
    if args.init_only:
        command = (
            f"Command: `python benchmarks/bench_fitting.py --init-only --cases {args.cases} "
            f"--init-seed {args.init_seed}`."
        )
        INIT_RESULTS.write_text("\n".join([init[0], "", command, *init[1:]]) + "\n", "utf-8")
        log.info("wrote %s", INIT_RESULTS)
        return
    text = run(args.trials, args.seed) + "\n" + "\n".join(init) + "\n"
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(text, encoding="utf-8")
    log.info("wrote %s", RESULTS)


if __name__ == "__main__":
    main()
