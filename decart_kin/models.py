"""The one way from a design to its models: both legs' URDF objects, Pinocchio models, files and scene copies.

Every model of a design is made here from one pair of yourdfpy objects, cached per design:
:func:`design_urdf` (DecARt: :func:`decart_kin.urdf.build_robot`'s objects with the numbers its
written file has, :mod:`decart_kin.xml_numbers`) and :func:`serial_urdf` (DecARt-S,
:func:`decart_kin.urdf.to_serial` of those objects, never a re-parse of a user's bytes).

- Pinocchio (:func:`pinocchio_model`, :func:`serial_pinocchio_model`): from the objects' XML written
  without comments (Pinocchio reads neither the design nor the ankle-limits comment, and the
  latter's rod grid is not worth computing for it).
- MuJoCo (:mod:`decart_kin.mjcf`): DecARt from :func:`decart_kin.urdf.build_robot` plus its closed
  chains, DecARt-S from :func:`serial_urdf`'s objects.
- The scene (:func:`scene_robot`): a fresh, mutable copy of either leg's objects.
- Files a user receives (:func:`design_urdf_bytes`, :func:`serial_urdf_bytes`, the ``*_path``
  files, :func:`decart_kin.mjcf.mjcf_bytes`): the only ones that carry the design comment
  (:mod:`decart_kin.design`) and, for DecARt, the ankle-limits comment.
"""

from __future__ import annotations

import copy
import functools
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import yourdfpy
from numpy.typing import ArrayLike

from .conventions import ACTUATED_JOINTS, SERIAL_ACTUATED_JOINTS, SOLE_FRAME
from .design import Design
from .errors import DecartError
from .paths import REPO_SERIAL_URDF, REPO_URDF
from .urdf import build_robot, parse_urdf, to_serial, urdf_bytes

__all__ = [
    "design_urdf",
    "design_urdf_bytes",
    "design_urdf_path",
    "pinocchio_model",
    "pinocchio_sole_pose",
    "scene_robot",
    "serial_pinocchio_model",
    "serial_urdf",
    "serial_urdf_bytes",
    "serial_urdf_path",
    "urdf_file",
]


# -- DecARt -------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def design_urdf(design: Design) -> yourdfpy.URDF:
    """The DecARt leg of ``design`` as a ``yourdfpy.URDF`` (no scene graph), cached; do not modify it.

    Its numbers are exactly those of the written file (:mod:`decart_kin.xml_numbers`: 12 decimal
    places), so every model made from it (DecARt-S, Pinocchio, MJCF) is the model of the file a user
    receives, and ``decart export --serial`` equals ``decart convert-serial`` of ``decart export``.
    """
    data = urdf_bytes(build_robot(design))  # no design comment: not a file anybody receives
    return parse_urdf(data, source=f"design {design.name}")


@functools.lru_cache(maxsize=32)
def design_urdf_bytes(design: Design) -> bytes:
    """The URDF bytes of ``design`` (with its design comment), cached."""
    return urdf_bytes(build_robot(design), design)


def urdf_file(data: bytes, committed: Path, stem: str) -> Path:
    """A file on disk holding ``data``: ``committed`` when it matches, else ``<stem>.urdf`` in the cache.

    The cache is ``$XDG_CACHE_HOME/decart`` or the temp dir; the file is written atomically.
    """
    if committed.is_file() and committed.read_bytes() == data:
        return committed
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path(tempfile.gettempdir())) / "decart"
    base.mkdir(parents=True, exist_ok=True)
    path = base / f"{stem}.urdf"
    if not path.is_file() or path.read_bytes() != data:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(data)
        tmp.replace(path)
    return path


def design_urdf_path(design: Design) -> Path:
    """A URDF file on disk whose content is the URDF of ``design``.

    The committed ``urdf/decart.urdf`` when it matches, else a file in the user
    cache named by the design digest (:func:`urdf_file`).
    """
    return urdf_file(design_urdf_bytes(design), REPO_URDF, f"decart_{design.digest()}")


def _pinocchio_model(urdf: yourdfpy.URDF, joints: tuple[str, ...], mimic: bool) -> Any:
    """A Pinocchio model of URDF objects whose q is ``joints`` in that order (nq = 6), else DecartError.

    Built from the objects' XML without comments: the same elements as the file a user receives.
    """
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf_bytes(urdf).decode(), mimic=mimic)
    names = tuple(model.names[1:])
    if [model.joints[names.index(j) + 1].idx_q for j in joints] != list(range(6)):  # pragma: no cover
        raise DecartError(f"unexpected Pinocchio joint order {names}")  # guards the convention
    return model


@functools.lru_cache(maxsize=32)
def pinocchio_model(design: Design) -> Any:
    """The Pinocchio model (mimic joints resolved, nq = 6) of ``design``'s URDF, cached."""
    return _pinocchio_model(design_urdf(design), ACTUATED_JOINTS, mimic=True)


def pinocchio_sole_pose(design: Design, q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(position [m] (3,), rotation (3, 3)) of the sole frame by Pinocchio FK at one joint vector q (6,) [rad]."""
    import pinocchio as pin

    model = pinocchio_model(design)
    data = model.createData()
    fid = model.getFrameId(SOLE_FRAME)
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    M = data.oMf[fid]
    return np.array(M.translation), np.array(M.rotation)


# -- DecARt-S -------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def serial_urdf(design: Design) -> yourdfpy.URDF:
    """The DecARt-S twin of ``design`` (:func:`~decart_kin.urdf.to_serial` of its URDF), cached.

    Shared between callers: do not modify it.
    """
    return to_serial(design_urdf(design))


@functools.lru_cache(maxsize=32)
def serial_urdf_bytes(design: Design) -> bytes:
    """The DecARt-S URDF of ``design`` (with its design comment), cached; as ``decart convert-serial`` writes it."""
    return urdf_bytes(serial_urdf(design), design)


def serial_urdf_path(design: Design) -> Path:
    """A file whose content is :func:`serial_urdf_bytes` of ``design``.

    The committed ``urdf/decart_s.urdf`` when it matches, else a file in the user
    cache named by the design digest (:func:`urdf_file`).
    """
    return urdf_file(serial_urdf_bytes(design), REPO_SERIAL_URDF, f"decart_s_{design.digest()}")


@functools.lru_cache(maxsize=32)
def serial_pinocchio_model(design: Design) -> Any:
    """The Pinocchio model of ``design``'s DecARt-S (nq = 6, q order :data:`SERIAL_ACTUATED_JOINTS`), cached."""
    return _pinocchio_model(serial_urdf(design), SERIAL_ACTUATED_JOINTS, mimic=False)


# -- the scene ----------------------------------------------------------------------


def scene_robot(design: Design, serial: bool = False) -> yourdfpy.Robot:
    """A fresh copy (the caller may change it) of the URDF objects of ``design``'s DecARt, or DecARt-S leg."""
    return copy.deepcopy((serial_urdf(design) if serial else design_urdf(design)).robot)
