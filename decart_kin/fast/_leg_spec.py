"""The leg FAST works on: ``LegSpec`` (model, foot frame, hip-pitch and knee joints), its actuator limits and loops.

The loaders that build one live in :mod:`decart_kin.fast._leg` (URDF, design) and
:mod:`decart_kin.fast.mjcf_leg` (MJCF); both import this module, not each other.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..errors import InvalidInput


def pinocchio_module():
    """The ``pinocchio`` module, imported on first use (start-up stays fast without it)."""
    import pinocchio as pin

    return pin


@dataclass(frozen=True)
class ActuatorLimit:
    """The limits FAST uses for one actuated joint, and where they came from.

    Attributes:
        joint: the joint name.
        effort_nm: torque limit [N·m] (inf: none).
        velocity_radps: speed limit [rad/s] (inf: none).
        source: ``model`` (URDF ``<limit>`` / the design) or ``actuator`` (an MJCF ``<actuator>``:
            torque = gear × ctrlrange, speed = motor no-load speed (``user``, rpm) / gear).
        gear: the actuator's gear ratio (None for ``model``).
    """

    joint: str
    effort_nm: float
    velocity_radps: float
    source: Literal["model", "actuator"] = "model"
    gear: float | None = None

    def to_dict(self) -> dict:
        """JSON form (inf becomes null)."""
        inf = math.isinf
        return {"joint": self.joint, "effort_nm": None if inf(self.effort_nm) else self.effort_nm,
                "velocity_radps": None if inf(self.velocity_radps) else self.velocity_radps,
                "source": self.source, "gear": self.gear}


@dataclass(frozen=True)
class LoopConstraint:
    """A loop closure: two frames (one on each side of the loop) whose origins must coincide (3 rows).

    Attributes:
        name: a label (``body1-body2`` of the MJCF ``connect``).
        frame_a, frame_b: frame ids in the leg model (OP_FRAMEs at the anchor on each side).
    """

    name: str
    frame_a: int
    frame_b: int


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
        loops: closed-loop constraints (empty for a tree); handled by the constrained controller.
        passive: joints without a motor (zero torque; driven through the loops or springs).
        stiffness: free spring joints and their stiffness [N·m/rad] (torque -k (q - rest)).
        spring_rest: their rest angles (MJCF ``springref``) [rad].
        spring_damping: their damping [N·m·s/rad] (MJCF ``damping``; torque -c q̇).
        rigid_twin: the same leg with its springs locked (``springs=compliant`` only): the model of the
            motor-side controller (:mod:`~decart_kin.fast.compliant`).
        q_neutral: the leg's neutral configuration (nq,); None: ``pinocchio.neutral``. For a loop model,
            the file's reference pose (loops closed).
        springs: ``rigid`` or ``compliant`` for a leg whose file has spring joints, else None.
        locked_joints: leg joints locked because of ``springs=rigid``.
        limit_source: ``model`` or ``actuator`` (limits from an MJCF ``<actuator>`` block).
        gears: the actuators' gear ratios (joint -> gear) when ``limit_source`` is ``actuator``.
        design: the DecARt design of the leg (its rod linkage, for ``ankle_limits=rods``); None otherwise.
    """

    model: Any
    foot_frame: str
    hip_pitch_joint: str
    knee_joint: str
    name: str = "leg"
    source: str = ""
    loops: tuple[LoopConstraint, ...] = ()
    passive: frozenset[str] = frozenset()
    stiffness: tuple[tuple[str, float], ...] = ()
    spring_rest: tuple[tuple[str, float], ...] = ()
    spring_damping: tuple[tuple[str, float], ...] = ()
    q_neutral: np.ndarray | None = None
    springs: str | None = None
    locked_joints: tuple[str, ...] = ()
    limit_source: Literal["model", "actuator"] = "model"
    gears: tuple[tuple[str, float], ...] = ()
    design: Any = field(default=None, repr=False)
    rigid_twin: LegSpec | None = field(default=None, repr=False)
    foot_frame_id: int = field(init=False)
    hip_pitch_id: int = field(init=False)
    knee_id: int = field(init=False)

    def __post_init__(self) -> None:
        """Resolve the named parts (InvalidInput listing the names that exist)."""
        m = self.model
        joints = list(m.names[1:])
        for role, jn in (("hip_pitch_joint", self.hip_pitch_joint), ("knee_joint", self.knee_joint)):
            if jn not in joints:
                raise InvalidInput(f"{role} {jn!r} is not a joint of the leg model; joints: {', '.join(joints)}")
            j = m.joints[m.getJointId(jn)]
            if j.nv != 1:
                raise InvalidInput(f"{role} {jn!r} has {j.nv} DoF; a 1-DoF joint is needed")
        object.__setattr__(self, "foot_frame_id", frame_id(m, self.foot_frame))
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
    def neutral_q(self) -> np.ndarray:
        """The neutral configuration (nq,): :attr:`q_neutral` or ``pinocchio.neutral``."""
        if self.q_neutral is not None:
            return np.array(self.q_neutral, dtype=float)
        return np.array(pinocchio_module().neutral(self.model))

    @property
    def actuated_v(self) -> tuple[bool, ...]:
        """Per velocity index: the joint has a motor (passive joints have zero torque)."""
        return tuple(n.split("[")[0] not in self.passive for n in self.joint_names)

    @property
    def actuated_joints(self) -> tuple[str, ...]:
        """Names of the actuated joints (velocity order)."""
        return tuple(n for n, a in zip(self.joint_names, self.actuated_v, strict=True) if a)

    @property
    def spring_joints(self) -> tuple[tuple[str, float], ...]:
        """(joint, stiffness [N·m/rad]) of the free spring joints (``springs=compliant``)."""
        return self.stiffness

    def actuator_limits(self) -> tuple[ActuatorLimit, ...]:
        """The torque and speed limits used for every actuated joint."""
        m = self.model
        gears = dict(self.gears)
        out = []
        for i, (n, act) in enumerate(zip(self.joint_names, self.actuated_v, strict=True)):
            if act:
                out.append(ActuatorLimit(n, float(m.effortLimit[i]), float(m.velocityLimit[i]), self.limit_source,
                                         gears.get(n)))
        return tuple(out)

    @property
    def hip_pitch_v(self) -> int:
        """Velocity index of the hip-pitch joint."""
        return self.model.joints[self.hip_pitch_id].idx_v

    @property
    def knee_v(self) -> int:
        """Velocity index of the knee joint."""
        return self.model.joints[self.knee_id].idx_v


def frame_id(model, name: str) -> int:
    """The id of frame ``name`` in ``model``; InvalidInput listing the frames when it is missing."""
    pin = pinocchio_module()
    names = [f.name for f in model.frames]
    if name not in names:
        raise InvalidInput(f"foot frame {name!r} is not in the model; frames: {', '.join(dict.fromkeys(names))}")
    if model.existFrame(name, pin.BODY):
        return model.getFrameId(name, pin.BODY)
    return model.getFrameId(name)


def guess_knee(leg_joints: Sequence[str]) -> str:
    """The single leg joint whose name contains 'knee' (case-insensitive), else an error listing the joints."""
    hits = [j for j in leg_joints if "knee" in j.lower()]
    if len(hits) == 1:
        return hits[0]
    raise InvalidInput(
        f"cannot guess the knee joint ({len(hits)} leg joints contain 'knee'); pass it explicitly; "
        f"leg joints: {', '.join(leg_joints)}"
    )
