"""The one place where :mod:`tactile_opt.control` configures JAX.

Gradients of the rollout are taken in float64 (float32 gradients of a few hundred steps differ
from finite differences in the 6th digit). x64 is switched on by :func:`enable_x64`, called at
the start of every public function of this subpackage, never at import time of
:mod:`tactile_opt`.
"""

from __future__ import annotations

__all__ = ["enable_x64"]


def enable_x64() -> None:
    """Switch JAX to float64 (idempotent)."""
    import jax

    if not jax.config.read("jax_enable_x64"):
        jax.config.update("jax_enable_x64", True)
