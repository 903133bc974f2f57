"""MuJoCo (MJCF) model of the DecARt leg with its closed chains, built with ``mujoco.MjSpec``."""

from ._build import build_spec, compile_model, design_from_mjcf, mjcf_bytes, motor_joints
from ._linkage import FOUR_BAR_LOOP, GEAR_EQUALITY, GEAR_RATIO, LOOPS

__all__ = [
    "FOUR_BAR_LOOP",
    "GEAR_EQUALITY",
    "GEAR_RATIO",
    "LOOPS",
    "build_spec",
    "compile_model",
    "design_from_mjcf",
    "mjcf_bytes",
    "motor_joints",
]
