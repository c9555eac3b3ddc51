"""The settings of the fit-and-grow map: :class:`MapSettings` (a frozen, validated value).

The first nine fields are the user's settings of :class:`~tactile_opt.segmentation.MapState`
(noise, kinds, gate, seed size, ...). The others are the map's named constants, with the
values every result of the toolkit is computed with; they are fields so that a sensitivity
study can vary them (``dataclasses.replace``), never module globals patched at run time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tactile_opt._validation import as_positive
from tactile_opt.errors import InvalidInputError
from tactile_opt.fitting import DEFAULT_KINDS, registered_kinds
from tactile_opt.fitting.parameterisations import kind_spec

__all__ = ["MapSettings"]


@dataclass(frozen=True)
class MapSettings:
    """Settings and constants of one map (see the field comments; σ is ``sigma``).

    Raises
    ------
    InvalidInputError
        A non-finite or non-positive ``sigma``, ``tolerance``, ``gate`` or ``reach``, no
        kinds, ``seed_size < 4``, ``min_support < 1`` or a negative ``duplicate_distance``.
    UnknownNameError
        An unknown kind.
    """

    sigma: float  # touch noise standard deviation [m]
    kinds: tuple[str, ...] = DEFAULT_KINDS  # primitive kinds the map may use
    tolerance: float = 0.01  # default relative tolerance of MapState.is_identified
    gate: float = 3.0  # a point is explained within gate·σ of a surface
    seed_size: int = 8  # nearby unexplained points that form a seed
    reach: float | None = None  # proximity radius [m]; None: adaptive (min_reach, reach_factor)
    min_support: int = 10  # supporting points before the truth-free rule considers a primitive
    duplicate_distance: float = 1e-6  # points closer than this to a stored one are merged [m]
    seed: int = 0  # seed of the map's Generator (sample-consensus draws)

    # -- proximity and gating ------------------------------------------------------------------
    min_reach: float = 0.1  # smallest adaptive reach [m]
    reach_factor: float = 3.0  # adaptive reach: this many median nearest-neighbour spacings
    prediction_cap: float = 1.0  # largest prediction std added to the gate [σ]
    extrapolation_std: float = 1.5  # beyond reach: explained where the prediction std <= this [σ]
    # -- seeds and growth ----------------------------------------------------------------------
    seed_reach: float = 3.0  # seed points lie within this many reaches of the seed point
    seed_extra: int = 2  # a seed starts from seed_size + seed_extra nearest points, trimmed
    reselect_growth: float = 1.5  # support growth that triggers a new model choice
    release_factor: float = 1.5  # members beyond this many gates of their refit are released
    update_rounds: int = 8  # refit / release / absorb rounds of one update
    dissolve_margin: int = 1  # a region with <= dof + this points after a move is dissolved
    # -- merging -------------------------------------------------------------------------------
    merge_release: float = 0.1  # a merge may release at most this fraction of the union
    merge_overlap: float = 0.5  # a pair is a merge candidate when one explains this share of
    #                             the other's points ...
    merge_size_z: float = 3.0  # ... or, same kind, every dimension within this many
    #                            √(std_a² + std_b²) + σ
    # -- trial joins (far points) --------------------------------------------------------------
    trial_support: int = 12  # regions of at least this many points may claim one far point
    trial_std: float = 5.0  # ... where their prediction std is at most this [σ]
    trial_chi2: float = 2.0  # ... and the refit has χ²/dof at most this
    trial_unambiguous: bool = True  # no trial join within the trial band of two surfaces
    group_support: int | None = 8  # regions of at least this many may claim 2+ far points
    group_std: float = 10.0  # ... where their prediction std is at most this [σ]
    # -- consolidation -------------------------------------------------------------------------
    consolidate_every: int = 5  # the incremental map consolidates every this many touches
    consolidation_rounds: int = 4  # at most this many rounds of the passes per consolidation
    reassign_margin: float = 0.5  # a point moves when another surface is nearer by this [σ]
    consensus_growth: float = 1.25  # retry consensus seeds when the unexplained grew this much
    consensus_short: int = 2  # a consensus seed needs seed_size − this unexplained points
    consensus_others: int = 1  # ... and takes at most this many from other primitives
    consensus_majority: float = 0.5  # unestablished map: a consensus seed explains this share
    consensus_release: float = 0.25  # a consensus seed's fit may release this share
    small_region: int = 2  # regions under this many seed sizes are small (re-chosen, ...)
    rechoose_share: float = 0.75  # a re-chosen kind explains this share of the region
    # -- spheres and cylinders -----------------------------------------------------------------
    tangent_slack: float = 0.1  # relative radius / axis-offset slack of a tangency
    duplicate_angle: float = float(np.deg2rad(10.0))  # axes within this are one cylinder [rad]
    small_cylinder: int = 12  # cylinders under this many points must own seed_size − 2 points
    split_support: int = 2  # cylinders of this many seed sizes are tested for a sphere end
    split_short: int = 2  # a split-off sphere needs seed_size − this points
    # -- re-segmentation -----------------------------------------------------------------------
    resegment_growth: float = 2.0  # re-segment at small_region·seed_size points and each ×this
    resegment_evidence: float = 10.0  # the batch wins by this much description length [χ²]
    # -- replacement by a larger model ---------------------------------------------------------
    replacement_kinds: tuple[str, ...] = field(default_factory=registered_kinds)  # kinds the
    #                        replacement pass may fit to the union of two adjacent regions
    replacement_kink: float = float(np.deg2rad(30.0))  # ... that meet at most this kink [rad]

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "sigma", as_positive(self.sigma, "MapState sigma"))
        kinds = tuple(self.kinds)
        if not kinds:
            raise InvalidInputError("MapState kinds must name at least one primitive kind")
        for k in kinds:
            kind_spec(k)
        set_(self, "kinds", kinds)
        for k in self.replacement_kinds:
            kind_spec(k)
        set_(self, "replacement_kinds", tuple(self.replacement_kinds))
        set_(self, "tolerance", as_positive(self.tolerance, "MapState tolerance"))
        set_(self, "gate", as_positive(self.gate, "MapState gate"))
        if int(self.seed_size) != self.seed_size or self.seed_size < 4:
            raise InvalidInputError(
                f"MapState seed_size must be an integer >= 4, got {self.seed_size}"
            )
        set_(self, "seed_size", int(self.seed_size))
        if self.reach is not None:
            set_(self, "reach", as_positive(self.reach, "MapState reach"))
        if int(self.min_support) != self.min_support or self.min_support < 1:
            raise InvalidInputError(
                f"MapState min_support must be a positive integer, got {self.min_support}"
            )
        set_(self, "min_support", int(self.min_support))
        dd = float(self.duplicate_distance)
        if not np.isfinite(dd) or dd < 0:
            raise InvalidInputError(
                f"MapState duplicate_distance must be finite and >= 0, got "
                f"{self.duplicate_distance}"
            )
        set_(self, "duplicate_distance", dd)
        set_(self, "seed", int(self.seed))

    @property
    def gate_width(self) -> float:
        """Noise gate ``gate·σ`` [m]."""
        return self.gate * self.sigma

    @property
    def widest_gate(self) -> float:
        """The widest gate of ``add``, ``gate·σ·√(1 + prediction_cap²)`` [m]."""
        return self.gate * self.sigma * float(np.hypot(1.0, self.prediction_cap))
