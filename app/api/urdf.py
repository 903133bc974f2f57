"""``GET /api/urdf``: the URDF of the current design, DecARt or DecARt-S; ``POST`` for a posted design."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Query
from fastapi.responses import Response
from pydantic import Field

from decart_kin.design import Design
from decart_kin.models import design_urdf_bytes, serial_urdf_bytes

from ..files import file_name
from .deps import State
from .design import DesignUpdate, posted_design
from .types import StrictBool

router = APIRouter(tags=["urdf"])

_XML: dict[int | str, dict[str, Any]] = {200: {"content": {"application/xml": {}}, "description": "the URDF file"}}


def urdf_response(design: Design, serial: bool) -> Response:
    """The URDF of a design (DecARt or DecARt-S) as a file download."""
    data = serial_urdf_bytes(design) if serial else design_urdf_bytes(design)
    name = file_name(design, "serial" if serial else "urdf")
    return Response(
        data, media_type="application/xml", headers={"Content-Disposition": f'attachment; filename="{name}"'}
    )


@router.get("/urdf", response_class=Response, responses=_XML)
def get_urdf(
    state: State, serial: bool = Query(False, description="DecARt-S (the serial twin) instead of DecARt")
) -> Response:
    """The URDF of the current design (``serial=true``: DecARt-S)."""
    return urdf_response(state.design, serial)


class UrdfRequest(DesignUpdate):
    """A design (or changes) and which leg's URDF to return."""
    serial: StrictBool = Field(False, description="DecARt-S instead of DecARt")


@router.post("/urdf", response_class=Response, responses=_XML)
def post_urdf(req: UrdfRequest, state: State) -> Response:
    """The URDF of a posted design (flat keys changed from the current design, or a design file); nothing is stored."""
    return urdf_response(posted_design(state.design, req), req.serial)
