"""``LegSpec``: a fixed-base leg for FAST (model, foot frame, hip-pitch and knee joints), and its loaders."""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DecartError, InvalidInput


def _pin():
    import pinocchio as pin

    return pin


@dataclass(frozen=True, eq=False)
class LegSpec:
    """A fixed-base leg: a Pinocchio model whose joints are exactly the leg joints, and its named parts.

    Attributes:
        model: ``pinocchio.Model``, fixed base; every joint is a leg joint (others locked at zero).
            Mimic joints (DecARt) stay mimic joints: nv counts the independent joints only, so the
            generalized force of the leg-length joint is the leg-length motor's torque.
        foot_frame: frame whose origin is the foot point.
        hip_pitch_joint: the joint the leg swings about.
        knee_joint: the joint that changes the leg length (``leg_length`` for DecARt, ``knee`` for DecARt-S).
        name: a label for results.
        source: where the model came from (path or description).
    """

    model: object
    foot_frame: str
    hip_pitch_joint: str
    knee_joint: str
    name: str = "leg"
    source: str = ""
    foot_frame_id: int = field(init=False)
    hip_pitch_id: int = field(init=False)
    knee_id: int = field(init=False)

    def __post_init__(self) -> None:
        m = self.model
        joints = list(m.names[1:])
        for role, jn in (("hip_pitch_joint", self.hip_pitch_joint), ("knee_joint", self.knee_joint)):
            if jn not in joints:
                raise InvalidInput(f"{role} {jn!r} is not a joint of the leg model; joints: {', '.join(joints)}")
            j = m.joints[m.getJointId(jn)]
            if j.nv != 1:
                raise InvalidInput(f"{role} {jn!r} has {j.nv} DoF; a 1-DoF joint is needed")
        object.__setattr__(self, "foot_frame_id", _frame_id(m, self.foot_frame))
        object.__setattr__(self, "hip_pitch_id", m.getJointId(self.hip_pitch_joint))
        object.__setattr__(self, "knee_id", m.getJointId(self.knee_joint))
        if self.hip_pitch_joint == self.knee_joint:
            raise InvalidInput(f"hip_pitch_joint and knee_joint are both {self.knee_joint!r}")

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Independent joints in velocity order (one name per velocity index)."""
        m = self.model
        out = [""] * m.nv
        for j in range(1, m.njoints):
            jm = m.joints[j]
            if jm.nv == 0 or jm.idx_v < 0:
                continue
            if "Mimic" in jm.shortname():
                continue
            for k in range(jm.nv):
                out[jm.idx_v + k] = m.names[j] if jm.nv == 1 else f"{m.names[j]}[{k}]"
        return tuple(out)

    @property
    def hip_pitch_v(self) -> int:
        """Velocity index of the hip-pitch joint."""
        return self.model.joints[self.hip_pitch_id].idx_v

    @property
    def knee_v(self) -> int:
        """Velocity index of the knee joint."""
        return self.model.joints[self.knee_id].idx_v


def _frame_id(model, name: str) -> int:
    pin = _pin()
    names = [f.name for f in model.frames]
    if name not in names:
        raise InvalidInput(f"foot frame {name!r} is not in the model; frames: {', '.join(dict.fromkeys(names))}")
    if model.existFrame(name, pin.BODY):
        return model.getFrameId(name, pin.BODY)
    return model.getFrameId(name)


def reduce_to_leg(model, leg_joints: Sequence[str]):
    """The sub-model with only ``leg_joints`` free, every other joint locked at its neutral value (zero).

    Raises InvalidInput listing the model's joints when a name is missing.
    """
    pin = _pin()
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
    pin = _pin()
    seen: dict[str, int] = {}
    for f in model.frames:
        seen[f.name] = seen.get(f.name, 0) + 1
    for i in range(len(model.frames)):
        f = model.frames[i]
        if seen[f.name] > 1 and f.type != pin.BODY:
            f.name = f"{f.name}#{str(f.type).rsplit('.', 1)[-1].lower()}"
            model.frames[i] = f


def guess_knee(leg_joints: Sequence[str]) -> str:
    """The single leg joint whose name contains 'knee' (case-insensitive), else an error listing the joints."""
    hits = [j for j in leg_joints if "knee" in j.lower()]
    if len(hits) == 1:
        return hits[0]
    raise InvalidInput(
        f"cannot guess the knee joint ({len(hits)} leg joints contain 'knee'); pass it explicitly; "
        f"leg joints: {', '.join(leg_joints)}"
    )


def load_model(path: str | Path):
    """A fixed-base Pinocchio model of a URDF (``.urdf``) or MJCF (``.xml``) file, mimic joints kept."""
    pin = _pin()
    p = Path(path)
    if not p.is_file():
        raise InvalidInput(f"model file {str(path)!r} does not exist")
    try:
        if p.suffix.lower() == ".xml" and b"<mujoco" in p.read_bytes()[:4096]:
            return pin.buildModelFromMJCF(str(p))
        return pin.buildModelFromUrdf(str(p), mimic=True)
    except (RuntimeError, ValueError) as exc:
        raise InvalidInput(f"cannot load {str(path)!r} with Pinocchio: {exc}") from None


@functools.lru_cache(maxsize=16)
def _urdf_leg_cached(path: str, mtime_ns: int, foot_frame: str, hip_pitch_joint: str,
                     leg_joints: tuple[str, ...], knee_joint: str | None) -> LegSpec:
    model = load_model(path)
    for role, jn in (("hip pitch joint", hip_pitch_joint), ("knee joint", knee_joint)):
        if jn is not None and jn not in leg_joints:
            raise InvalidInput(f"{role} {jn!r} must be one of the leg joints: {', '.join(leg_joints)}")
    _frame_id(model, foot_frame)  # clear error before reducing
    reduced = reduce_to_leg(model, leg_joints)
    knee = knee_joint if knee_joint is not None else guess_knee(leg_joints)
    return LegSpec(reduced, foot_frame, hip_pitch_joint, knee, name=Path(path).stem, source=path)


def leg_from_urdf(path: str | Path, foot_frame: str, hip_pitch_joint: str, leg_joints: Sequence[str],
                  knee_joint: str | None = None) -> LegSpec:
    """The LegSpec of a URDF/MJCF leg (cached per file content time); other joints locked at zero."""
    if isinstance(leg_joints, str):
        leg_joints = [s.strip() for s in leg_joints.split(",") if s.strip()]
    leg_joints = tuple(leg_joints)
    if len(leg_joints) < 2:
        raise InvalidInput(f"at least two leg joints are needed (hip pitch and knee), got {list(leg_joints)}")
    p = Path(path)
    if not p.is_file():
        raise InvalidInput(f"model file {str(path)!r} does not exist")
    return _urdf_leg_cached(str(p.resolve()), os.stat(p).st_mtime_ns, foot_frame, hip_pitch_joint,
                            leg_joints, knee_joint)


@functools.lru_cache(maxsize=32)
def _design_leg_cached(design, serial: bool, foot_frame: str) -> LegSpec:
    pin = _pin()
    if serial:
        try:
            from ..serial import serial_urdf_bytes
        except ImportError as exc:  # pragma: no cover - until decart_kin.serial lands
            raise DecartError(f"DecARt-S is not available: decart_kin.serial cannot be imported ({exc})") from None
        model = pin.buildModelFromXML(serial_urdf_bytes(design).decode(), mimic=True)
        knee = "knee"
        name = "DecARt-S"
    else:
        from ..models import pinocchio_model

        model = pinocchio_model(design)
        knee = "leg_length"
        name = "DecARt"
    from ..conventions import ACTUATED_JOINTS

    joints = [knee if j == "leg_length" else j for j in ACTUATED_JOINTS]
    model = reduce_to_leg(model, [j for j in joints if j in model.names])
    return LegSpec(model, foot_frame, "leg_pitch", knee, name=name, source=f"design {design.name} {design.digest()}")


def leg_for_design(design, serial: bool = False, foot_frame: str = "ankle") -> LegSpec:
    """The DecARt (or, with ``serial``, DecARt-S) leg of a design, cached per design digest."""
    return _design_leg_cached(design, bool(serial), foot_frame)


def joint_axis_world(leg: LegSpec, q: np.ndarray, joint_id: int) -> tuple[np.ndarray, np.ndarray]:
    """(a point on the axis (3,) [m], unit axis direction (3,)) of a revolute joint in the world at q."""
    pin = _pin()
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
