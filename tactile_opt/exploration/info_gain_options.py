"""The 25 options of the ``info-gain`` strategy (:class:`~tactile_opt.exploration.InfoGainSearch`),
each declared once with its default, its range and its meaning."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from tactile_opt.exploration.information import CRITERIA
from tactile_opt.exploration.options import (
    ANGLE,
    COUNT,
    FLAG,
    NONNEGATIVE,
    POSITIVE,
    Choice,
    StrategyOptions,
    option,
)
from tactile_opt.runs.defaults import Range

__all__ = ["TRIMS", "InfoGainOptions"]

#: Which trims of the predicted walls the completeness test uses (see ``complete_trims``).
TRIMS = ("none", "unions", "misses", "all")


@dataclass(frozen=True)
class InfoGainOptions(StrategyOptions):
    """Options of ``info-gain``.

    ``complete_trims`` (default ``"unions"``): with the misses too, every missed prediction
    leaves the map predicting no wall there, which the completeness test then asks the tip to
    verify as free space — 0 of 20 junction runs stopped within 400 touches (``"all"``)
    against 5 of 5 (``"unions"``, seeds 0–4).

    ``arc_lead`` (default 0.3 rad, 17°): on 160 fresh seeds per environment (300–339 …
    600–639, never used for tuning) it shortened the path by 4 % (junction) and 5 % (generic)
    and took 2 % fewer touches in both; 0.5 and more cost junction touches (the straight move
    to a start lower on the circle clips the concave bore), see
    ``benchmarks/results/info_gain.md``.
    """

    strategy: ClassVar[str] = "info-gain"

    criterion: str = option(
        "D",
        Choice(CRITERIA),
        "optimality criterion of the information: D (log det of the primitive's covariance), "
        "A (its trace) or C (the variance of its judged dimension farthest from the tolerance)",
    )
    weight: float = option(
        1.0, NONNEGATIVE, "exploration value of a fully novel, unexplained direction [nat]"
    )
    touch_cost: float = option(0.1, POSITIVE, "path length one touch is worth [m]")
    coverage: float = option(
        0.25,
        POSITIVE,
        "distance from the touches beyond which a predicted contact is novel, and within "
        "which the completeness test counts it as covered [m]",
    )
    sphere_coverage: float = option(
        1.0,
        POSITIVE,
        "the completeness test's coverage on a sphere, relative to its radius (capped at "
        "coverage; 1: a touch covers the 60 degree arc about it)",
    )
    bore_coverage: float = option(
        0.0,
        NONNEGATIVE,
        "the completeness test's coverage on any other curved wall (cylinder, torus, "
        "elliptic cylinder), relative to its smallest radius, capped at coverage (0: no "
        "cap). An opening narrower than the coverage can be passed over: 0.5 finds a "
        "reducing tee's branch (at least half the run's radius) but costs touches as the "
        "inverse square",
    )
    max_unknown: float = option(
        0.5, POSITIVE, "travel cap of a line along which the map predicts no contact [m]"
    )
    n_directions: int = option(96, Range(6, None, integer=True), "sampled line directions per step")
    spacing: float = option(0.05, POSITIVE, "USD lattice spacing [m]")
    max_usd_points: int = option(
        40,
        COUNT,
        "lattice vertices after which a lattice is abandoned, and supporting points after "
        "which an unidentified primitive whose fit fails its chi-square test is given up",
    )
    allowed_half_angle: float = option(
        1.3962634015954636,
        ANGLE,
        "lines keep within this angle of the free-side normal of the wall just touched [rad]",
    )
    min_travel: float = option(0.02, NONNEGATIVE, "lines need this much room in the workspace [m]")
    min_separation: float = option(
        0.02,
        NONNEGATIVE,
        "a predicted contact nearer than this to a touch carries no information gain [m]",
    )
    novelty_power: float = option(3.0, POSITIVE, "exponent p of the novelty")
    free_coverage: float = option(
        0.05,
        POSITIVE,
        "distance from the travelled path within which free space counts as verified [m]",
    )
    touch_sides: bool = option(
        True,
        FLAG,
        "take the completeness rays' free sides from the touches' approach directions "
        "(else from the visited positions)",
    )
    verify_free: bool = option(
        True,
        FLAG,
        "value a line the map predicts no contact for by the free space it verifies (else by "
        "its room)",
    )
    coverage_mode: bool = option(
        False,
        FLAG,
        "once every mapped wall is identified or given up, go straight to the nearest place "
        "the completeness test flags",
    )
    verify_by_motion: bool = option(
        False,
        FLAG,
        "the completeness test also counts a predicted contact as covered where the tip's "
        "path has passed within free_coverage of it without touching (the wall is where the "
        "map says); coverage_mode then moves the tip to half free_coverage short of a "
        "flagged contact instead of touching it",
    )
    miss_radius: float = option(
        0.05,
        NONNEGATIVE,
        "a primitive missed by a line aimed at it is no longer predicted within this radius "
        "of the contact it predicted [m] (0: never)",
    )
    union_margin: float = option(
        0.005,
        NONNEGATIVE,
        "two primitives whose touches reach more than this into each other's rock side are "
        "joined by a union [m] (0: never)",
    )
    arc_lead: float = option(
        0.3,
        Range(0.0, 0.5 * math.pi, hi_open=True),
        "swing angle of every USD arc replaced by the straight move to its start [rad]",
    )
    lattice_on_unknown: bool = option(
        True,
        FLAG,
        "a lattice growing where the map knows no wall takes no vertex on a wall it knows",
    )
    complete_trims: str = option(
        "unions", Choice(TRIMS), "which trims of the predicted walls the completeness test uses"
    )
    sweep_pitch: float = option(
        0.0,
        NONNEGATIVE,
        "with a prober that can slide: pitch of the helix the tip slides along a bore's wall, "
        "relative to its radius; the completeness test asks every predicted contact on a bore "
        "to lie within half of it from a slid path (0: no slides; truth-free default 1)",
    )
