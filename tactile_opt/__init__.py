"""tactile_opt: tactile robotic mapping of unknown surfaces.

An optimisation-centric research toolkit reproducing and extending Mazzini, Kettler & Dubowsky,
"Tactile robotic mapping of unknown surfaces: an application to oil well exploration" (IEEE
ROSE 2009). Heavy dependencies (casadi, cvxpy, jax, mujoco, matplotlib) are imported lazily by
the subpackages that need them, so ``import tactile_opt`` stays fast.
"""

from tactile_opt.errors import (
    ConfigError,
    ConvergenceError,
    DegenerateError,
    EnvironmentFileError,
    InvalidInputError,
    NoContactError,
    OutsideFreeSpaceError,
    OutsideWorkspaceError,
    TactileOptError,
    TooFewPointsError,
    UnknownNameError,
)

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "ConvergenceError",
    "DegenerateError",
    "EnvironmentFileError",
    "InvalidInputError",
    "NoContactError",
    "OutsideFreeSpaceError",
    "OutsideWorkspaceError",
    "TactileOptError",
    "TooFewPointsError",
    "UnknownNameError",
    "__version__",
]
