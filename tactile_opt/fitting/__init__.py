"""Geometric least-squares fitting of primitives to sparse touch points (CasADi backend).

CasADi is imported lazily, the first time a fit runs.
"""

from tactile_opt.fitting.crb import CramerRaoBound, crb
from tactile_opt.fitting.model_choice import DEFAULT_KINDS, ModelChoice, RankedFit, bic, fit_best
from tactile_opt.fitting.nls import fit
from tactile_opt.fitting.result import FitResult

__all__ = [
    "DEFAULT_KINDS",
    "CramerRaoBound",
    "FitResult",
    "ModelChoice",
    "RankedFit",
    "bic",
    "crb",
    "fit",
    "fit_best",
]
