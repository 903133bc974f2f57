"""DecARt leg kinematics: design, URDF, closed-form IK/FK (and, in submodules, rods, DecARt-S, FAST).

Conventions (frames, signs, joint names) live in :mod:`decart_kin.conventions`.
"""

from .conventions import ACTUATED_JOINTS, MIMIC_JOINTS, SOLE_FRAME
from .design import FIELDS, Design, default_design, dumps, load, loads
from .errors import Cancelled, DecartError, InvalidDesign, InvalidInput, NotADecartLeg, UnreachableTarget
from .kinematics import FKResult, IKResult, forward_kinematics, ik_single, inverse_kinematics, joint_dict
from .urdf_build import build_robot, build_urdf, design_from_urdf, urdf_bytes, write_urdf

__all__ = [
    "ACTUATED_JOINTS",
    "MIMIC_JOINTS",
    "SOLE_FRAME",
    "FIELDS",
    "Design",
    "default_design",
    "dumps",
    "load",
    "loads",
    "Cancelled",
    "DecartError",
    "InvalidDesign",
    "InvalidInput",
    "NotADecartLeg",
    "UnreachableTarget",
    "FKResult",
    "IKResult",
    "forward_kinematics",
    "ik_single",
    "inverse_kinematics",
    "joint_dict",
    "build_robot",
    "build_urdf",
    "design_from_urdf",
    "urdf_bytes",
    "write_urdf",
]
__version__ = "0.1.0"
