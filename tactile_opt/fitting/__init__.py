"""Geometric least-squares fitting of primitives to sparse touch points (CasADi backend).

CasADi is imported lazily, the first time a fit runs.
"""

from tactile_opt.fitting.nls import fit
from tactile_opt.fitting.result import FitResult

__all__ = ["FitResult", "fit"]
