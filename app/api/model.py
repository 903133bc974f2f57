"""``GET /api/model``: the current design as a simulator model file, MJCF (MuJoCo) or URDF, DecARt or DecARt-S."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import Response

from ..files import FileKind, model_file
from .deps import State

router = APIRouter(tags=["model"])


class ModelFormat(StrEnum):
    """File formats of ``/api/model``."""

    mjcf = "mjcf"
    urdf = "urdf"


#: Media type of every format: both are XML (MJCF has no registered type of its own).
MEDIA_TYPE = "application/xml"
_RESPONSES: dict[int | str, dict] = {
    200: {
        "content": {MEDIA_TYPE: {}},
        "description": (
            "the model file (attachment): format=mjcf a MuJoCo MJCF with the closed chains (docs/mjcf.md), "
            "format=urdf the URDF of /api/urdf; both record the design in a 'decart-design' comment"
        ),
    },
}


@router.get("/model", response_class=Response, responses=_RESPONSES)
def get_model(
    state: State,
    format: Annotated[  # noqa: A002 - the query parameter's name
        ModelFormat, Query(description="mjcf (MuJoCo, with the knee and ankle linkages) or urdf")
    ] = ModelFormat.mjcf,
    serial: Annotated[bool, Query(description="DecARt-S (the serial twin) instead of DecARt")] = False,
) -> Response:
    """The current design as ``format`` (an unknown format is a 422 naming the valid ones)."""
    kind: FileKind = ("serial_mjcf" if serial else "mjcf") if format is ModelFormat.mjcf else (
        "serial" if serial else "urdf")
    name, data = model_file(state.design, kind)
    return Response(data, media_type=MEDIA_TYPE, headers={"Content-Disposition": f'attachment; filename="{name}"'})
