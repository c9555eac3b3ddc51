"""Probing: the arm's workspace, the probe protocol, the geometric probe, touches and timing."""

from tactile_opt.probing.motion import MotionTimeModel
from tactile_opt.probing.probe import GeometricProbe
from tactile_opt.probing.protocol import Prober
from tactile_opt.probing.touch import ProbeResult, ProbeStatus, Touch
from tactile_opt.probing.workspace import LINK_LENGTHS, Workspace

__all__ = [
    "LINK_LENGTHS",
    "GeometricProbe",
    "MotionTimeModel",
    "ProbeResult",
    "ProbeStatus",
    "Prober",
    "Touch",
    "Workspace",
]
