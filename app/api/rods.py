"""``POST /api/rods``: the ankle rod linkage at a knee state and ankle angles (which set carries the ankle)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field, FiniteFloat

from .. import lib
from .deps import State
from .errors import check_joint_range

router = APIRouter(tags=["rods"])


class RodsRequest(BaseModel):

    model_config = ConfigDict(extra="forbid")
    leg_length: FiniteFloat = Field(-0.6, description="leg-length joint [rad] (0 stretched, negative bent)")
    ankle_roll: FiniteFloat = Field(0.0, description="ankle roll joint [rad]")
    ankle_pitch: FiniteFloat = Field(0.0, description="ankle pitch joint [rad]")


@router.post("/rods")
def rods(req: RodsRequest, state: State) -> dict[str, Any]:
    """Motor angles, every rod's end points (``hip_link`` frame), activity, load share and dead-centre margin.

    503 while the rod solver (``decart_kin.rods``) is not part of this build.
    """
    design = state.design
    for field in ("leg_length", "ankle_roll", "ankle_pitch"):
        check_joint_range(design, field, field, getattr(req, field))
    return lib.jsonable(lib.solve_rods(design, req.leg_length, req.ankle_roll, req.ankle_pitch).to_dict())
