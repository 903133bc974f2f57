"""DecARt-S, the serial twin of the DecARt leg (DECART.md §5): its closed-form kinematics and IK.

This module is the package's public face; the parts are private modules: forward kinematics,
batch IK and the geometry read off the DecARt-S URDF (``_kinematics``), and the scalar one-target
solver the interactive pose uses (``_ik_scalar``). The DecARt -> DecARt-S URDF conversion is
:func:`decart_kin.urdf.to_serial`; the DecARt-S models of a design (URDF, Pinocchio) are in
:mod:`decart_kin.models`; its joint names in :mod:`decart_kin.conventions`.
"""

from __future__ import annotations

from ._kinematics import (
    SerialGeometry,
    serial_fk,
    serial_geometry,
    serial_ik,
    serial_ik_one,
    serial_ik_reachable,
    serial_inverse_kinematics,
    serial_joint_dict,
)

__all__ = [
    "SerialGeometry",
    "serial_fk",
    "serial_geometry",
    "serial_ik",
    "serial_ik_one",
    "serial_ik_reachable",
    "serial_inverse_kinematics",
    "serial_joint_dict",
]
