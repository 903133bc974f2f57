"""DecARt leg kinematics: design, URDF, closed-form IK/FK, ankle rods, DecARt-S and the FAST metric.

Each package or module is the one import path of its names (``docs/architecture.md`` has the map):
:mod:`decart_kin.design` (the design), :mod:`decart_kin.kinematics` (closed-form IK/FK),
:mod:`decart_kin.rods` (the ankle rods), :mod:`decart_kin.urdf` (URDF files),
:mod:`decart_kin.models` (every model of a design), :mod:`decart_kin.serial` (DecARt-S),
:mod:`decart_kin.mjcf` (MuJoCo), :mod:`decart_kin.fast` (the FAST metric),
:mod:`decart_kin.study` (design studies); conventions (frames, signs, joint names) in
:mod:`decart_kin.conventions`, errors in :mod:`decart_kin.errors`. ``import decart_kin`` itself
imports nothing, so a command that needs no URDF never loads yourdfpy and trimesh.
"""

from __future__ import annotations

__version__ = "0.1.0"
