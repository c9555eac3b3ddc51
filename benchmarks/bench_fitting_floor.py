"""How many touches the noise alone demands: the Cramér–Rao floor of each fitting's walls.

Usage::

    python benchmarks/bench_fitting_floor.py [--draws 20] [--first-draw 100] [--paths 4000]
        [--tolerance 0.01] [--noise 0.001]

The oracle stop of :mod:`bench_fittings` asks every wall's dimensions within ``--tolerance``
(relative; for a cone its half-angle, for a torus both radii). Whatever the strategy, a
least-squares fit of a wall from ``n`` touches with ``--noise`` σ has a standard deviation of
at least ``s₁ / √n`` per dimension, ``s₁`` from the Cramér–Rao bound
(:func:`tactile_opt.fitting.crb`). This script computes, for every wall of every family (draws
``first-draw …``, the same draws as ``bench_fittings``) and of the built-in junction, the
touches ``n₁ = (s₁ / (tolerance · dimension))²`` at which that standard deviation equals the
tolerance, for touches spread over the wall as random probe paths from the workspace reach it
(``--paths`` straight paths, the distribution of
:func:`tactile_opt.environments.probe_hits`, as in ``reach_report``). At ``n₁`` a fit is
still off by more than the tolerance about one time in three; the oracle, which stops the
first time every error is within tolerance, can be lucky earlier, so ``n₁`` is a scale, not
a hard bound. A wall needs at least its kind's parameter count + 1 touches in any case.

The floor of a draw is the sum over its walls of ``max(n₁, dof + 1)``, for free fits of every
wall. For the elbows it is also given with the bend held tangent to both legs (the legs taken
as exact, the bend radius the only free parameter: the strongest relation an elbow has), which
is what a joint elbow fit could at best reach.

Writes ``benchmarks/results/fitting_floor.md``. No exploration runs, no setting chosen: pure
analysis of the draws' geometry.
"""

from __future__ import annotations

import argparse
import platform
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from tactile_opt.environments import (
    FITTING_FAMILIES,
    Environment,
    fitting,
    junction,
    probe_hits,
)
from tactile_opt.fitting import crb
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.geometry import Cone, Cylinder, Primitive, Torus

RESULTS = Path(__file__).parent / "results" / "fitting_floor.md"


def wall_hits(env: Environment, n_paths: int, seed: int) -> dict[str, np.ndarray]:
    """Noise-free contact points of ``n_paths`` random straight probe paths
    (:func:`~tactile_opt.environments.probe_hits`), per wall label."""
    hits = probe_hits(env, n_paths, seed)
    out: dict[str, list[np.ndarray]] = {}
    for lab, hit, p in zip(hits.labels, hits.hit, hits.points, strict=True):
        if hit:
            out.setdefault(lab, []).append(p)
    return {k: np.array(v) for k, v in out.items()}


def _one_touch_std(primitive: Primitive, points: np.ndarray, noise: float) -> dict[str, float]:
    """Per judged dimension: the Cramér–Rao standard deviation scaled to one touch [m, rad]."""
    bound = crb(primitive, points, noise)
    scale = np.sqrt(len(points))
    if primitive.kind == "plane":  # judged on the normal's angle: the normal block's trace
        cov = bound.covariance[3:6, 3:6]
        return {"normal": float(np.sqrt(max(np.trace(cov), 0.0)) * scale)}
    return {k: v * scale for k, v in bound.std.items()}


def touches_needed(
    primitive: Primitive, points: np.ndarray, noise: float, tolerance: float
) -> tuple[float, str]:
    """``(n₁, dimension)``: touches at which the worst judged dimension's σ is the tolerance
    (a relative one; radians for a plane's normal), and that dimension's name."""
    s1 = _one_touch_std(primitive, points, noise)
    dims = primitive.dimensions()
    need = {
        k: (s / (tolerance if k == "normal" else tolerance * abs(dims[k]))) ** 2
        for k, s in s1.items()
    }
    worst = max(need, key=need.__getitem__)
    return float(need[worst]), worst


def _joint_needed(
    make: Callable[[np.ndarray], Primitive],
    theta: np.ndarray,
    points: np.ndarray,
    noise: float,
    target: float,
) -> float:
    """``n₁`` of parameter 0 of the family ``make(theta)`` (true at ``theta``) from touches at
    ``points``: Fisher information by central differences, target σ ``target``."""
    cols = []
    for i in range(len(theta)):
        h = np.zeros_like(theta)
        h[i] = 1e-6 * max(abs(theta[i]), 1.0)
        cols.append(
            (make(theta + h).signed_distance(points) - make(theta - h).signed_distance(points))
            / (2 * h[i])
        )
    jac = np.column_stack(cols)
    cov = np.linalg.inv(jac.T @ jac / len(points)) * noise**2  # per touch
    return float(cov[0, 0] / target**2)


def joint_needed(
    env: Environment, points: np.ndarray, noise: float, tolerance: float
) -> float | None:
    """``n₁`` of the fitting's special wall under its strongest relation, or None.

    - elbow: the bend tangent to both (exact) legs; its centre moves on the bisector of the
      legs' axes, at ``R / sin(θ/2)`` from their intersection; ``R`` is the only parameter;
    - concentric reducer: the taper coaxial with the (exact) big pipe; apex height on the
      axis and half-angle are free.
    """
    gt = env.ground_truth
    if isinstance(gt.get("bend"), Torus):
        bend, leg_in, leg_out = gt["bend"], gt["leg_in"], gt["leg_out"]
        a = np.column_stack([leg_in.axis, -leg_out.axis])
        s = np.linalg.lstsq(a, leg_out.point - leg_in.point, rcond=None)[0]
        cross = leg_in.point + s[0] * leg_in.axis
        towards = bend.center - cross
        ratio = float(np.linalg.norm(towards)) / bend.major_radius
        towards /= np.linalg.norm(towards)

        def torus(th: np.ndarray) -> Torus:
            return Torus(cross + ratio * th[0] * towards, bend.axis, th[0], bend.minor_radius)

        theta = np.array([bend.major_radius])
        return _joint_needed(torus, theta, points, noise, tolerance * bend.major_radius)
    cone, big = gt.get("taper"), gt.get("big_pipe")
    if isinstance(cone, Cone) and isinstance(big, Cylinder):
        if np.linalg.norm(np.cross(cone.apex - big.point, big.axis)) > 1e-9:
            return None  # an eccentric reducer's taper is oblique: no coaxial relation

        def coaxial(th: np.ndarray) -> Cone:
            return Cone(cone.apex + th[1] * cone.axis, cone.axis, th[0])

        theta = np.array([cone.half_angle, 0.0])
        return _joint_needed(coaxial, theta, points, noise, tolerance * cone.half_angle)
    return None


def draw_floor(
    env: Environment, n_paths: int, seed: int, noise: float, tolerance: float
) -> dict[str, object]:
    """Per wall ``(kind, n₁, dimension, share of paths)`` and the draw's floor."""
    hits = wall_hits(env, n_paths, seed)
    walls = {}
    total = 0.0
    for s in env.walls:
        pts = hits.get(s.label)
        dof = kind_spec(s.primitive.kind).dof
        if pts is None or len(pts) <= dof:
            walls[s.label] = (s.primitive.kind, float("inf"), "unreached", 0.0)
            total = float("inf")
            continue
        n1, dim = touches_needed(s.primitive, pts, noise, tolerance)
        walls[s.label] = (s.primitive.kind, n1, dim, len(pts) / n_paths)
        total += max(n1, dof + 1)
    out: dict[str, object] = {"walls": walls, "floor": total}
    special = "bend" if "bend" in walls else "taper" if "taper" in walls else None
    if special is not None and special in hits:
        joint = joint_needed(env, hits[special], noise, tolerance)
        if joint is not None:
            dof = kind_spec(walls[special][0]).dof
            out["floor_joint"] = total - max(walls[special][1], dof + 1) + max(joint, 3)
            out["special_joint"] = (special, joint)
    return out


def _fmt(x: float) -> str:
    return "∞" if not np.isfinite(x) else f"{x:.0f}"


def family_rows(
    name: str,
    draw: Callable[[int], Environment],
    seeds: Sequence[int],
    args: argparse.Namespace,
) -> tuple[str, list[str]]:
    """Summary row and per-draw detail lines of one family."""
    res = [draw_floor(draw(s), args.paths, s, args.noise, args.tolerance) for s in seeds]
    floors = np.array([r["floor"] for r in res], dtype=float)
    limit = 2.0 * args.junction_touches
    worst = [max(r["walls"].items(), key=lambda kv: kv[1][1]) for r in res]
    labels = [f"{lab} ({w[0]} {w[2]})" for lab, w in worst]
    common = max(set(labels), key=labels.count)

    def stats(x: np.ndarray) -> str:
        return (
            f"{_fmt(np.median(x))} ({_fmt(x.min())}–{_fmt(x.max())}) | "
            f"{int(np.sum(x > limit))}/{len(x)}"
        )

    joint = np.array([r.get("floor_joint", np.nan) for r in res], dtype=float)
    joint_cell = stats(joint) if np.all(np.isfinite(joint)) else "– | –"
    row = f"| {name} | {len(seeds)} | {stats(floors)} | {common} | {joint_cell} |"
    extra = []
    for s, r in zip(seeds, res, strict=True):
        walls = ", ".join(
            f"{lab} {w[0]} {_fmt(w[1])} ({w[2]}, {100 * w[3]:.0f} % of paths)"
            for lab, w in r["walls"].items()
        )
        j = r.get("special_joint")
        t = f"; {j[0]} under its relation: {_fmt(j[1])}" if j else ""
        extra.append(f"- {name}@{s}: floor {_fmt(r['floor'])} — {walls}{t}")
    return row, extra


def main(argv: Sequence[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--first-draw", type=int, default=100)
    ap.add_argument("--paths", type=int, default=4000)
    ap.add_argument("--tolerance", type=float, default=0.01)
    ap.add_argument("--noise", type=float, default=0.001)
    ap.add_argument(
        "--junction-touches",
        type=float,
        required=True,
        help="the junction's measured mean touches to the oracle stop (bench_fittings), "
        "against which a floor is compared (the ratio goal: 2x)",
    )
    args = ap.parse_args(argv)
    seeds = list(range(args.first_draw, args.first_draw + args.draws))
    ref = draw_floor(junction(), args.paths, 0, args.noise, args.tolerance)
    rows, details = [], []
    for fam in FITTING_FAMILIES:
        r, d = family_rows(fam, lambda s, f=fam: fitting(f, s), seeds, args)
        rows.append(r)
        details += d
    ref_walls = ", ".join(f"{lab} {w[0]} {_fmt(w[1])} ({w[2]})" for lab, w in ref["walls"].items())
    limit = 2.0 * args.junction_touches
    lines = [
        "## Touches the noise demands: the Cramér–Rao floor of the fittings (issue 15)",
        "",
        f"Command: `python benchmarks/bench_fitting_floor.py --draws {args.draws} --first-draw "
        f"{args.first_draw} --paths {args.paths} --tolerance {args.tolerance} --noise "
        f"{args.noise} --junction-touches {args.junction_touches:g}` (draws "
        f"{seeds[0]}–{seeds[-1]}, those of `bench_fittings`; no setting is chosen here).",
        "",
        f"For each wall, `n₁` = touches at which the Cramér–Rao σ of its worst judged dimension "
        f"equals the {100 * args.tolerance:g} % tolerance ({1000 * args.noise:g} mm noise, touches "
        f"spread as {args.paths} random probe paths from the workspace reach the wall; a plane "
        "is judged on its normal's angle). A draw's floor is Σ over walls of max(n₁, dof + 1) "
        "with a free fit of every wall; the *joint* floor holds the fitting's special wall to "
        "its strongest relation with exact neighbours (an elbow's bend tangent to both legs: "
        "only its radius free; a concentric reducer's taper coaxial with the pipe: apex height "
        "and half-angle free). At the floor a fit is still outside the tolerance about one "
        "time in three, so it is a scale for what any strategy must spend, not a hard bound. "
        f"Compared with {limit:g} touches = 2× the junction's measured mean "
        f"({args.junction_touches:g}, `bench_fittings`), the issue's touch-ratio goal. The "
        f"junction's own floor is {_fmt(float(ref['floor']))} touches ({ref_walls}): its "
        "measured touches go to finding the walls, not to beating the noise.",
        "",
        f"| family | draws | floor: median (range) | draws with floor > {limit:g} | wall that "
        f"sets it (most draws) | joint floor: median (range) | draws with joint floor > "
        f"{limit:g} |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
        "Per draw (wall kind, n₁, the dimension that sets it, share of probe paths that touch "
        "the wall):",
        "",
        *details,
        "",
        f"Machine: {platform.machine()}, CPython {platform.python_version()}, numpy "
        f"{np.__version__}.",
        "",
    ]
    RESULTS.write_text("\n".join(lines), encoding="utf-8")
    return RESULTS


if __name__ == "__main__":
    print(f"wrote {main()}")
