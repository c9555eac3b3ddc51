"""The motion-time model: how long probing takes (pure Python).

Touch time, not compute, decides how long a well stays out of service. The paper's hardware
(Table I) moved at 8.1 m / 311 s = 2.60 cm/s (USD), 4.5 m / 180 s = 2.50 cm/s (Best Cone) and
8.9 m / 382 s = 2.33 cm/s (semi-random). A non-negative least-squares fit of
``time = length / speed + touches × dwell`` to the three rows gives no dwell at all and
2.45 cm/s, so the default is the USD row's speed, 2.6 cm/s, with no per-touch dwell; both are
parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

from tactile_opt._validation import as_positive
from tactile_opt.errors import InvalidInputError

__all__ = ["MotionTimeModel"]


@dataclass(frozen=True)
class MotionTimeModel:
    """``time = path_length / speed + touches × dwell``.

    Parameters
    ----------
    speed : float
        Mean tip speed along the path [m/s] (default 0.026, the paper's hardware).
    dwell : float
        Extra time per touch (contact detection, settling) [s].
    """

    speed: float = 0.026  # [m/s]
    dwell: float = 0.0  # [s]

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", as_positive(self.speed, "speed"))
        dwell = float(self.dwell)
        if not dwell >= 0.0 or dwell == float("inf"):
            raise InvalidInputError(f"dwell must be finite and >= 0, got {dwell}")
        object.__setattr__(self, "dwell", dwell)

    def time(self, path_length: float, touches: int) -> float:
        """Motion time [s] of a run with ``path_length`` [m] and ``touches`` contacts."""
        if path_length < 0 or touches < 0:
            raise InvalidInputError("path_length and touches must be >= 0")
        return float(path_length) / self.speed + int(touches) * self.dwell
