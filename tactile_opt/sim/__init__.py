"""The MuJoCo arm: kinematics, MJCF generation, impedance control, encoder-only contact
detection and the :class:`MujocoProber`.

The prober is split by concern: :mod:`~tactile_opt.sim.planning` (joint-space plans),
:mod:`~tactile_opt.sim.yaw_schedule` (the set point's clock and the yaw spring),
:mod:`~tactile_opt.sim.closed_loop` (the control tick of :mod:`~tactile_opt.sim.impedance`),
:mod:`~tactile_opt.sim.detection` (the encoder-only detector's state),
:mod:`~tactile_opt.sim.tiles` (the wall-tile pool) and :mod:`~tactile_opt.sim.motion_log`
(the trace and the ground truth, for evaluation only).

Only this subpackage uses MuJoCo, and only once a model is built (:class:`MujocoProber`
imports ``mujoco`` in its constructor), so ``import tactile_opt.sim`` stays light.
"""

from tactile_opt.sim.arm import GRAVITY, ArmKinematics
from tactile_opt.sim.contact import ContactDetector, EncoderModel
from tactile_opt.sim.controller import (
    ArcPath,
    ImpedanceGains,
    LinePath,
    SpeedProfile,
    impedance_force,
)
from tactile_opt.sim.medium import MEDIA, Medium, medium_from_name
from tactile_opt.sim.mjcf import ModelOptions, arm_mjcf, parked_positions
from tactile_opt.sim.prober import ContactEvaluation, MujocoProber
from tactile_opt.sim.walls import TileSet, corridor_tiles, quaternion_from_matrix

__all__ = [
    "GRAVITY",
    "MEDIA",
    "ArcPath",
    "ArmKinematics",
    "ContactDetector",
    "ContactEvaluation",
    "EncoderModel",
    "ImpedanceGains",
    "LinePath",
    "Medium",
    "ModelOptions",
    "MujocoProber",
    "SpeedProfile",
    "TileSet",
    "arm_mjcf",
    "corridor_tiles",
    "impedance_force",
    "medium_from_name",
    "parked_positions",
    "quaternion_from_matrix",
]
