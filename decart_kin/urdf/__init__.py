"""URDF files of the DecARt leg: built from a design, parsed safely, converted to DecARt-S.

This module is the package's public face; the parts are private modules: the design ->
yourdfpy objects -> XML builder (``_build``), bounded parsing and
validation of untrusted URDF files (``_safe``), the DecARt -> DecARt-S conversion, a URDF -> URDF
transform (``_serial``), and the inertia merging it uses (``_inertia``). The cached models of a
design (both legs, Pinocchio, files on disk) are :mod:`decart_kin.models`.
"""

from __future__ import annotations

from ._build import build_robot, build_urdf, design_from_urdf, urdf_bytes, write_urdf
from ._inertia import merge_inertials
from ._safe import MAX_URDF_BYTES, parse_urdf, read_limited, urdf_model_problems, validate_urdf_model
from ._serial import convert_serial_bytes, decart_reach, knee_range_for_reach, to_serial

__all__ = [
    "MAX_URDF_BYTES",
    "build_robot",
    "build_urdf",
    "convert_serial_bytes",
    "decart_reach",
    "design_from_urdf",
    "knee_range_for_reach",
    "merge_inertials",
    "parse_urdf",
    "read_limited",
    "to_serial",
    "urdf_bytes",
    "urdf_model_problems",
    "validate_urdf_model",
    "write_urdf",
]
