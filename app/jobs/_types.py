"""The records of :mod:`app.jobs`: a job's status, its limits, a refusal, and the job itself.

A :class:`Job` is read through :meth:`Job.snapshot` (a copy taken under the manager's lock), which
carries ``timing``: where the job's time went (dispatch, compute in the worker, delivery of the outcome).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, TypedDict

from decart_kin.errors import DecartError

from . import _worker as job_worker

Status = Literal["queued", "running", "done", "failed", "cancelled"]
FINISHED: tuple[Status, ...] = ("done", "failed", "cancelled")
Progress = Callable[[float, str], None]
#: A job's function: picklable, called in the worker as ``fn(progress, cancel)``.
JobFn = Callable[[Progress, threading.Event], Any]


@dataclass(frozen=True)
class JobLimits:
    """Bounds of a :class:`JobManager` (defaults suit a 2-core machine)."""

    workers: int = 2  #: jobs running at once (one process each)
    max_queued: int = 16  #: jobs waiting for a worker
    max_per_client: int = 4  #: jobs queued or running per client (browser tab or API address)
    keep: int = 200  #: finished jobs kept for reading
    time_limit_s: float = 300.0  #: a running job is killed after this long [s]
    memory_limit_bytes: int = 3 * 1024**3  #: address space of a worker process [bytes]
    #: keep workers between jobs (pre-started, imports and caches warm); False: a new process per job
    reuse_workers: bool = True
    recycle_rss_bytes: int = 768 * 1024**2  #: a worker whose resident memory grew past this is replaced [bytes]
    recycle_after_jobs: int = 500  #: a worker is replaced after this many jobs


class JobRefused(DecartError):
    """A job was not accepted: the queue or the client's cap is full (HTTP 429).

    Attributes:
        status_code: 429. field: ``"job"``. limit: the cap that was reached.
    """

    def __init__(self, message: str, limit: int):
        self.status_code = 429
        self.field = "job"
        self.limit = limit
        super().__init__(message)


@dataclass
class Job:
    """One background run; read it through :meth:`snapshot` (a copy taken under the manager's lock)."""

    id: str
    kind: str
    label: str
    client: str
    fn: JobFn = field(repr=False)
    status: Status = "queued"
    progress: float = 0.0
    message: str = "queued"
    result: Any = None  #: what the job's function returned (a typed result, e.g. FastJobResult)
    error: str | None = None
    created_s: float = field(default_factory=time.time)
    started_s: float | None = None
    finished_s: float | None = None
    seq: int = 0
    worker: job_worker.Worker | None = field(default=None, repr=False)  #: the worker running it, while it runs
    #: ``time.monotonic()`` stamps: submitted, sent to a worker, started and ended there, outcome received
    stamps: dict[str, float] = field(default_factory=dict, repr=False)

    def snapshot(self) -> JobSnapshot:
        """The job's public fields (no worker, no function), with ``timing``: where its time went [s]."""
        return {
            "id": self.id,
            "kind": self.kind,
            "label": self.label,
            "status": self.status,
            "progress": self.progress,
            "message": self.message,
            "result": self.result,
            "error": self.error,
            "elapsed_s": (self.finished_s or time.time()) - self.created_s,
            "timing": self.timing(),
        }

    def timing(self) -> dict[str, float]:
        """Durations known so far [s].

        ``dispatch_s``: submitted to running in a worker; ``compute_s``: in the worker (``compute_cpu_s``: the
        worker's CPU time of it); ``delivery_s``: the worker's end to its outcome read by the server.
        """
        st, out = self.stamps, {}
        for name, a, b in (("dispatch_s", "submitted", "started"), ("compute_s", "started", "ended"),
                           ("delivery_s", "ended", "received")):
            if a in st and b in st:
                out[name] = st[b] - st[a]
        if "cpu" in st:
            out["compute_cpu_s"] = st["cpu"]
        return out

    @property
    def finished(self) -> bool:
        """Whether the job is done, failed or cancelled (its status never changes again)."""
        return self.status in FINISHED


class JobSnapshot(TypedDict):
    """What :meth:`Job.snapshot` reports of a job (the API's ``JobOut`` and every tab's listener read it)."""

    id: str
    kind: str
    label: str
    status: Status
    progress: float
    message: str
    result: Any
    error: str | None
    elapsed_s: float
    timing: dict[str, float]


def client_key(kind: Literal["tab", "addr"], value: object) -> str:
    """The per-client cap's key of a browser tab (``tab:<id>``) or an API address (``addr:<host>``)."""
    return f"{kind}:{value}"


__all__ = ["FINISHED", "Job", "JobFn", "JobLimits", "JobRefused", "Progress", "Status", "client_key"]
