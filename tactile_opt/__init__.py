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

#: Public names served lazily from their subpackages (so heavy imports wait until used).
_LAZY = {
    "best_cone": "tactile_opt.exploration",
    "explore": "tactile_opt.exploration",
    "fit": "tactile_opt.fitting",
    "fit_best": "tactile_opt.fitting",
    "crb": "tactile_opt.fitting",
    "map_touches": "tactile_opt.maps",
}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'tactile_opt' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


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
    "best_cone",
    "crb",
    "explore",
    "fit",
    "fit_best",
    "map_touches",
]
