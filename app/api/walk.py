"""``POST /api/walk`` starts a walk or a search (a job); ``GET /api/walk/{id}`` polls it; ``DELETE`` cancels it.

The body holds ``decart walk``'s options under the same names (``speed``, ``duration``, ``serial``,
``robot``, ``seed``, ``push``, ``push_s``, ``terrain``, ``find``, ``direction``), checked by the CLI's
own validator: a bad value is a 422 naming it and its range. DecARt and DecARt-S walk with the server's
current design. Jobs share the pool and the limits of FAST jobs (:mod:`app.jobs`): 202 with the job, 429
when the queue or this client's cap is full; a search's work is bounded (:data:`app.walk_jobs.MAX_SEARCH_SIM_S`).
When done, ``result`` is the CLI's ``--json`` object.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fastapi import APIRouter, Request
from pydantic import BaseModel, ConfigDict, Field, StrictBool

from decart_kin.design import dumps
from decart_kin.jsonable import jsonable

from ..jobs import JobSnapshot, Status, client_key
from ..state import ExplorerState
from ..walk_jobs import walk_job
from .deps import State, get_state, job_started
from .errors import BadInput

router = APIRouter(tags=["walk"])


class WalkRequest(BaseModel):
    """``decart walk``'s options (one run, or a search with ``find``)."""

    model_config = ConfigDict(extra="forbid")
    speed: float | None = Field(None, description="commanded speed [m/s], 0 to 3 (default 0.5; with "
                                "find=max-push the walking speed of the push trials)", examples=[0.5])
    duration: float | None = Field(None, description="simulated time [s], 0.1 to 120 (default 10; with find: "
                                   "every trial's length)")
    serial: StrictBool = Field(False, description="DecARt-S (the serial twin) instead of DecARt")
    robot: str | None = Field(None, max_length=20, description="decart, decart_s or g1")
    seed: int | None = Field(None, description="seed of the rough terrain, 0 to 2**32-1 (default 0)")
    push: list[str] = Field(default_factory=list, max_length=32,
                            description="pushes N@T[:sagittal|lateral]: N newtons at T seconds", examples=[["95@4"]])
    push_s: float | None = Field(None, description="how long each push lasts [s], 0.001 to 2 (default 0.2)")
    terrain: str = Field("flat", max_length=40, description="flat or rough:H (heights within +-H m, H 0 to 0.1)")
    find: str | None = Field(None, max_length=20, description="max-speed or max-push: a bisection search")
    direction: str | None = Field(None, max_length=20, description="with find=max-push: sagittal or lateral")


class WalkJobOut(BaseModel):
    """A walking job as the API shows it."""

    id: str
    kind: str
    label: str
    status: Status = Field(description="queued, running, done, failed or cancelled (final: never changes again)")
    progress: float = Field(description="0..1")
    message: str
    result: dict[str, Any] | None = Field(default=None, description="the CLI's --json object when done")
    error: str | None = None
    elapsed_s: float


def _out(snap: Mapping[str, Any]) -> WalkJobOut:
    return WalkJobOut(**{k: v for k, v in snap.items() if k != "timing"} | {"result": jsonable(snap["result"])})


def _job(state: ExplorerState, job_id: str) -> JobSnapshot:
    snap = state.jobs.get(job_id)
    if snap is None or snap["kind"] != "walk":
        raise BadInput("id", f"no walk job {job_id[:40]!r} (finished jobs are kept for a while; start one with "
                             "POST /api/walk)", status_code=404)
    return snap




@router.post("/walk", response_model=WalkJobOut, status_code=202, operation_id="start_walk",
             responses=job_started("GetWalk", "get_walk", "CancelWalk", "cancel_walk"))
def start_walk(req: WalkRequest, state: State, request: Request) -> WalkJobOut:
    """Start a walk (or a search with ``find``); returns the job (poll ``GET /api/walk/{id}``).

    422 for a bad option (named, with its range) or a search too long for a server job; 429 when busy.
    """
    client = client_key("addr", request.client.host if request.client else "unknown")
    options = req.model_dump()
    job = walk_job(options, design_toml=dumps(state.design))
    what = f"{job.config.speed_mps:g} m/s" if job.config is not None else str(req.find)
    label = f"{job.ref.label()} {what}"
    job_id = state.jobs.submit("walk", label, job, client=client)
    return _out(_job(state, job_id))


@router.get("/walk/{job_id}", response_model=WalkJobOut, operation_id="get_walk")
def get_walk(job_id: str, state: State) -> WalkJobOut:
    """Status, progress and (when done) the result of a walking job."""
    return _out(_job(state, job_id))


@router.delete("/walk/{job_id}", response_model=WalkJobOut, operation_id="cancel_walk")
async def cancel_walk(job_id: str, request: Request) -> WalkJobOut:
    """Cancel a walking job: it reads ``cancelled`` from now on (a finished job is left as it is)."""
    state = get_state(request)
    _job(state, job_id)
    snap = state.jobs.cancel(job_id)
    return _out(snap if snap is not None else _job(state, job_id))
