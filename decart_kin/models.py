"""Generated URDFs and Pinocchio models of a design, built once per design and cached by its digest."""

from __future__ import annotations

import functools
import os
import tempfile
from pathlib import Path

import numpy as np

from .conventions import ACTUATED_JOINTS
from .design import DEFAULT_DESIGN_PATH, Design
from .urdf_build import build_robot, urdf_bytes

#: The committed URDF of the default design (present in a source checkout).
REPO_URDF = DEFAULT_DESIGN_PATH.parents[2] / "urdf" / "decart.urdf"


@functools.lru_cache(maxsize=32)
def _urdf_bytes_cached(design: Design) -> bytes:
    return urdf_bytes(build_robot(design), design)


def design_urdf_bytes(design: Design) -> bytes:
    """The URDF bytes of ``design`` (with its design comment), cached."""
    return _urdf_bytes_cached(design)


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


@functools.lru_cache(maxsize=32)
def pinocchio_model(design: Design):
    """The Pinocchio model (mimic joints resolved, nq = 6) of ``design``'s URDF, cached."""
    import pinocchio as pin

    model = pin.buildModelFromXML(design_urdf_bytes(design).decode(), mimic=True)
    names = tuple(model.names[1:])
    idx = [names.index(j) for j in ACTUATED_JOINTS]
    if [model.joints[i + 1].idx_q for i in idx] != list(range(6)):  # pragma: no cover - guards the convention
        raise RuntimeError(f"unexpected Pinocchio joint order {names}")
    return model


def pinocchio_sole_pose(design: Design, q) -> tuple[np.ndarray, np.ndarray]:
    """(position [m] (3,), rotation (3, 3)) of the sole frame by Pinocchio FK at one joint vector q (6,) [rad]."""
    import pinocchio as pin

    from .conventions import SOLE_FRAME

    model = pinocchio_model(design)
    data = model.createData()
    fid = model.getFrameId(SOLE_FRAME)
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    M = data.oMf[fid]
    return np.array(M.translation), np.array(M.rotation)
