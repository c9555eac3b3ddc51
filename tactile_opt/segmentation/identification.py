r"""Identification status of a map, two ways.

*Truth-free* (what a robot in a well can use): a primitive is identified when it has at least
``min_support`` supporting points, its fit converged and every named dimension ``x`` is known
to ``tolerance``: the confidence half-width :math:`z\,σ_x \le \mathrm{tol}\cdot|x|`.
A plane has no dimension: it is identified when the confidence cone of its normal — the largest
angle in the confidence ellipse of the normal's 2-D error, :math:`r\sqrt{λ_{\max}(Σ_n)}` — is
within ``tolerance`` **radians** (1 % → 0.57°); ``min_support`` guarantees the spread.

The intervals are *simultaneous* at ``level`` (default 95 %) over the ``m`` checks of the map
(one per named dimension, one per plane normal; :func:`family_size`): each check is made at
the Šidák level :math:`\mathrm{level}^{1/m}`, so :math:`z = Φ^{-1}(1 - a/2)` and
:math:`r = \sqrt{χ^2_{2}{}^{-1}(1 - a)} = \sqrt{-2\ln a}` with
:math:`a = 1 - \mathrm{level}^{1/m}` (:func:`confidence_quantiles`). A map stops when its
*last* check crosses, so every check of a map must hold at once for the stop to be right: with
one-at-a-time 95 % intervals the plate of the generic shape alone false-stopped two runs in
twenty (benchmarks/results/info_gain.md). For one check (``m = 1``) this is the usual
:math:`z = 1.96`.

The map is identified when it has covered what it has
seen: there is at least one primitive, *every* primitive is supported and identified (a wall
found with too few touches is not known yet), and at most ``MAX_UNEXPLAINED`` of the touches
(a fraction, at least one touch) are unexplained (a group of unexplained touches is a wall not
mapped yet).
This rule only judges the walls the map has; it cannot see a wall that was never touched. The
loop's ``stop="confidence"`` therefore also asks the strategy whether anything is left to
explore (:meth:`~tactile_opt.exploration.strategy.Strategy.complete`; for ``info-gain``: no
known wall left untouched and no free space claimed by the map that the tip has not travelled,
see :mod:`tactile_opt.exploration.info_gain`).

*Oracle* (the paper's stopping rule, for evaluation): every ground-truth wall must be matched by
a mapped primitive of the same kind whose supporting points lie on that wall (median
``|d_true| <= 3σ``) and whose axis (cylinder, cone, torus) is within ``MAX_AXIS_ANGLE`` of the
true one; the match must have every dimension within ``tolerance`` relative error (a plane: its
normal within ``tolerance`` radians).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from tactile_opt._validation import FloatArray, as_positive
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry import Primitive
from tactile_opt.geometry.frames import axis_angle
from tactile_opt.kinds.registry import kind_of
from tactile_opt.segmentation.mapped import MappedPrimitive

__all__ = [
    "CONFIDENCE",
    "MAX_AXIS_ANGLE",
    "MAX_UNEXPLAINED",
    "MapLike",
    "OracleStatus",
    "PrimitiveIdentification",
    "TruthFreeStatus",
    "confidence_quantiles",
    "family_size",
    "oracle_status",
    "primitive_identification",
    "truth_free_status",
]

#: Default simultaneous confidence of the truth-free rule.
CONFIDENCE = 0.95
#: Largest axis angle [rad] between a mapped primitive and the wall it is matched to (2°; the
#: junction's axes diverge by 5°).
MAX_AXIS_ANGLE = np.deg2rad(2.0)
#: Matched points must lie within this many σ of the true wall (median).
MATCH_GATE = 3.0
#: Largest fraction of unexplained touches of an identified map (truth-free rule).
MAX_UNEXPLAINED = 0.03


class MapLike(Protocol):
    """What the status functions read: a :class:`MapState` or a :class:`Segmentation`."""

    @property
    def sigma(self) -> float: ...

    @property
    def points(self) -> FloatArray: ...

    @property
    def primitives(self) -> tuple[MappedPrimitive, ...]: ...

    @property
    def min_support(self) -> int: ...

    @property
    def assignment(self) -> np.ndarray: ...


@dataclass(frozen=True)
class PrimitiveIdentification:
    """Truth-free status of one primitive.

    Attributes
    ----------
    id : int
    kind : str
    supported : bool
        At least ``min_support`` points.
    identified : bool
    half_widths : dict of str to float
        Simultaneous confidence half-width of each dimension [m, rad] (``"normal"`` for a
        plane [rad]).
    relative : dict of str to float
        Half-width over the dimension (for a plane, the half-width in radians).
    """

    id: int
    kind: str
    supported: bool
    identified: bool
    half_widths: dict[str, float]
    relative: dict[str, float]


@dataclass(frozen=True)
class TruthFreeStatus:
    """Truth-free status of a map: ``identified`` and the detail by primitive id."""

    identified: bool
    per_primitive: dict[int, PrimitiveIdentification]


@dataclass(frozen=True)
class OracleStatus:
    """Oracle status of a map.

    Attributes
    ----------
    identified : bool
        Every ground-truth wall is matched and within tolerance.
    per_label : dict
        ``label -> (matched primitive id or None, {dimension: relative error})`` (a plane's
        entry is ``{"normal": angle error [rad]}``).
    """

    identified: bool
    per_label: dict[str, tuple[int | None, dict[str, float]]]


def family_size(primitives: Sequence[MappedPrimitive]) -> int:
    """Number of checks of the truth-free rule over ``primitives``: one per named dimension,
    one per plane normal (at least 1)."""
    m = sum(1 if p.kind == "plane" else len(p.primitive.dimensions()) for p in primitives)
    return max(1, m)


@functools.lru_cache(maxsize=64)
def confidence_quantiles(level: float = CONFIDENCE, family: int = 1) -> tuple[float, float]:
    """Quantiles of ``family`` simultaneous checks at confidence ``level`` (Šidák).

    Returns
    -------
    z : float
        Two-sided normal quantile of one dimension.
    r : float
        Radius of the 2-D χ² region of a plane normal's error.
    """
    if not (0.0 < level < 1.0):
        raise InvalidInputError(f"level must be in (0, 1), got {level!r}")
    if int(family) != family or family < 1:
        raise InvalidInputError(f"family must be an integer >= 1, got {family!r}")
    from scipy.stats import norm

    a = -math.expm1(math.log(level) / int(family))  # 1 - level**(1/m), accurately
    return float(norm.isf(a / 2.0)), math.sqrt(-2.0 * math.log(a))


def primitive_identification(
    mp: MappedPrimitive,
    tolerance: float,
    min_support: int,
    family: int = 1,
    level: float = CONFIDENCE,
) -> PrimitiveIdentification:
    """Truth-free status of one mapped primitive (see the module docstring), its intervals
    simultaneous at ``level`` with the other ``family − 1`` checks of its map."""
    tol = as_positive(tolerance, "tolerance")
    z, r = confidence_quantiles(level, family)
    supported = mp.n_points >= min_support
    converged = bool(mp.fit.converged)
    half: dict[str, float] = {}
    rel: dict[str, float] = {}
    if mp.kind == "plane":
        cov = mp.covariance[3:6, 3:6]
        top = float(np.linalg.eigvalsh(cov)[-1]) if np.all(np.isfinite(cov)) else np.inf
        half["normal"] = r * math.sqrt(top) if np.isfinite(top) and top >= 0 else np.inf
        rel["normal"] = half["normal"]
    else:
        dims = mp.primitive.dimensions()
        for name, value in dims.items():
            half[name] = z * mp.std.get(name, np.inf)
            rel[name] = half[name] / abs(value) if value else np.inf
    ok = supported and converged and all(np.isfinite(r) and r <= tol for r in rel.values())
    return PrimitiveIdentification(mp.id, mp.kind, supported, bool(ok), half, rel)


def truth_free_status(
    m: MapLike, tolerance: float | None = None, level: float = CONFIDENCE
) -> TruthFreeStatus:
    """Truth-free status of a map (default tolerance: the map's own, else 1 %), its intervals
    simultaneous at ``level`` over every check of the map (:func:`family_size`)."""
    tol = getattr(m, "tolerance", 0.01) if tolerance is None else tolerance
    family = family_size(m.primitives)
    per = {
        mp.id: primitive_identification(mp, tol, m.min_support, family, level)
        for mp in m.primitives
    }
    assignment = np.asarray(m.assignment)
    unexplained = int(np.count_nonzero(assignment < 0))
    covered = unexplained <= max(1, int(MAX_UNEXPLAINED * assignment.size))
    ok = bool(per) and covered and all(s.identified for s in per.values())
    return TruthFreeStatus(ok, per)


def _errors(fitted: Primitive, truth: Primitive) -> dict[str, float]:
    return kind_of(truth).dimension_errors(fitted, truth)


def _axis(p: Primitive) -> FloatArray | None:
    return kind_of(p).axis(p)


def _on_wall(
    mp: MappedPrimitive, truth: Primitive, wall: Primitive, pts: FloatArray, sigma: float
) -> bool:
    """Whether ``mp`` is of ``wall``'s kind (the truth or a stand-in), its points lie on the
    true wall ``truth`` and its axis agrees with ``wall``'s."""
    if mp.kind != wall.kind:
        return False
    d = np.abs(truth.signed_distance(pts[mp.indices]))
    if float(np.median(d)) > MATCH_GATE * sigma:
        return False
    ta, fa = _axis(wall), _axis(mp.primitive)
    return not (ta is not None and fa is not None and axis_angle(ta, fa) > MAX_AXIS_ANGLE)


def oracle_status(
    m: MapLike, ground_truth: Mapping[str, Primitive], tolerance: float = 0.01
) -> OracleStatus:
    """Oracle status of a map against the environment's ground truth (``env.ground_truth``).

    Each wall is matched to the best-supported mapped primitive that lies on it, of its kind
    or of the kind of one of its stand-ins
    (:meth:`~tactile_opt.kinds.base.PrimitiveKind.stand_ins`: an elliptic bore is also
    matched by the cylinder of its mean radius); a primitive matches at most one wall. The
    errors are those of the matched primitive against the truth or the stand-in it matched.
    """
    tol = as_positive(tolerance, "tolerance")
    if not ground_truth:
        raise InvalidInputError("oracle_status needs at least one ground-truth wall")
    pts = m.points
    taken: set[int] = set()
    per: dict[str, tuple[int | None, dict[str, float]]] = {}
    for label, truth in ground_truth.items():
        walls = (truth, *kind_of(truth).stand_ins(truth))
        best: tuple[MappedPrimitive, Primitive] | None = None
        for mp in m.primitives:
            if mp.id in taken:
                continue
            wall = next((w for w in walls if _on_wall(mp, truth, w, pts, m.sigma)), None)
            if wall is not None and (best is None or mp.n_points > best[0].n_points):
                best = (mp, wall)
        if best is None:
            per[label] = (None, {})
        else:
            taken.add(best[0].id)
            per[label] = (best[0].id, _errors(best[0].primitive, best[1]))
    ok = all(i is not None and all(e <= tol for e in err.values()) for i, err in per.values())
    return OracleStatus(bool(ok), per)
