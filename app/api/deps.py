"""Dependencies shared by the routers."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from ..state import ExplorerState


def get_state(request: Request) -> ExplorerState:
    """The explorer state of the app serving this request."""
    return request.app.state.explorer


State = Annotated[ExplorerState, Depends(get_state)]
