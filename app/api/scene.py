"""``GET /api/scene``: what each open explorer tab shows (pose, rods, FAST results); read-only."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request

from .. import lib

router = APIRouter(tags=["scene"])


@router.get("/scene")
def scene(request: Request) -> dict[str, Any]:
    """The explorer tabs connected now, each with its joint angles, sole pose and reachability."""
    explorer = getattr(request.app.state, "scene", None)
    if explorer is None:
        return {"viser_port": None, "sessions": []}
    return lib.jsonable({"viser_port": explorer.port, "sessions": explorer.snapshot()})
