"""Strategies that alternate USD on one surface with jumps elsewhere (numpy only).

The paper's Best Cone search (Sec. II-B) and its semi-random baseline share one skeleton:

1. start in a random direction until the first touch;
2. probe that surface by USD until its primitive is identified;
3. jump: move along a new direction until the next touch;
4. if that touch is on a known, identified primitive, jump again (3); otherwise start USD
   there (2).

They differ only in the jump direction (:meth:`PhasedStrategy.jump_direction`). USD alone is
the same loop where the lattice grows until it is exhausted and jumps only then.

"Identified" follows the run's rule (:attr:`View.identified`): with the paper's oracle stop,
a primitive is identified when it matches a ground-truth wall within the tolerance (how the
paper's simulations decide "identified to a desired accuracy"); with the confidence stop, when
every dimension's confidence interval (simultaneous 95 % over the map's dimensions) is within
the tolerance (what a robot in a well can apply).
"""

from __future__ import annotations

import abc
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.motions import Line, Motion
from tactile_opt.exploration.options import COUNT, POSITIVE, StrategyOptions, option
from tactile_opt.exploration.strategy import Outcome, Strategy, View, free_side_normal
from tactile_opt.exploration.usd import UsdLattice

__all__ = ["DEFAULT_SPACING", "DEFAULT_USD_POINTS", "PhasedOptions", "PhasedStrategy"]

#: USD lattice spacing [m]. Measured (10 seeds, junction, Best Cone, 1 mm noise): 0.06 m took
#: 126 touches (9/10 identified), 0.08 m 76 touches (10/10), 0.10 m 78 touches (10/10): wider
#: patches pin down a bore's radius sooner, until the lattice no longer fits the surface.
DEFAULT_SPACING = 0.08
#: Most USD vertices on one surface before jumping anyway (20: 76 touches in the junction,
#: 40: 106; a primitive not identified by then is usually helped more by a jump elsewhere).
DEFAULT_USD_POINTS = 20


@dataclass(frozen=True)
class PhasedOptions(StrategyOptions):
    """Options of the USD-then-jump strategies (``semi-random``; extended by ``best-cone``)."""

    strategy: ClassVar[str] = "semi-random"

    spacing: float = option(DEFAULT_SPACING, POSITIVE, "USD lattice spacing [m]")
    max_usd_points: int = option(
        DEFAULT_USD_POINTS,
        COUNT,
        "give up USD on a surface after this many lattice vertices (its primitive may be "
        "identified later by other touches)",
    )


class PhasedStrategy(Strategy):
    """USD on the current surface, then jumps (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        The strategy's random stream.
    **options
        See :class:`PhasedOptions` (``spacing`` [m], ``max_usd_points``).
    """

    Options: ClassVar[type[StrategyOptions]] = PhasedOptions
    #: Whether to jump when the current primitive is identified (False: USD alone, which
    #: jumps only when the lattice is exhausted).
    jump_after_usd: ClassVar[bool] = True
    spacing: float
    max_usd_points: int

    def __init__(self, *, rng: np.random.Generator, **options: Any) -> None:
        super().__init__(rng=rng, **options)
        self.lattice: UsdLattice | None = None
        self.lattices: list[UsdLattice] = []
        self.phase = "start"  # "start" | "usd" | "jump"
        self._last_free: FloatArray | None = None
        self._last_touch: FloatArray | None = None
        self._idle = 0  # consecutive paths that neither moved nor touched
        self._last_path_kind = "line"

    @abc.abstractmethod
    def jump_direction(self, view: View) -> FloatArray:
        """Unit direction of the next jump."""

    # -- the state machine -------------------------------------------------------------------
    def next_path(self, view: View) -> Sequence[Motion]:
        if self.phase == "usd" and self.lattice is not None:
            if self._usd_done(view):
                self.phase = "jump"
            else:
                path = self.lattice.next_path(view.workspace)
                if path is not None:
                    self._last_path_kind = "usd"
                    return path
                self.phase = "jump"
        self._last_path_kind = "line"
        if self.phase == "start":
            return [Line(self.random_direction(view=view))]
        if self._idle:
            # the last path went nowhere (e.g. the arm could not follow it): the same choice
            # would fail again, so try a random reachable direction instead, first away from
            # the wall, then from the whole sphere: at joint limits the free side can be the
            # blocked one (an arm near its yaw, pitch and elbow limits could plan 104 of 300
            # random directions towards the wall, 3 away from it; 127 paths went nowhere)
            away = self.away_from_wall() if self._idle == 1 else None
            return [Line(self.random_direction(away, view=view))]
        return [Line(self.jump_direction(view))]

    def _usd_done(self, view: View) -> bool:
        lat = self.lattice
        assert lat is not None
        if lat.exhausted or lat.n_vertices >= self.max_usd_points:
            return True
        if not self.jump_after_usd:
            return False
        pid = current_primitive(view, lat)
        return pid is not None and view.identified(pid)

    def observe(self, outcome: Outcome, view: View) -> None:
        hit = outcome.touch_result
        upd = outcome.update
        self._idle = self._idle + 1 if hit is None and outcome.length < 1e-6 else 0
        if hit is not None:
            self._last_free = -np.asarray(hit.touch.approach)
            self._last_touch = np.asarray(hit.touch.point)
        if self._last_path_kind == "usd" and self.lattice is not None:
            via_arc = hit is not None and len(outcome.results) == 2
            point = None if hit is None else hit.touch.point
            self.lattice.observe(point, via_arc, None if upd is None else upd.index)
            return
        if hit is None:
            return  # a jump that touched nothing: jump again from where the tip stopped
        assert upd is not None
        known = upd.known and upd.primitive_id is not None and view.identified(upd.primitive_id)
        if self.phase == "start" or not known or not self.jump_after_usd:
            if self.phase == "jump" and not self.jump_after_usd and self._near_lattice(hit):
                return
            self._start_lattice(hit.touch.point, -np.asarray(hit.touch.approach), upd.index)

    def _near_lattice(self, hit: Any) -> bool:
        p = np.asarray(hit.touch.point)
        for lat in self.lattices:
            if np.min(np.linalg.norm(np.asarray(lat.points) - p, axis=1)) < self.spacing:
                return True
        return False

    def _start_lattice(self, point: FloatArray, free: FloatArray, index: int | None) -> None:
        self.lattice = UsdLattice(self.spacing, point, free, self.rng)
        self.lattice.set_seed_index(index)
        self.lattices.append(self.lattice)
        self.phase = "usd"

    def away_from_wall(self) -> FloatArray | None:
        """Direction towards the free space at the last touch (the reverse approach)."""
        return self._last_free

    def wall_normal(self, view: View) -> FloatArray | None:
        """Free-side unit normal of the wall at the last touch: the normal of the map's
        primitive explaining it, oriented towards the tip; else the reverse approach."""
        return free_side_normal(view, self._last_touch, self._last_free)


def current_primitive(view: View, lattice: UsdLattice) -> int | None:
    """The map primitive most of the lattice's vertices belong to (None if none yet)."""
    assignment = view.map.assignment
    ids = [
        int(assignment[i])
        for i in lattice.map_index
        if i is not None and i < len(assignment) and assignment[i] >= 0
    ]
    if not ids:
        return None
    return Counter(ids).most_common(1)[0][0]
