"""``GET /api/health``: liveness, version, where the 3D scene runs, which library parts are present."""

from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel, Field

import decart_kin

from .deps import State

router = APIRouter(tags=["health"])


class Health(BaseModel):
    """The server's health: status, version, the design's digest, the 3D scene's port, the library parts."""
    status: str
    version: str
    design_digest: str
    viser_port: int | None
    libraries: dict[str, bool] = Field(
        description="the library parts the explorer uses (rods, serial, fast); all are part of every build"
    )


@router.get("/health", response_model=Health)
def health(state: State) -> Health:
    """Liveness; ``viser_port`` is viser's loopback port (None when the scene is off).

    That port is one browsers refuse to open (:mod:`app.viser_port`): pages reach the scene at ``/viser``.
    """
    return Health(
        status="ok",
        version=decart_kin.__version__,
        design_digest=state.design.digest(),
        viser_port=state.viser_port,
        libraries={"rods": True, "serial": True, "fast": True},
    )
