"""``GET /api/model``: the current design as a simulator model file, MJCF (MuJoCo) or URDF, DecARt or DecARt-S.

``format=biped_mjcf`` / ``biped_urdf``: the walking biped of the design (two legs on a floating torso,
:mod:`decart_kin.biped`), as the MuJoCo plant with every closed chain or the floating-base URDF with
mimic knees; ``serial=true`` gives DecARt-S legs.
"""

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
    biped_mjcf = "biped_mjcf"
    biped_urdf = "biped_urdf"


#: Media type of every format: both are XML (MJCF has no registered type of its own).
MEDIA_TYPE = "application/xml"
_RESPONSES: dict[int | str, dict] = {
    200: {
        "content": {MEDIA_TYPE: {}},
        "description": (
            "the model file (attachment): format=mjcf a MuJoCo MJCF with the closed chains (docs/mjcf.md), "
            "format=urdf the URDF of /api/urdf; format=biped_mjcf / biped_urdf the walking biped of the design "
            "(two legs on a floating torso, ~35 kg: MuJoCo plant with the closed chains, or floating-base URDF "
            "with mimic knees); all record the design in a 'decart-design' comment"
        ),
    },
}


@router.get("/model", response_class=Response, responses=_RESPONSES)
def get_model(
    state: State,
    format: Annotated[  # noqa: A002 - the query parameter's name
        ModelFormat,
        Query(description="mjcf (MuJoCo, with the knee and ankle linkages), urdf, biped_mjcf or biped_urdf"),
    ] = ModelFormat.mjcf,
    serial: Annotated[bool, Query(description="DecARt-S (the serial twin) instead of DecARt")] = False,
) -> Response:
    """The current design as ``format`` (an unknown format is a 422 naming the valid ones)."""
    kinds: dict[ModelFormat, FileKind] = {
        ModelFormat.mjcf: "serial_mjcf" if serial else "mjcf",
        ModelFormat.urdf: "serial" if serial else "urdf",
        ModelFormat.biped_mjcf: "serial_biped_mjcf" if serial else "biped_mjcf",
        ModelFormat.biped_urdf: "serial_biped_urdf" if serial else "biped_urdf",
    }
    kind = kinds[format]
    name, data = model_file(state.design, kind)
    return Response(data, media_type=MEDIA_TYPE, headers={"Content-Disposition": f'attachment; filename="{name}"'})
