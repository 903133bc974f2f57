"""DecARt leg kinematics: design, URDF, closed-form IK/FK, ankle rods, DecARt-S and the FAST metric.

Conventions (frames, signs, joint names) live in :mod:`decart_kin.conventions`.
The names below are imported lazily (PEP 562): ``import decart_kin`` is cheap and
a command that needs no URDF never loads yourdfpy and trimesh (~0.65 s).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "conventions": ("ACTUATED_JOINTS", "MIMIC_JOINTS", "SOLE_FRAME"),
    "design": ("FIELDS", "Design", "default_design", "dumps", "load", "loads"),
    "errors": ("Cancelled", "DecartError", "InvalidDesign", "InvalidInput", "NotADecartLeg", "UnreachableTarget"),
    "kinematics": ("FKResult", "IKResult", "forward_kinematics", "ik_single", "inverse_kinematics", "joint_dict"),
    "urdf_build": ("build_robot", "build_urdf", "design_from_urdf", "urdf_bytes", "write_urdf"),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}
__all__ = sorted(_WHERE)
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'decart_kin' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])


if TYPE_CHECKING:  # pragma: no cover
    from .conventions import ACTUATED_JOINTS, MIMIC_JOINTS, SOLE_FRAME  # noqa: F401
    from .design import FIELDS, Design, default_design, dumps, load, loads  # noqa: F401
    from .errors import (  # noqa: F401
        Cancelled,
        DecartError,
        InvalidDesign,
        InvalidInput,
        NotADecartLeg,
        UnreachableTarget,
    )
    from .kinematics import (  # noqa: F401
        FKResult,
        IKResult,
        forward_kinematics,
        ik_single,
        inverse_kinematics,
        joint_dict,
    )
    from .urdf_build import build_robot, build_urdf, design_from_urdf, urdf_bytes, write_urdf  # noqa: F401
