"""Dependencies shared by the routers."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Depends, Request

from ..state import ExplorerState


def get_state(request: Request) -> ExplorerState:
    """The explorer state of the app serving this request."""
    return request.app.state.explorer


State = Annotated[ExplorerState, Depends(get_state)]


def job_started(get_link: str, get_op: str, cancel_link: str, cancel_op: str) -> dict[int | str, dict[str, Any]]:
    """The OpenAPI ``responses`` of a route that starts a job: 202 with links to poll and to cancel it."""
    def link(op: str, what: str) -> dict[str, Any]:
        return {"operationId": op, "parameters": {"job_id": "$response.body#/id"}, "description": what}

    return {202: {"description": "the job, queued or running",
                  "links": {get_link: link(get_op, "poll the job just started"),
                            cancel_link: link(cancel_op, "cancel the job just started")}}}
