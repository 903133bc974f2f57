"""``POST /api/ik`` (closed-form IK of one sole target) and ``POST /api/fk`` (sole pose of joint angles)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field

from decart_kin.conventions import ACTUATED_JOINTS, SOLE_FRAME
from decart_kin.design import Design
from decart_kin.kinematics import forward_kinematics, inverse_kinematics, joint_dict

from .deps import State
from .errors import BadInput, check_joint_range
from .types import StrictFinite

router = APIRouter(tags=["kinematics"])


#: Largest target coordinate accepted [m]: far beyond any leg's reach (so such a target is still answered
#: "unreachable" with the reachable range), small enough that squaring it cannot overflow.
MAX_TARGET_M = 100.0


class IKRequest(BaseModel):
    """A sole target in the ``hip_mount`` frame (x forward, y left; height below the hip-pitch axis)."""

    model_config = ConfigDict(extra="forbid")

    x: StrictFinite = Field(0.0, ge=-MAX_TARGET_M, le=MAX_TARGET_M, description="sole x, forward [m]")
    y: StrictFinite = Field(0.0, ge=-MAX_TARGET_M, le=MAX_TARGET_M, description="sole y, left [m]")
    height: StrictFinite = Field(0.6, ge=-MAX_TARGET_M, le=MAX_TARGET_M,
                                 description="sole depth below the hip-pitch axis [m] (z = -height)")
    roll: StrictFinite = Field(0.0, description="foot roll [rad]")
    pitch: StrictFinite = Field(0.0, description="foot pitch [rad]")
    yaw: StrictFinite = Field(0.0, description="foot yaw [rad]")
    form: Literal["exact", "published"] = Field("exact", description="exact IK, or equations (1)-(7) as printed")


class Pose(BaseModel):
    """A sole pose: frame, position [m], rotation and roll-pitch-yaw [rad]."""
    frame: str
    position_m: list[float]
    rpy_rad: list[float]
    ankle_m: list[float]


class IKResponse(BaseModel):
    """The IK answer: joint angles and the sole pose that Pinocchio FK gives for them."""
    joints: dict[str, float] = Field(description="every URDF joint [rad], actuated and mimic")
    q: list[float] = Field(description=f"actuated joints [rad] in order {', '.join(ACTUATED_JOINTS)}")
    form: str
    fk: Pose = Field(description="where forward kinematics puts the sole at q")
    fk_error_m: float = Field(description="distance between the target and fk.position_m [m]")


class FKRequest(BaseModel):
    """An FK request: the six actuated joint angles [rad]."""
    model_config = ConfigDict(extra="forbid")
    joints: dict[str, StrictFinite] = Field(
        description=f"the six actuated joints [rad]: {', '.join(ACTUATED_JOINTS)} (each within the current "
                    "design's joint range, which the schema cannot state: GET /api/design)",
        examples=[{j: 0.0 for j in ACTUATED_JOINTS} | {"leg_length": -0.6, "ankle_pitch": -0.6}],
        # exactly these six keys (checked in fk()): the schema says so, as the server refuses others
        json_schema_extra={"properties": {j: {"type": "number"} for j in ACTUATED_JOINTS},
                           "required": list(ACTUATED_JOINTS), "additionalProperties": False},
    )


class FKResponse(BaseModel):
    """The FK answer: the sole pose and every URDF joint."""
    fk: Pose
    joints: dict[str, float]


def _pose(design: Design, q: np.ndarray) -> Pose:
    fk = forward_kinematics(design, q)
    return Pose(
        frame=SOLE_FRAME,
        position_m=fk.position_m.tolist(),
        rpy_rad=fk.rpy_rad.tolist(),
        ankle_m=fk.ankle_m.tolist(),
    )


@router.post("/ik", response_model=IKResponse)
def ik(req: IKRequest, state: State) -> IKResponse:
    """Joint angles that put the sole at the target; 422 naming the reachable range when it is out of reach."""
    design = state.design
    target = np.array([req.x, req.y, -req.height])
    res = inverse_kinematics(design, target, [req.roll, req.pitch, req.yaw], form=req.form)
    pose = _pose(design, res.q)
    err = float(np.linalg.norm(np.array(pose.position_m) - target))
    return IKResponse(joints=joint_dict(res.q), q=res.q.tolist(), form=req.form, fk=pose, fk_error_m=err)


@router.post("/fk", response_model=FKResponse)
def fk(req: FKRequest, state: State) -> FKResponse:
    """The sole pose of six actuated joint angles, each checked against the design's range."""
    design = state.design
    unknown = [k for k in req.joints if k not in ACTUATED_JOINTS]
    missing = [j for j in ACTUATED_JOINTS if j not in req.joints]
    if unknown or missing:
        problems = [f"joints.{k}: unknown joint" for k in unknown] + [f"joints.{j}: missing" for j in missing]
        raise BadInput(
            "joints",
            f"expected exactly the actuated joints {', '.join(ACTUATED_JOINTS)}; " + "; ".join(problems),
            problems=problems,
        )
    for j in ACTUATED_JOINTS:
        check_joint_range(design, f"joints.{j}", j, req.joints[j])
    q = np.array([req.joints[j] for j in ACTUATED_JOINTS])
    return FKResponse(fk=_pose(design, q), joints=joint_dict(q))
