"""The strategy interface: what a strategy sees and what it must answer (numpy only).

A strategy is told the outcome of every path it asked for (:meth:`Strategy.observe`) and asked
for the next one (:meth:`Strategy.next_path`). It sees the map (measured touches, fitted
primitives, their identification status), the tip position and the workspace — never the
environment's ground truth.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.motions import Motion
from tactile_opt.exploration.options import NoOptions, StrategyOptions
from tactile_opt.probing.touch import ProbeResult
from tactile_opt.probing.workspace import Workspace

if TYPE_CHECKING:
    from tactile_opt.segmentation import MapState, MapUpdate

__all__ = ["Outcome", "Strategy", "View", "free_side_normal"]


@dataclass(frozen=True, eq=False)
class View:
    """What a strategy may look at when choosing the next path.

    Parameters
    ----------
    map : MapState
        The incremental map (touch points, primitives, identification).
    position : (3,) ndarray
        Current tip position [m].
    workspace : Workspace
        The arm's reachable set.
    tolerance : float
        Relative tolerance of identification (0.01 = 1 %).
    identified : callable
        ``identified(primitive_id) -> bool``: whether a mapped primitive counts as identified
        under the run's rule (the per-primitive oracle when the run stops by the oracle, as in
        the paper's simulations; the map's simultaneous 95 % confidence otherwise).
    slides : bool
        Whether the prober can slide the tip along a wall
        (:class:`~tactile_opt.exploration.motions.Slide`).
    """

    map: MapState
    position: FloatArray
    workspace: Workspace
    tolerance: float
    identified: Callable[[int], bool]
    slides: bool = False


@dataclass(frozen=True, eq=False)
class Outcome:
    """The result of executing one path.

    Parameters
    ----------
    results : list of ProbeResult
        One per motion executed (the last may hold the touch).
    update : MapUpdate or None
        The map's answer to the touch, if there was one.
    """

    results: Sequence[ProbeResult]
    update: MapUpdate | None

    @property
    def touch_result(self) -> ProbeResult | None:
        """The motion that touched, if any."""
        last = self.results[-1] if self.results else None
        return last if last is not None and last.touch is not None else None

    @property
    def length(self) -> float:
        """Path length of all the motions [m]."""
        return float(sum(r.length for r in self.results))


class Strategy(abc.ABC):
    """Base class of exploration strategies.

    Parameters
    ----------
    rng : numpy.random.Generator
        The strategy's own random stream.
    **options
        The strategy's options (see its :attr:`Options` dataclass); each is also an attribute
        of the same name.

    Raises
    ------
    OptionError
        For an unknown option or a bad value (the message names the option and its range).
    """

    #: Registry name.
    name: ClassVar[str]
    #: The options dataclass: declares every option once, with its default and range.
    Options: ClassVar[type[StrategyOptions]] = NoOptions
    #: Option defaults of a run stopped by the truth-free rule (``stop="confidence"``): what
    #: the strategy needs to verify its own completeness cheaply; options given explicitly
    #: win (see :func:`~tactile_opt.exploration.registry.make_strategy`).
    truth_free_options: ClassVar[Mapping[str, Any]] = MappingProxyType({})

    def __init__(self, *, rng: np.random.Generator, **options: Any) -> None:
        if not isinstance(rng, np.random.Generator):
            from tactile_opt.errors import InvalidInputError

            raise InvalidInputError(
                f"rng must be a numpy.random.Generator, got {type(rng).__name__}"
            )
        self.rng = rng
        self.options = self.Options.from_mapping(options)
        vars(self).update(self.options.to_dict())

    @abc.abstractmethod
    def next_path(self, view: View) -> Sequence[Motion]:
        """The next path to execute (a non-empty sequence of motions)."""

    def observe(self, outcome: Outcome, view: View) -> None:  # noqa: B027 - optional hook
        """Learn from the outcome of the last path (default: nothing)."""

    def complete(self, view: View) -> bool:
        """Whether the strategy has nothing left to explore, by its own (truth-free) judgement.

        The loop's ``stop="confidence"`` rule stops when the map's simultaneous 95 % confidence
        identifies every supported primitive *and* this returns True (default: always True, so
        the rule is the map's confidence alone).
        """
        return True

    def describe(self) -> dict[str, Any]:
        """The strategy's name and every option (from :attr:`Options`), for run records."""
        return {"name": self.name, **self.options.to_dict()}

    # -- helpers shared by strategies ------------------------------------------------------
    def random_direction(
        self,
        away_from: FloatArray | None = None,
        *,
        view: View | None = None,
        min_travel: float = 0.02,
        attempts: int = 20,
    ) -> FloatArray:
        """A uniform random unit direction; with ``away_from``, from the hemisphere around it.

        With ``view``, directions that leave the workspace within ``min_travel`` [m] are
        redrawn (up to ``attempts`` times; the last draw is returned regardless).
        """
        for _ in range(max(1, attempts)):
            d = self.rng.normal(size=3)
            d /= np.linalg.norm(d)
            if away_from is not None and float(d @ away_from) < 0.0:
                d = -d
            if view is None:
                return d
            reach = view.workspace.exit_distance(view.position[None, :], d[None, :])[0]
            if reach >= min_travel:
                return d
        return d


def free_side_normal(
    view: View, touch: FloatArray | None, fallback: FloatArray | None
) -> FloatArray | None:
    """Unit normal of the wall at a past ``touch``, on its free side.

    The normal of the map's primitive explaining the touch, oriented by ``fallback`` (the
    reverse approach direction of the touch: the side the tip came from); without a
    ``fallback``, towards the tip's current position. ``fallback`` itself when no primitive
    explains the touch.

    Right after a touch the tip sits on the wall: the *measured* touch point lies within the
    sensing noise of it, on either side, so the tip's position cannot orient the normal there.
    Oriented by it, a jump's cap pointed into the wall after about one touch in twenty of a
    reducer run, and the jump touched the same spot again (development draw 8503: 5 of its
    101 touches were such 1–3 mm jumps).
    """
    if touch is None:
        return None
    prim = view.map.explains(touch)
    if prim is not None:
        n = np.asarray(prim.primitive.normal_at(touch[None, :])[0])
        side = view.position - touch if fallback is None else np.asarray(fallback, dtype=float)
        if np.all(np.isfinite(n)) and float(n @ side) != 0.0:
            return n if float(n @ side) > 0 else -n
    return fallback
