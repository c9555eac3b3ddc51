"""The defaults of a run and the valid range of every setting, in one place.

:class:`~tactile_opt.runs.RunSpec`, :func:`~tactile_opt.exploration.explore`,
:class:`~tactile_opt.studies.StudyConfig` and the ``tactile-opt`` command line all take their
defaults and ranges from here (pure Python: no numpy, so every layer may import it).

>>> TOLERANCE_RANGE.check(0.02, "tolerance")
0.02
>>> str(TOLERANCE_RANGE)
'a number in (0, 1)'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from tactile_opt._ranges import Range
from tactile_opt.errors import InvalidInputError

__all__ = [
    "CORRELATION_LENGTH",
    "CORRELATION_LENGTH_RANGE",
    "COUNT_RANGE",
    "ECCENTRICITY_RANGE",
    "ELLIPTIC_WALL",
    "ENVIRONMENT",
    "IRREGULARITY_RANGE",
    "LENGTH_RANGE",
    "MAX_MOTIONS",
    "MAX_PATH",
    "MAX_TOUCHES",
    "MIN_SIGMA",
    "NOISE",
    "NOISE_RANGE",
    "PROBER",
    "SEED",
    "SEED_RANGE",
    "STOP",
    "STRATEGY",
    "TOLERANCE",
    "TOLERANCE_RANGE",
    "Choice",
    "Flag",
    "Range",
    "Valid",
]

#: Built-in environment of a run.
ENVIRONMENT = "junction"
#: Strategy of a run (see :data:`~tactile_opt.exploration.STRATEGIES`).
STRATEGY = "best-cone"
#: What touches the walls (see :data:`~tactile_opt.runs.PROBERS`).
PROBER = "geometric"
#: Stop rule (see :data:`~tactile_opt.exploration.STOP_RULES`).
STOP = "oracle"
#: Seed of a run.
SEED = 0
#: Touch noise, standard deviation [m] (the paper's 1 mm).
NOISE = 0.001
#: Relative identification tolerance (the paper's 1 %).
TOLERANCE = 0.01
#: Touches after which a run that has not converged ends.
MAX_TOUCHES = 250
#: Path length after which a run that has not converged ends [m].
MAX_PATH = 60.0
#: Paths (motions) after which a run that has not converged ends.
MAX_MOTIONS = 2000
#: Correlation length of irregular walls [m].
CORRELATION_LENGTH = 0.05
#: The wall an eccentricity makes elliptic: ``main_bore`` if present, else the first cylinder.
ELLIPTIC_WALL = "auto"
#: Floor of the noise level the map assumes [m] (a map told σ = 0 would gate out every touch).
MIN_SIGMA = 1e-4


@dataclass(frozen=True)
class Choice:
    """One of a fixed set of strings (no other type is converted to one)."""

    values: tuple[str, ...]

    def __str__(self) -> str:
        return f"one of {', '.join(self.values)}"

    def __contains__(self, value: object) -> bool:
        return isinstance(value, str) and value in self.values

    def check(self, value: Any, name: str, error: type[Exception] = InvalidInputError) -> str:
        """``value`` if it is one of the choices (else ``error`` naming ``name``)."""
        if value not in self:
            raise error(f"{name} must be {self}, got {value!r}")
        return value


@dataclass(frozen=True)
class Flag:
    """``True`` or ``False`` (never 0, 1 or a string)."""

    def __str__(self) -> str:
        return "true or false"

    def check(self, value: Any, name: str, error: type[Exception] = InvalidInputError) -> bool:
        """``value`` if it is a bool (else ``error`` naming ``name``)."""
        if not isinstance(value, bool):
            raise error(f"{name} must be {self}, got {value!r}")
        return value


#: Valid values of an option: a range of numbers, a choice of strings, or a flag.
Valid = Range | Choice | Flag

#: Touch noise σ [m]: above 5 cm is a units mistake (millimetres given as metres).
NOISE_RANGE = Range(0.0, 0.05)
#: Relative tolerance: strictly between 0 and 1.
TOLERANCE_RANGE = Range(0.0, 1.0, lo_open=True, hi_open=True)
#: Wall irregularity as a fraction of the radius.
IRREGULARITY_RANGE = Range(0.0, 0.5, hi_open=True)
#: Eccentricity of an elliptic bore (0 = circular).
ECCENTRICITY_RANGE = Range(0.0, 1.0, hi_open=True)
#: Counts: touches, motions, trials, workers.
COUNT_RANGE = Range(1, None, integer=True)
#: Seeds of ``numpy.random.SeedSequence``.
SEED_RANGE = Range(0, None, integer=True)
#: Lengths that must be positive [m] (path limits, correlation lengths).
LENGTH_RANGE = Range(0.0, None, lo_open=True)
#: Correlation length of irregular walls [m].
CORRELATION_LENGTH_RANGE = LENGTH_RANGE
