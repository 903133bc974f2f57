"""``POST /api/fast`` starts a FAST run (a job); ``GET /api/fast/{id}`` polls it; ``DELETE`` cancels it.

Each job runs in a worker process of its own (:mod:`app.jobs`). Parameters whose work bound exceeds
:data:`decart_kin.fast._params.MAX_WORK_STEPS` steps or :data:`~decart_kin.fast._params.MAX_WORK_BYTES` are
refused with 422 naming the bound; a full queue or a client with too many jobs gets 429.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fastapi import APIRouter, Request
from pydantic import BaseModel, ConfigDict, Field, StrictBool

from decart_kin.jsonable import jsonable

from ..fast_upload import ModelUpload, fast_file_job
from ..jobs import FastJobResult, JobSnapshot, Status, client_key, fast_job, fast_params
from ..state import ExplorerState
from .deps import State, get_state, job_started
from .errors import BadInput, ErrorBody

router = APIRouter(tags=["fast"])


def _params_schema() -> dict[str, Any]:
    """The JSON schema of ``params``: every FastParams name with its type, range or choices (as the server checks).

    A number may also come as text (``"inf"``, ``"1e-4"``, the CLI's form), so text is allowed beside it.
    What the schema cannot state: t_min_s < t_max_s, resolution_s >= dt_s, and the work bound
    (:data:`decart_kin.fast._params.MAX_WORK_STEPS`); those are refused with 422 naming them.
    """
    import dataclasses

    from decart_kin.fast import FastParams
    from decart_kin.fast._params import CHOICES, RANGES, SUBSTEPS_RANGE

    text = {"type": "string"}
    props: dict[str, Any] = {}
    for f in dataclasses.fields(FastParams):
        if f.name in CHOICES:
            props[f.name] = {"type": "string", "enum": list(CHOICES[f.name])}
        elif f.name in RANGES:
            lo, hi, lo_open = RANGES[f.name]
            number: dict[str, Any] = {"type": "number", ("exclusiveMinimum" if lo_open else "minimum"): lo}
            if hi != float("inf"):
                number["maximum"] = hi
            props[f.name] = {"anyOf": [number, text]}
        elif f.type == "int":
            props[f.name] = {"anyOf": [{"type": "integer", "minimum": SUBSTEPS_RANGE[0],
                                        "maximum": SUBSTEPS_RANGE[1]}, text]}
        else:
            props[f.name] = {"anyOf": [{"type": "boolean"}, {"type": "string", "enum": ["true", "false", "1", "0"]}]}
    return {"anyOf": [{"type": "object", "properties": props, "additionalProperties": False}, {"type": "null"}]}


class FastRequest(BaseModel):
    """A FAST run on the current design."""

    model_config = ConfigDict(extra="forbid")
    serial: StrictBool = Field(False, description="run on DecARt-S (the serial twin) instead of DecARt")
    params: dict[str, Any] | None = Field(
        None, description="FastParams overrides (gains, resolution, ...); the work they imply is bounded",
        examples=[{"resolution_s": 0.002}], json_schema_extra=_params_schema(),
    )
    model: ModelUpload | None = Field(
        None, description="an uploaded URDF/MJCF and its leg (as `decart fast --urdf`) instead of the current design")


class JobOut(BaseModel):
    """A FAST job as the API shows it."""

    id: str
    kind: str
    label: str
    status: Status = Field(description="queued, running, done, failed or cancelled (final: never changes again)")
    progress: float = Field(description="0..1")
    message: str
    result: dict[str, Any] | None = Field(default=None, description="FastResult.to_dict() when done")
    error: str | None = None
    elapsed_s: float


def job_out(snap: JobSnapshot) -> JobOut:
    """The JSON of a job snapshot (a FAST result becomes its ``to_dict()`` here, at the edge)."""
    result = snap["result"]
    if isinstance(result, FastJobResult):
        snap = snap | {"result": jsonable(result.to_dict())}
    return JobOut.model_validate(snap)  # timing is the scene's, not in the API's job


def _job(state: ExplorerState, job_id: str) -> JobSnapshot:
    snap = state.jobs.get(job_id)
    if snap is None:
        raise BadInput(
            "id",
            f"no FAST job {job_id[:40]!r} (finished jobs are kept for a while; start one with POST /api/fast)",
            status_code=404,
        )
    return snap




@router.post("/fast", response_model=JobOut, status_code=202, operation_id="start_fast",
             responses=job_started("GetJob", "get_fast", "CancelJob", "cancel_fast"))
def start_fast(req: FastRequest, state: State, request: Request) -> JobOut:
    """Start FAST on the current design; returns the job (poll ``GET /api/fast/{id}``).

    422 for bad or too costly parameters (the bound is named); 429 when the queue or this client's cap is full.
    """
    client = client_key("addr", request.client.host if request.client else "unknown")
    if req.model is not None:
        if req.serial:
            raise BadInput("serial", "serial applies to the current design, not to an uploaded model", status_code=422)
        upload = fast_file_job(req.model, fast_params(req.params))
        job_id = state.jobs.submit("fast", Path(req.model.filename).stem, upload, client=client)
        return job_out(_job(state, job_id))
    job = fast_job(state.design, req.serial, req.params)
    job_id = state.jobs.submit("fast", "DecARt-S" if req.serial else "DecARt", job, client=client)
    return job_out(_job(state, job_id))


_GONE = {"model": ErrorBody, "description": "the job was cancelled (DELETE): it has no result and never will"}
_FINISHED = {"model": ErrorBody, "description": "the job had already finished (done or failed): nothing to cancel"}


@router.get("/fast/{job_id}", response_model=JobOut, operation_id="get_fast", responses={410: _GONE})
def get_fast(job_id: str, state: State) -> JobOut:
    """Status, progress and (when done) the result of a FAST job; 410 once it was cancelled."""
    snap = _job(state, job_id)
    if snap["status"] == "cancelled":  # DELETE removed it as a resource: never readable again as if it lived
        raise BadInput("id", f"FAST job {job_id[:40]!r} was cancelled ({snap['message']}); it has no result",
                       status_code=410)
    return job_out(snap)


@router.delete("/fast/{job_id}", response_model=JobOut, operation_id="cancel_fast", responses={409: _FINISHED})
async def cancel_fast(job_id: str, request: Request) -> JobOut:
    """Cancel a FAST job: the answer is the cancelled job, and ``GET`` answers 410 from then on.

    A job that had finished (done or failed) is left as it is and answered 409; cancelling a cancelled
    job again answers it as before (DELETE is idempotent). Runs on the event loop (no thread-pool hop):
    :meth:`JobManager.cancel` never waits, so the answer does not queue behind other requests' work.
    """
    state = get_state(request)
    before = _job(state, job_id)
    if before["status"] in ("done", "failed"):
        raise BadInput("id", f"FAST job {job_id[:40]!r} has already finished ({before['status']}); nothing to "
                             f"cancel (read it with GET)", status_code=409)
    snap = state.jobs.cancel(job_id)
    snap = snap if snap is not None else _job(state, job_id)
    if snap["status"] in ("done", "failed"):  # it finished between the two reads
        raise BadInput("id", f"FAST job {job_id[:40]!r} has already finished ({snap['status']}); nothing to "
                             f"cancel (read it with GET)", status_code=409)
    return job_out(snap)
