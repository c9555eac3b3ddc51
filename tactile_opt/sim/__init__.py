"""The MuJoCo arm: kinematics, MJCF generation, impedance control, encoder-only contact
detection and the :class:`MujocoProber`.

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
