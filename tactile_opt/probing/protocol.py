"""The probe protocol: what a strategy may ask of a prober (geometric or the MuJoCo arm)."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray
from tactile_opt.probing.touch import ProbeResult
from tactile_opt.probing.workspace import Workspace

__all__ = ["Prober"]


@runtime_checkable
class Prober(Protocol):
    """A probe that moves the tip until it touches the wall.

    Implementations: :class:`~tactile_opt.probing.probe.GeometricProbe` (exact geometry, the fast
    default for sweeps) and the MuJoCo arm. Strategies see only this interface.
    """

    @property
    def position(self) -> FloatArray:
        """Current tip position, shape (3,) [m]."""
        ...

    @property
    def workspace(self) -> Workspace:
        """The reachable set of the tip."""
        ...

    def move_line(self, direction: ArrayLike, *, max_travel: float | None = None) -> ProbeResult:
        """Move straight along ``direction`` until contact, the workspace boundary or
        ``max_travel`` [m]."""
        ...

    def move_arc(
        self, center: ArrayLike, axis: ArrayLike, *, max_angle: float = ...
    ) -> ProbeResult:
        """Rotate the tip about the line (``center``, ``axis``) until contact, the workspace
        boundary or ``max_angle`` [rad]."""
        ...
