"""``LegSpec``: a fixed-base leg for FAST (model, foot frame, hip-pitch and knee joints), and its loaders."""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInput, InvalidModelFile
from ._leg_spec import LegSpec, frame_id, guess_knee, pinocchio_module

if TYPE_CHECKING:
    from ..design import Design

__all__ = [
    "joint_axis_world",
    "leg_for_design",
    "leg_from_urdf",
    "load_model",
    "reduce_to_leg",
]


def reduce_to_leg(model, leg_joints: Sequence[str]):
    """The sub-model with only ``leg_joints`` free, every other joint locked at its neutral value (zero).

    Raises InvalidInput listing the model's joints when a name is missing.
    """
    pin = pinocchio_module()
    names = list(model.names[1:])
    missing = [j for j in leg_joints if j not in names]
    if missing:
        raise InvalidInput(f"leg joint(s) {', '.join(map(repr, missing))} not in the model; joints: {', '.join(names)}")
    if len(set(leg_joints)) != len(leg_joints):
        raise InvalidInput(f"leg joints repeat a name: {', '.join(leg_joints)}")
    keep = set(leg_joints)
    lock = [j for j in range(1, model.njoints) if model.names[j] not in keep and model.joints[j].nv > 0
            and "Mimic" not in model.joints[j].shortname()]
    if not lock:
        return model
    _rename_duplicate_frames(model)
    return pin.buildReducedModel(model, lock, pin.neutral(model))


def _rename_duplicate_frames(model) -> None:
    """Give non-BODY frames that share a name with another frame a unique name (``name#type``).

    ``buildReducedModel`` refuses models where e.g. a fixed joint and a link are both called
    ``Waist`` (Booster T1). BODY frames keep their names, so foot frames still resolve.
    """
    pin = pinocchio_module()
    seen: dict[str, int] = {}
    for f in model.frames:
        seen[f.name] = seen.get(f.name, 0) + 1
    for i in range(len(model.frames)):
        f = model.frames[i]
        if seen[f.name] > 1 and f.type != pin.BODY:
            f.name = f"{f.name}#{str(f.type).rsplit('.', 1)[-1].lower()}"
            model.frames[i] = f


def load_model(path: str | Path):
    """A fixed-base Pinocchio model of a URDF file (mimic joints kept), read with the checks of model_file."""
    from .model_file import check_inertias, check_urdf_inertials, read_model_file

    pin = pinocchio_module()
    p, data, kind = read_model_file(path)
    if kind != "urdf":
        raise InvalidModelFile(f"{p.name!r} is an MJCF file; load it with leg_from_urdf (loops kept)")
    check_urdf_inertials(data, p.name)
    try:
        model = pin.buildModelFromXML(data.decode("utf-8"), mimic=True)
    except (RuntimeError, ValueError, UnicodeDecodeError) as exc:
        raise InvalidModelFile(f"cannot load {p.name!r} with Pinocchio: {str(exc)[:300]}") from None
    check_inertias(model, p.name)
    return model


@functools.lru_cache(maxsize=16)
def _urdf_leg_cached(path: str, mtime_ns: int, foot_frame: str, hip_pitch_joint: str,
                     leg_joints: tuple[str, ...], knee_joint: str | None, springs: str) -> LegSpec:
    from .model_file import check_mass_matrix, read_model_file

    p, data, kind = read_model_file(path)
    if kind == "mjcf":
        from .mjcf_leg import leg_from_mjcf

        return leg_from_mjcf(p, data.decode("utf-8", errors="replace"), foot_frame, hip_pitch_joint, leg_joints,
                             knee_joint, springs)
    model = load_model(path)
    for role, jn in (("hip pitch joint", hip_pitch_joint), ("knee joint", knee_joint)):
        if jn is not None and jn not in leg_joints:
            raise InvalidInput(f"{role} {jn!r} must be one of the leg joints: {', '.join(leg_joints)}")
    frame_id(model, foot_frame)  # clear error before reducing
    names = list(model.names)
    for jn in leg_joints:
        if jn in names and model.joints[names.index(jn)].nv != 1:
            raise InvalidModelFile(f"{p.name}: leg joint {jn!r} has {model.joints[names.index(jn)].nv} DoF "
                                   f"({model.joints[names.index(jn)].shortname()}); FAST needs 1-DoF leg joints")
    reduced = reduce_to_leg(model, leg_joints)
    knee = knee_joint if knee_joint is not None else guess_knee(leg_joints)
    leg = LegSpec(reduced, foot_frame, hip_pitch_joint, knee, name=Path(path).stem, source=path)
    check_mass_matrix(reduced, leg.neutral_q, leg.joint_names, p.name)
    return leg


def leg_from_urdf(path: str | Path, foot_frame: str, hip_pitch_joint: str, leg_joints: Sequence[str],
                  knee_joint: str | None = None, springs: str = "rigid") -> LegSpec:
    """The LegSpec of a URDF or MJCF leg (cached per file and modification time).

    URDF: other joints locked at zero. MJCF (:mod:`~decart_kin.fast.mjcf_leg`): loops kept, other joints
    locked at the file's pose, ``springs`` (``rigid``/``compliant``) decides the spring joints.
    """
    if isinstance(leg_joints, str):
        leg_joints = [s.strip() for s in leg_joints.split(",") if s.strip()]
    leg_joints = tuple(leg_joints)
    if len(leg_joints) < 2:
        raise InvalidInput(f"at least two leg joints are needed (hip pitch and knee), got {list(leg_joints)}")
    if springs not in ("rigid", "compliant"):
        raise InvalidInput(f"springs={springs!r}: choices rigid, compliant")
    p = Path(path)
    if not p.is_file():
        raise InvalidInput(f"model file {str(path)!r} does not exist")
    return _urdf_leg_cached(str(p.resolve()), os.stat(p).st_mtime_ns, foot_frame, hip_pitch_joint,
                            leg_joints, knee_joint, springs)


@functools.lru_cache(maxsize=32)
def _design_leg_cached(design: Design, serial: bool, foot_frame: str) -> LegSpec:
    from ..models import pinocchio_model, serial_pinocchio_model

    if serial:
        model = serial_pinocchio_model(design)
        knee = "knee"
        name = "DecARt-S"
    else:
        model = pinocchio_model(design)
        knee = "leg_length"
        name = "DecARt"
    from ..conventions import ACTUATED_JOINTS

    joints = [knee if j == "leg_length" else j for j in ACTUATED_JOINTS]
    model = reduce_to_leg(model, [j for j in joints if j in model.names])
    return LegSpec(model, foot_frame, "leg_pitch", knee, name=name, source=f"design {design.name} {design.digest()}",
                   design=None if serial else design)


def leg_for_design(design: Design, serial: bool = False, foot_frame: str = "ankle") -> LegSpec:
    """The DecARt (or, with ``serial``, DecARt-S) leg of a design, cached per design digest."""
    return _design_leg_cached(design, bool(serial), foot_frame)


def joint_axis_world(leg: LegSpec, q: np.ndarray, joint_id: int) -> tuple[np.ndarray, np.ndarray]:
    """(a point on the axis (3,) [m], unit axis direction (3,)) of a revolute joint in the world at q."""
    pin = pinocchio_module()
    m = leg.model
    d = m.createData()
    pin.computeJointJacobians(m, d, q)
    Jl = pin.getJointJacobian(m, d, joint_id, pin.LOCAL)
    w_local = Jl[3:, m.joints[joint_id].idx_v]
    if np.linalg.norm(w_local) < 1e-9:
        raise InvalidInput(f"joint {m.names[joint_id]!r} is not revolute (no rotation axis)")
    R = d.oMi[joint_id].rotation
    axis = R @ (w_local / np.linalg.norm(w_local))
    return np.array(d.oMi[joint_id].translation), axis
