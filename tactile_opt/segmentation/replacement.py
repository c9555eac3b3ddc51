r"""Replacing a set of primitives by one larger model: :func:`replace_by_larger`.

A surface the map has no seed for is mapped piecewise: a bend (torus) as a chain of short
cylinders, a reducer's taper (cone) as spheres or cylinder pieces along its axis, an oval bore
(elliptic cylinder) as several cylinders on one bore. Each piece explains its own touches at
the noise level, so the χ² tests of growth and merging never see the larger surface. This pass
looks for it.

For every pair of *adjacent* regions (their supports come within the map's reach of each
other, and their fits' normals at the midpoint of their two nearest supporting points differ
by at most ``replacement_kink``: pieces of one smooth surface) and every *larger* kind ``K`` of
``MapSettings.replacement_kinds`` (a kind with more parameters than either region's, looked
up in the registry), the union of their points is fitted with ``K`` from its automatic
starts. The pair is replaced by that fit when

1. the fit converged and is *consistent* with the noise (χ² test at level ``1 − α``,
   :func:`~tactile_opt.segmentation.seeds.consistent`) after releasing the points beyond the
   gate ``gate·σ`` and refitting (:data:`TRIM_ROUNDS` rounds, at most
   ``replacement_release`` of the union released: short pieces of a taper or a bend absorb
   the touches of the neighbouring pipes near the edges, which the larger model leaves), and
   at most that fraction of *each* piece (the larger model must be the surface of both: a
   near-cylindrical cone through a bore and the seam of the cap tangent to it, releasing the
   rest of the cap, is not), and
2. it wins on the BIC against the two pieces. With nothing released,

   .. math:: χ^2_K + k_K \ln N \;\le\; χ^2_a + χ^2_b + (k_a + k_b) \ln N

   (:func:`~tactile_opt.segmentation.merging.union_wins`); with points released, on the
   ``M`` points kept, each costing the pieces its squared distance to its own piece
   (:func:`kept_wins`): the released points go back to the pool and are grown into the
   surfaces they belong to.

3. the larger kind is not a needless generalisation: when it becomes a simpler kind at a
   boundary of its parameters (:attr:`~tactile_opt.kinds.base.PrimitiveKind.limits`: a cone
   of half-angle 0 is a cylinder) and the simpler kind, fitted to the same kept points, is
   consistent and its extra parameters are not significant
   (:func:`~tactile_opt.fitting.model_choice.extra_parameters_significant`), the pair is
   replaced by the simpler fit. Test 2 says the pair is one surface; this test says which
   kind of surface (a sphere piece and a cylinder piece on one bore became a cone of
   half-angle 0.005 rad, whose χ² drop of 9.9 over the cylinder on the same 26 touches is
   below the bound of 10.8: chance).

The older id is kept; later rounds grow the replacement further (the merge pass joins the next
piece of the chain to it). A pair is tried again only once its union has grown by
``reselect_growth`` (the factor of a region's new model choice), so the fits per pair grow
with the logarithm of its support.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, bic, fit
from tactile_opt.fitting.model_choice import extra_parameters_significant
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.segmentation.merging import apply_merge, union_wins
from tactile_opt.segmentation.seeds import consistent

if TYPE_CHECKING:
    from tactile_opt.segmentation.regions import Region, RegionSet

__all__ = [
    "TRIM_ROUNDS",
    "adjacent_pairs",
    "kept_wins",
    "larger_kinds",
    "replace_by_larger",
    "try_replacement",
]

#: Rounds of releasing the points beyond the gate and refitting a replacement.
TRIM_ROUNDS = 3


def larger_kinds(rs: RegionSet, a: Region, b: Region) -> list[str]:
    """The kinds of ``replacement_kinds`` with more parameters than ``a``'s and ``b``'s."""
    most = max(a.fit.dof, b.fit.dof)
    return [k for k in rs.settings.replacement_kinds if kind_spec(k).dof > most]


def adjacent_pairs(rs: RegionSet) -> list[tuple[int, int]]:
    """Pairs of region ids whose supports come within the map's reach of each other and whose
    fits meet smoothly: at the midpoint of the two nearest supporting points their normals differ
    by at most ``replacement_kink`` (pieces of one smooth surface; a bore and the plate across
    it meet at a right angle and are never fitted together)."""
    reach = rs.reach
    cos_kink = float(np.cos(rs.settings.replacement_kink))
    ids = sorted(rs.regions)
    pairs = []
    for i, ia in enumerate(ids):
        a = rs.regions[ia]
        pa = rs.pts[a.indices]
        for ib in ids[i + 1:]:
            b = rs.regions[ib]
            pb = rs.pts[b.indices]
            gap = np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)
            k = int(np.argmin(gap))
            if gap.flat[k] > reach:
                continue
            ka, kb = divmod(k, pb.shape[0])
            # both normals at one place, where the pieces meet (at each piece's own point,
            # the 4 cm between the two points added up to 12° to the kink of an oval's pieces)
            seam = 0.5 * (pa[ka:ka + 1] + pb[kb:kb + 1])
            na = a.fit.primitive.normal_at(seam)[0]
            nb = b.fit.primitive.normal_at(seam)[0]
            if abs(float(na @ nb)) >= cos_kink:
                pairs.append((ia, ib))
    return pairs


def _trimmed_fit(
    rs: RegionSet, idx: np.ndarray, kind: str
) -> tuple[FitResult, np.ndarray] | None:
    """The fit of ``kind`` to points ``idx``, refitted without the points beyond the gate
    (at most :data:`TRIM_ROUNDS` rounds, keeping at least ``1 − replacement_release`` of
    them), and the indices it keeps; None if a fit fails or too much is released."""
    s = rs.settings
    least = (1.0 - s.replacement_release) * idx.size
    try:
        res, keep = fit(rs.pts[idx], kind, sigma=s.sigma), idx
        for _ in range(TRIM_ROUNDS):
            out = np.abs(res.residuals) > s.gate_width
            if not out.any():
                break
            if keep.size - out.sum() < least:
                return None
            keep = keep[~out]
            res = fit(rs.pts[keep], kind, sigma=s.sigma, initial=res)
    except TactileOptError:
        return None
    if np.any(np.abs(res.residuals) > s.gate_width):
        return None
    return res, keep


def kept_wins(rs: RegionSet, a: Region, b: Region, res: FitResult, keep: np.ndarray) -> bool:
    """BIC of the larger fit against the two pieces *on the points it keeps*: each kept point
    costs its squared distance to its own piece there. A released point is not charged: it
    returns to the pool and is grown into the surface it belongs to (short pieces of a taper
    absorb the neighbouring pipes' touches near the edges, which the larger model releases)."""
    s2 = rs.settings.sigma**2
    m = keep.size
    own = rs.assign[keep]
    apart = 0.0
    for piece in (a, b):
        mine = keep[own == piece.id]
        if mine.size:
            apart += float(np.sum(piece.fit.primitive.distance(rs.pts[mine]) ** 2)) / s2
    union = res.cost / s2 + res.dof * np.log(m)
    return bool(union <= apart + (a.fit.dof + b.fit.dof) * np.log(m))


def try_replacement(
    rs: RegionSet, a: Region, b: Region, kind: str
) -> tuple[FitResult, list[int]] | None:
    """The fit of kind ``kind`` to the union of ``a`` and ``b`` (and the points it keeps) if
    it passes the tests of the module docstring, else None."""
    s = rs.settings
    idx = np.asarray(a.indices + b.indices)
    trimmed = _trimmed_fit(rs, idx, kind)
    if trimmed is None:
        return None
    res, keep = trimmed
    if keep.size - res.dof < 1 or not consistent(res, s.sigma, keep.size - res.dof):
        return None
    kept = set(keep.tolist())
    for piece in (a, b):  # the surface of both pieces, not one piece and the other's seam
        lost = sum(1 for i in piece.indices if i not in kept)
        if lost > s.replacement_release * len(piece.indices):
            return None
    if keep.size == idx.size:
        wins = union_wins(rs, a, b, res, 0)
    else:
        wins = kept_wins(rs, a, b, res, keep)
    if not wins:
        return None
    return _simplest_limit(rs, res, keep), [int(i) for i in keep]


def _simplest_limit(rs: RegionSet, res: FitResult, keep: np.ndarray) -> FitResult:
    """``res``, or the fit of one of its kind's :attr:`limits` to the same points when that
    fit is consistent and ``res``'s extra parameters over it are not significant (test 3 of
    the module docstring)."""
    s = rs.settings
    for lim in kind_spec(res.kind).limits:
        try:
            simple = fit(rs.pts[keep], lim, sigma=s.sigma)  # automatic starts
        except TactileOptError:
            continue
        if (simple.converged and consistent(simple, s.sigma, keep.size - simple.dof)
                and not extra_parameters_significant(res, simple, s.sigma)):
            return simple
    return res


def _size_bucket(rs: RegionSet, n: int) -> int:
    """``⌊log n / log g⌋``, ``g = reselect_growth``: a pair is tried again only once its union
    has grown by that factor (as a region's model choice), which bounds the fits per pair to
    the logarithm of its support."""
    return int(np.floor(np.log(max(n, 1)) / np.log(rs.settings.reselect_growth)))


def replace_by_larger(rs: RegionSet) -> bool:
    """Consolidation pass: replace adjacent pairs of regions by one larger model (module
    docstring), the best (lowest BIC) larger kind for each pair; whether anything changed."""
    changed = False
    replaced = True
    while replaced:
        replaced = False
        for ia, ib in adjacent_pairs(rs):
            a, b = rs.regions[ia], rs.regions[ib]
            key = ("replace", ia, ib, _size_bucket(rs, len(a.indices) + len(b.indices)))
            if key in rs.tried:
                continue
            rs.tried.add(key)
            found = [t for t in (try_replacement(rs, a, b, k) for k in larger_kinds(rs, a, b)) if t]
            if not found:
                continue
            res, kept = min(found, key=lambda t: bic(t[0], rs.settings.sigma))
            rid = apply_merge(rs, a, b, res, kept)
            region = rs.regions[rid]
            region.history[-1] = f"replaced {ia}+{ib} by {res.kind}"
            region.selected_at = len(kept)
            rs.update(rid)
            replaced = changed = True
            break
    return changed
