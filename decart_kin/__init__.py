"""DecARt leg kinematics: design, URDF, closed-form IK/FK, ankle rods, DecARt-S and the FAST metric.

Conventions (frames, signs, joint names) live in :mod:`decart_kin.conventions`.
The main entry points are importable from here (``from decart_kin import
Design, inverse_kinematics, solve_rods``); they are imported lazily (PEP 562):
``import decart_kin`` is cheap and a command that needs no URDF never loads
yourdfpy and trimesh (~0.65 s).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "conventions": ("ACTUATED_JOINTS", "MIMIC_JOINTS", "SERIAL_ACTUATED_JOINTS", "SOLE_FRAME"),
    "design": ("FIELDS", "Design", "default_design", "dumps", "from_dict", "load", "loads", "to_dict"),
    "errors": ("Cancelled", "DecartError", "InvalidDesign", "InvalidInput", "NotADecartLeg", "UnreachableTarget"),
    "kinematics": ("FKResult", "IKResult", "forward_kinematics", "ik_single", "inverse_kinematics", "joint_dict"),
    "urdf": ("build_robot", "build_urdf", "convert_serial_bytes", "design_from_urdf", "parse_urdf", "to_serial",
             "urdf_bytes", "write_urdf"),
    "models": ("design_urdf_bytes", "pinocchio_model", "serial_pinocchio_model", "serial_urdf", "serial_urdf_bytes"),
    "rods": ("RodLinkage", "RodState", "forward_rods", "rod_jacobian", "solve_rods"),
    "serial": ("serial_fk", "serial_ik", "serial_inverse_kinematics"),
    "fast": ("FastParams", "FastResult", "fast_for_design", "fast_for_urdf"),
    "twin_swing": ("TwinSwing", "twin_swing"),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}
__all__ = sorted(_WHERE)
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    """Import an exported name on first use (PEP 562)."""
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'decart_kin' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The module's names, the lazy exports included."""
    return sorted([*globals(), *__all__])


if TYPE_CHECKING:  # pragma: no cover
    from .conventions import ACTUATED_JOINTS, MIMIC_JOINTS, SERIAL_ACTUATED_JOINTS, SOLE_FRAME  # noqa: F401
    from .design import FIELDS, Design, default_design, dumps, from_dict, load, loads, to_dict  # noqa: F401
    from .errors import Cancelled, DecartError, InvalidDesign, InvalidInput, NotADecartLeg, UnreachableTarget  # noqa: F401
    from .fast import FastParams, FastResult, fast_for_design, fast_for_urdf  # noqa: F401
    from .kinematics import FKResult, IKResult, forward_kinematics, ik_single, inverse_kinematics, joint_dict  # noqa: F401
    from .models import design_urdf_bytes, pinocchio_model, serial_pinocchio_model, serial_urdf, serial_urdf_bytes  # noqa: F401
    from .rods import RodLinkage, RodState, forward_rods, rod_jacobian, solve_rods  # noqa: F401
    from .serial import serial_fk, serial_ik, serial_inverse_kinematics  # noqa: F401
    from .twin_swing import TwinSwing, twin_swing  # noqa: F401
    from .urdf import (  # noqa: F401
        build_robot,
        build_urdf,
        convert_serial_bytes,
        design_from_urdf,
        parse_urdf,
        to_serial,
        urdf_bytes,
        write_urdf,
    )
