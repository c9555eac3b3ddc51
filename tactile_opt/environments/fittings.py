"""A library of pipe fittings the map has never seen, drawn with random dimensions (seeded).

``fitting(family, rng_or_seed)`` draws one environment of a family; :data:`FITTING_FAMILIES`
lists them. Every family is written with finite sections (:mod:`~tactile_opt.environments.
sections`, :mod:`~tactile_opt.environments.chains`), uses only the mapped kinds (plane, sphere,
cylinder, cone, torus, elliptic cylinder), and places the 4-DOF arm (the 3-DOF arm on a
prismatic link, links 0.2032 m and 0.1524 m) on a straight stroke with clearance from the walls,
so that every wall is within reach (``tactile-opt env show FAMILY@SEED`` prints the reachable
fraction of each; the generator checks that none is under
:data:`~tactile_opt.environments.checks.MIN_REACH_FRACTION`).

Ranges, scaled to the bores the arm works in (radius 0.1–0.2 m; the paper's bores are 0.115 and
0.09 m):

==================  ===========================================================================
family              drawn dimensions (and where the ranges come from)
==================  ===========================================================================
reducer             large bore R ∈ [0.1, 0.2] m; small/large ratio ∈ [0.55, 0.85] and length
                    H ∈ [0.6, 0.9] × 2R: ASME B16.9 concentric reducers one or two sizes down
                    (e.g. NPS 8×6: OD 219.1 → 168.3 mm, H = 152 mm; 12×8: 323.9 → 219.1 mm,
                    H = 203 mm; 4×3: H = 102 mm for OD 114.3 mm), i.e. half-angles 5°–18°
eccentric_reducer   the same sizes, flat on one side (B16.9 eccentric reducers): the small bore's
                    axis offset by R - r, joined by a right circular cone through both rims
elbow45, elbow90    bore r ∈ [0.1, 0.2] m; bend (centreline) radius ∈ [1.0, 1.5] × 2r: B16.9
                    short-radius (1.0 × NPS) to long-radius (1.5 × NPS) elbows
tee                 run R ∈ [0.1, 0.2] m; branch/run ratio ∈ [0.5, 1.0]: B16.9 straight and
                    reducing tees (outlets down to about half the run); branch at 90°
wye                 as the tee, branch at 30°–60° to the run (laterals are commonly 45°)
oval_casing         mean radius ∈ [0.1, 0.2] m; ovality (a - b) / mean ∈ [0.02, 0.10]: new casing
                    is round within about 1 % (API 5CT / ISO 11960 diameter tolerances); worn or
                    deformed casing shows several percent on multi-finger calipers
washout             bore r ∈ [0.1, 0.2] m with a spherical cavity of radius ∈ [1.3, 1.8] × r
                    (capped at 0.3 m, the arm's reach) centred up to 0.3 (R_c - r) off the axis:
                    washouts on caliper logs are commonly 1.2–2 × bit size
==================  ===========================================================================

Every family's axis runs along ``z`` with the fitting at ``z ≈ 0``; legs are open (they go on
beyond the arm's reach). The CLI spells a draw ``--env reducer`` (drawn with ``--seed``) or
``--env reducer@7`` (draw 7 whatever the run's seed).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from tactile_opt.environments._placement import arm_along, longest_clear_chord
from tactile_opt.environments.chains import Bend, Straight, Taper, chain_surfaces
from tactile_opt.environments.environment import Environment, SurfaceSpec
from tactile_opt.environments.sections import AxialSection
from tactile_opt.errors import ConfigError, InvalidInputError, UnknownNameError
from tactile_opt.geometry import Cone, Cylinder, EllipticCylinder, Plane, Sphere

__all__ = ["FITTING_FAMILIES", "fitting", "parse_fitting"]

Z = np.array([0.0, 0.0, 1.0])
DOWN = -Z
#: Margin beyond the fitting covered by the stroke, each side [m].
_OVERRUN = 0.25


def _env(name: str, surfaces, free_space: str, a, b, description: str) -> Environment:
    ws, start = arm_along(a, b)
    return Environment(name, tuple(surfaces), free_space, ws, start, description)


def _reducer(rng: np.random.Generator, name: str) -> Environment:
    big = rng.uniform(0.1, 0.2)
    small = big * rng.uniform(0.55, 0.85)
    length = 2.0 * big * rng.uniform(0.6, 0.9)
    specs = chain_surfaces(
        0.3 * Z,
        DOWN,
        big,
        [Straight("big_pipe", 0.3), Taper("taper", length, small), Straight("small_pipe")],
    )
    alpha = math.degrees(math.atan((big - small) / length))
    desc = (
        f"concentric reducer: bore {big:.3f} -> {small:.3f} m over {length:.3f} m "
        f"(half-angle {alpha:.1f} deg)"
    )
    return _env(
        name, specs, "big_pipe | taper | small_pipe", _OVERRUN * Z, -(length + _OVERRUN) * Z, desc
    )


def _eccentric_reducer(rng: np.random.Generator, name: str) -> Environment:
    big = rng.uniform(0.1, 0.2)
    small = big * rng.uniform(0.55, 0.85)
    length = 2.0 * big * rng.uniform(0.6, 0.9)
    e = big - small  # flat on the -x side
    o1, o2 = np.zeros(3), np.array([-e, 0.0, -length])
    apex = o1 + (o2 - o1) * big / e  # the centre of the homothety taking one rim to the other
    axis = (o1 - apex) / np.linalg.norm(o1 - apex)
    psi = np.linspace(0.0, 2.0 * np.pi, 721)
    rim = np.column_stack([big * np.cos(psi), big * np.sin(psi), np.zeros_like(psi)])
    g = rim - apex
    alpha = float(np.max(np.arccos(np.clip(g @ axis / np.linalg.norm(g, axis=1), -1, 1))))
    cone = Cone(apex, axis, alpha + 1e-6)
    z_cut = _cone_inside_disk(cone, o2, small, length)
    small_cyl = Cylinder(o2, Z, small)
    surfaces = (
        SurfaceSpec("big_pipe", Cylinder(o1, Z, big)),
        SurfaceSpec("big_end", Plane(o1, DOWN), wall=False),
        SurfaceSpec("taper", cone),
        SurfaceSpec("taper_bottom", Plane([0.0, 0.0, z_cut], DOWN), wall=False),
        SurfaceSpec("small_pipe", small_cyl, section=AxialSection.of(small_cyl, end=0.0)),
    )
    desc = (
        f"eccentric reducer (flat side at x = -{big:.3f}): bore {big:.3f} -> {small:.3f} m "
        f"over {length:.3f} m, axis offset {e:.3f} m"
    )
    free = "(big_pipe & (big_end | (taper & taper_bottom))) | small_pipe"
    a, b = np.array([-0.5 * e, 0.0, _OVERRUN]), np.array([-0.5 * e, 0.0, -length - _OVERRUN])
    return _env(name, surfaces, free, a, b, desc)


def _cone_inside_disk(cone: Cone, center: np.ndarray, radius: float, depth: float) -> float:
    """Highest ``z`` below ``-depth`` at which the cone's section lies inside the disk
    (``center``, ``radius``) of the plane ``z`` (bisection; the sections shrink to the apex)."""
    ca, sa = math.cos(cone.half_angle), math.sin(cone.half_angle)
    e1 = np.cross(cone.axis, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(cone.axis, e1)
    psi = np.linspace(0.0, 2.0 * np.pi, 361)[:, None]
    gen = ca * cone.axis + sa * (np.cos(psi) * e1 + np.sin(psi) * e2)  # generatrices

    def inside(z: float) -> bool:
        s = (z - cone.apex[2]) / gen[:, 2]
        p = cone.apex + s[:, None] * gen
        return bool(np.all(np.hypot(p[:, 0] - center[0], p[:, 1] - center[1]) < radius))

    lo, hi = cone.apex[2] + 1e-6, -depth
    if inside(hi):
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if inside(mid) else (lo, mid)
    return lo


def _elbow(angle_deg: float) -> Callable[[np.random.Generator, str], Environment]:
    def draw(rng: np.random.Generator, name: str) -> Environment:
        r = rng.uniform(0.1, 0.2)
        bend = 2.0 * r * rng.uniform(1.0, 1.5)
        angle = math.radians(angle_deg)
        toward = np.array([1.0, 0.0, 0.0])
        specs = chain_surfaces(
            0.4 * Z,
            DOWN,
            r,
            [Straight("leg_in", 0.4), Bend("bend", bend, angle, toward), Straight("leg_out")],
        )
        env0 = Environment(name, specs, "leg_in | bend | leg_out", *arm_along(0.3 * Z, 0.05 * Z))
        end = specs[1].section.center + bend * specs[1].section.direction(angle)
        out = math.sin(angle) * toward + math.cos(angle) * DOWN
        # chord ends on each leg, up to 0.5 r off its axis away from the bend's centre
        away_out = (end - specs[1].section.center) / bend
        heights, offsets = np.linspace(0.0, 0.45, 10), (0.0, 0.25 * r, 0.5 * r)
        ins = [h * Z - o * toward for h in heights for o in offsets]
        outs = [end + h * out + o * away_out for h in heights for o in offsets]
        a, b = longest_clear_chord(env0.contains, ins, outs, 0.3 * r)
        desc = (
            f"{angle_deg:g} deg elbow: bore {r:.3f} m, bend radius {bend:.3f} m "
            f"({bend / (2 * r):.2f} x diameter)"
        )
        return _env(name, specs, "leg_in | bend | leg_out", a, b, desc)

    return draw


def _branch(angle_range: tuple[float, float], kind: str):
    def draw(rng: np.random.Generator, name: str) -> Environment:
        run = rng.uniform(0.1, 0.2)
        branch = run * rng.uniform(0.5, 1.0)
        theta = math.radians(rng.uniform(*angle_range))
        axis = np.array([math.sin(theta), 0.0, -math.cos(theta)])
        lateral = Cylinder(np.zeros(3), axis, branch)
        surfaces = (
            SurfaceSpec("run", Cylinder(np.zeros(3), Z, run)),
            SurfaceSpec("branch", lateral, section=AxialSection.of(lateral, start=0.0)),
        )
        # the branch leaves the run over (R + r) / tan(theta) below the crotch
        depth = (run + branch) * math.cos(theta) / max(math.sin(theta), 1e-9)
        desc = (
            f"{kind}: run {run:.3f} m, branch {branch:.3f} m ({branch / run:.2f} of the run) "
            f"at {math.degrees(theta):.1f} deg"
        )
        return _env(name, surfaces, "run | branch", _OVERRUN * Z, -(depth + _OVERRUN) * Z, desc)

    return draw


def _oval_casing(rng: np.random.Generator, name: str) -> Environment:
    mean = rng.uniform(0.1, 0.2)
    ovality = rng.uniform(0.02, 0.10)
    psi = rng.uniform(0.0, math.pi)
    major = np.array([math.cos(psi), math.sin(psi), 0.0])
    a, b = mean * (1 + ovality / 2), mean * (1 - ovality / 2)
    casing = EllipticCylinder(np.zeros(3), Z, major, a, b)
    desc = f"ovalised casing: semi-axes {a:.4f} / {b:.4f} m, ovality {100 * ovality:.1f} %"
    return _env(name, (SurfaceSpec("casing", casing),), "casing", 0.3 * Z, -0.3 * Z, desc)


def _washout(rng: np.random.Generator, name: str) -> Environment:
    r = rng.uniform(0.1, 0.2)
    cavity = r * rng.uniform(1.3, min(1.8, 0.3 / r))
    off = rng.uniform(0.0, 0.3 * (cavity - r))
    psi = rng.uniform(0.0, 2 * math.pi)
    center = np.array([off * math.cos(psi), off * math.sin(psi), 0.0])
    surfaces = (
        SurfaceSpec("bore", Cylinder(np.zeros(3), Z, r)),
        SurfaceSpec("cavity", Sphere(center, cavity)),
    )
    desc = f"washout: bore {r:.3f} m, cavity radius {cavity:.3f} m, {off:.3f} m off the axis"
    reach = cavity + _OVERRUN
    return _env(name, surfaces, "bore | cavity", reach * Z, -reach * Z, desc)


#: Fitting families by name: ``draw(rng, name) -> Environment``.
FITTING_FAMILIES: dict[str, Callable[[np.random.Generator, str], Environment]] = {
    "reducer": _reducer,
    "eccentric_reducer": _eccentric_reducer,
    "elbow45": _elbow(45.0),
    "elbow90": _elbow(90.0),
    "tee": _branch((90.0, 90.0), "tee"),
    "wye": _branch((30.0, 60.0), "wye"),
    "oval_casing": _oval_casing,
    "washout": _washout,
}


def parse_fitting(text: str) -> tuple[str, int | None] | None:
    """``"reducer"`` -> ``("reducer", None)``, ``"elbow90@7"`` -> ``("elbow90", 7)``; ``None``
    if ``text`` names no family (dashes are accepted for underscores)."""
    family, _, seed = str(text).partition("@")
    family = family.replace("-", "_")
    if family not in FITTING_FAMILIES:
        return None
    if not seed:
        return family, None
    if not seed.isdigit():
        raise InvalidInputError(
            f"fitting draw {text!r}: the seed after '@' must be an integer >= 0"
        )
    return family, int(seed)


def fitting(family: str, rng_or_seed: int | np.random.Generator = 0) -> Environment:
    """Draw one environment of a fitting family.

    Parameters
    ----------
    family : str
        A key of :data:`FITTING_FAMILIES` (dashes accepted for underscores).
    rng_or_seed : int or numpy.random.Generator
        The draw's seed (the environment is then named ``family@seed``) or a generator.

    Raises
    ------
    UnknownNameError
        For an unknown family (the message lists them).
    """
    key = str(family).replace("-", "_")
    if key not in FITTING_FAMILIES:
        raise UnknownNameError("fitting family", family, FITTING_FAMILIES)
    if isinstance(rng_or_seed, np.random.Generator):
        rng, name = rng_or_seed, key
    elif isinstance(rng_or_seed, int | np.integer) and not isinstance(rng_or_seed, bool):
        if rng_or_seed < 0:
            raise InvalidInputError(f"fitting seed must be >= 0, got {rng_or_seed}")
        rng, name = np.random.default_rng(int(rng_or_seed)), f"{key}@{int(rng_or_seed)}"
    else:
        raise InvalidInputError(
            f"rng_or_seed must be an int or a numpy Generator, got {type(rng_or_seed).__name__}"
        )
    try:
        return FITTING_FAMILIES[key](rng, name)
    except ConfigError as exc:  # a draw the placement cannot serve is a defect of the family
        raise ConfigError(f"fitting {name}: {exc}") from exc
