"""Values produced by probing: a touch and the result of one probe motion (numpy only)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from tactile_opt._validation import FloatArray, as_points, as_vector3, frozen

__all__ = ["ProbeResult", "ProbeStatus", "Touch"]

#: How a probe motion ended: on a contact, at the workspace boundary, at its travel limit; a
#: slide along a wall (:meth:`~tactile_opt.probing.GeometricProbe.move_slide`) also ends at
#: the end of its path (``"slid"``) or where the wall gave way under the tip (``"departed"``).
ProbeStatus = Literal["contact", "workspace", "max_travel", "slid", "departed"]


@dataclass(frozen=True, eq=False)
class Touch:
    """One contact of the probe with the wall.

    ``point`` is what the robot knows (the measured tip centre); the other fields are the
    simulator's ground truth, kept for evaluation only: a strategy or a map must not read them.

    Parameters
    ----------
    point : (3,) array_like
        Measured tip-centre position at contact, noise included [m].
    true_point : (3,) array_like
        Noise-free tip-centre position [m].
    approach : (3,) array_like
        Unit direction of travel at contact.
    label : str or None
        Label of the wall primitive touched (ground truth).
    normal : (3,) array_like
        True wall normal at the contact, pointing into the wall (ground truth).
    tip_radius : float
        Radius of the ball tip [m] (0 for a point probe): the wall lies ``tip_radius`` beyond
        ``point`` along the normal.
    """

    point: FloatArray  # (3,) [m]
    true_point: FloatArray  # (3,) [m]
    approach: FloatArray  # (3,) unit
    label: str | None
    normal: FloatArray  # (3,) unit, into the wall
    tip_radius: float = 0.0  # [m]

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", as_vector3(self.point, "Touch point"))
        object.__setattr__(self, "true_point", as_vector3(self.true_point, "Touch true_point"))
        object.__setattr__(self, "approach", as_vector3(self.approach, "Touch approach"))
        object.__setattr__(self, "normal", as_vector3(self.normal, "Touch normal"))
        object.__setattr__(self, "tip_radius", float(self.tip_radius))

    @property
    def true_wall_point(self) -> FloatArray:
        """The true point of the wall touched: the tip centre moved by the radius along the
        normal [m] (ground truth)."""
        return self.true_point + self.tip_radius * self.normal


@dataclass(frozen=True, eq=False)
class ProbeResult:
    """The outcome of one probe motion.

    Parameters
    ----------
    status : {"contact", "workspace", "max_travel", "slid", "departed"}
        Why the motion ended.
    touch : Touch or None
        The contact, when ``status == "contact"``.
    path : (K, 3) ndarray
        Polyline of the tip centre from the start to the end, retraction included [m].
    length : float
        Distance travelled by the tip, retraction included [m].
    end : (3,) ndarray
        Tip position when the motion is over (after retraction from a contact) [m].
    held : (M, 3) ndarray, optional
        A slide's tip centres while it was held on the wall, as measured (noise included,
        one reading per commanded point) [m]; empty for every other motion. They show where
        the wall was verified, and whether it is where the map puts it.
    departure : (3,) ndarray or None
        Where a slide lost the wall (``status == "departed"``): the commanded tip position
        at which no wall pushed back [m].
    """

    status: ProbeStatus
    touch: Touch | None
    path: FloatArray  # (K, 3) [m]
    length: float  # [m]
    end: FloatArray  # (3,) [m]
    held: FloatArray | None = None  # (M, 3) [m]
    departure: FloatArray | None = None  # (3,) [m]

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", frozen(np.array(as_points(self.path, "path"))))
        object.__setattr__(self, "end", as_vector3(self.end, "ProbeResult end"))
        object.__setattr__(self, "length", float(self.length))
        held = np.empty((0, 3)) if self.held is None else np.asarray(self.held, dtype=float)
        object.__setattr__(self, "held", frozen(np.array(held.reshape(-1, 3))))
        if self.departure is not None:
            object.__setattr__(self, "departure", as_vector3(self.departure, "departure"))

    @property
    def contact(self) -> bool:
        """Whether the motion ended on a contact."""
        return self.touch is not None
