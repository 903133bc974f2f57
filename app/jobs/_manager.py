"""Background jobs (FAST runs) in a pool of killable worker processes, with limits, progress and cancellation.

Shared by the REST API and every browser tab, so all access goes through one lock. A job's function is
a picklable callable ``fn(progress, cancel)`` (e.g. :class:`~app.jobs.FastJob`). It runs in one of
``workers`` worker processes (:mod:`app.jobs._worker`): started from a fork server that has the library
imported, kept between jobs (so a job pays neither a process start nor imports) and fed by one thread per
slot, which relays ``progress(fraction, message)`` and the result. Nothing a job does reaches the server's
process: cancel SIGKILLs the job's worker (it answers at once, the job reads ``cancelled`` from then on and
the system frees the process's memory as it exits), and so does the per-job time limit; the slot then
starts a fresh worker. A worker's address space is capped (:attr:`JobLimits.memory_limit_bytes`); a worker
that ran out of memory, whose resident memory grew past :attr:`JobLimits.recycle_rss_bytes`, or that ran
:attr:`JobLimits.recycle_after_jobs` jobs is replaced too.

Limits (:class:`JobLimits`): at most ``workers`` jobs run at once, ``max_queued`` wait, one client (a
browser tab or an API address) has at most ``max_per_client`` jobs queued or running, and the ``keep``
most recent finished jobs are kept: the table never holds more than ``workers + max_queued + keep`` jobs.
A refused submission raises :class:`JobRefused` (answered 429 with a JSON message).
"""

from __future__ import annotations

import itertools
import logging
import queue
import threading
import time
import uuid
from collections import OrderedDict, deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from . import _worker as job_worker
from ._fast import FastJob, FastJobResult, fast_job, fast_params
from ._types import FINISHED, Job, JobFn, JobLimits, JobRefused, JobSnapshot, Status, client_key

log = logging.getLogger("decart.jobs")


@dataclass
class _Slot:
    """One place a job runs: a worker process (pre-started, reused) and the thread that feeds it."""

    index: int
    worker: job_worker.Worker | None = None
    jobs_run: int = 0
    busy: bool = False  #: a job was taken from the queue and has not ended yet


class JobManager:
    """Runs jobs in a pool of worker processes within :class:`JobLimits`; see the module docstring."""

    def __init__(self, workers: int = 2, keep: int = 200, limits: JobLimits | None = None):
        """Start the pool's threads; the worker processes start on :meth:`prestart` or the first submission."""
        self.limits = limits or JobLimits(workers=workers, keep=keep)
        self._ctx = job_worker.context()
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._queue: deque[str] = deque()
        self._closed = False
        self._warm = False  #: keep a started worker in every slot (after prestart() or the first job)
        self._seq = itertools.count()
        self._listeners: dict[str, list[Callable[[JobSnapshot], None]]] = {}
        self._notices: queue.SimpleQueue[tuple[list[Callable[[JobSnapshot], None]], JobSnapshot] | None] = \
            queue.SimpleQueue()  #: cancel's listener calls, made by a thread of their own (cancel never waits)
        self._slots = [_Slot(k) for k in range(max(1, self.limits.workers))]
        self._threads = [threading.Thread(target=self._serve, args=(slot,), name=f"decart-jobs-{slot.index}",
                                          daemon=True) for slot in self._slots]
        self._threads.append(threading.Thread(target=self._deliver, name="decart-jobs-notices", daemon=True))
        for t in self._threads:
            t.start()

    def _deliver(self) -> None:
        """Call the listeners of cancelled jobs, in order, until shutdown."""
        while (item := self._notices.get()) is not None:
            self._call(*item)

    def prestart(self) -> None:
        """Start the worker processes now (in the background), so the first job does not wait for one."""
        with self._lock:
            if self.limits.reuse_workers and not self._warm:
                self._warm = True
                self._wake.notify_all()

    def worker_pids(self) -> list[int]:
        """The process ids of the started workers that take jobs (not those killed and not yet replaced)."""
        with self._lock:
            return [s.worker.pid for s in self._slots if s.worker is not None and not s.worker.killed]

    # -- submitting ---------------------------------------------------------------------------------
    def submit(self, kind: str, label: str, fn: JobFn, on_change: Callable[[JobSnapshot], None] | None = None,
               client: str = "api") -> str:
        """Queue ``fn``; returns the job id. Raises :class:`JobRefused` when a cap is reached."""
        lim = self.limits
        with self._lock:
            if self._closed:
                raise JobRefused("the job manager is shut down", 0)
            if len(self._queue) >= lim.max_queued:
                running = sum(sl.busy for sl in self._slots)
                raise JobRefused(
                    f"the job queue is full ({len(self._queue)} jobs waiting, {running} running; "
                    f"at most {lim.max_queued} may wait): try again when one has finished", lim.max_queued)
            mine = sum(1 for j in self._jobs.values() if j.client == client and not j.finished)
            if mine >= lim.max_per_client:
                raise JobRefused(
                    f"{client} already has {mine} jobs queued or running (at most {lim.max_per_client} per "
                    "client): cancel one or wait for it", lim.max_per_client)
            job = Job(id=uuid.uuid4().hex[:12], kind=kind, label=label, client=client, fn=fn, seq=next(self._seq))
            job.stamps["submitted"] = time.monotonic()
            self._jobs[job.id] = job
            if on_change is not None:
                self._listeners[job.id] = [on_change]
            self._queue.append(job.id)
            self._warm = self._warm or lim.reuse_workers
            self._prune()
            self._wake.notify_all()
        return job.id

    def _prune(self) -> None:
        """Drop the oldest finished jobs beyond ``keep`` (under the lock)."""
        finished = sum(1 for j in self._jobs.values() if j.finished)
        if finished <= self.limits.keep:
            return
        for job_id in [k for k, j in self._jobs.items() if j.finished][: finished - self.limits.keep]:
            self._jobs.pop(job_id)
            self._listeners.pop(job_id, None)

    # -- running ------------------------------------------------------------------------------------
    def _serve(self, slot: _Slot) -> None:
        """One slot's thread: keep a worker started (when warm), hand it queued jobs, relay their messages."""
        while True:
            with self._lock:
                while not self._closed and not self._queue and not (slot.worker is None and self._warm):
                    self._wake.wait()
                if self._closed:
                    break
                job = self._jobs[self._queue.popleft()] if self._queue else None
                if job is not None:
                    slot.busy = True
                    job.status, job.message, job.started_s = "running", "starting", time.time()
            if job is not None:
                self._notify(job)
            if slot.worker is None and not self._start_worker(slot, job):
                continue
            if job is not None:
                try:
                    self._run(slot, job)
                except Exception as exc:  # never lose the slot: the job fails, the worker is replaced
                    log.exception("job %s: the pool's bookkeeping failed", job.id)
                    self._discard(slot)
                    self._finish(slot, job, "failed", error=f"the job failed in the pool: {type(exc).__name__}")
        with self._lock:
            worker, slot.worker = slot.worker, None
        if worker is not None:
            worker.close()

    def _start_worker(self, slot: _Slot, job: Job | None) -> bool:
        """Start the slot's worker (outside the lock); False (and the job failed) when it cannot start."""
        try:
            worker = job_worker.start(self._ctx, self.limits.memory_limit_bytes)
        except Exception as exc:  # the server stays up: the job fails, the next one tries again
            log.exception("starting a job worker failed")
            if job is not None:
                self._finish(slot, job, "failed", error=f"the job could not start: {type(exc).__name__}: {exc}")
            else:
                time.sleep(1.0)  # an idle slot retries later, not in a tight loop
            return False
        with self._lock:
            slot.worker, slot.jobs_run = worker, 0
            if self._closed:
                slot.worker = None
        if slot.worker is None:
            worker.close()
            return False
        return True

    def _run(self, slot: _Slot, job: Job) -> None:
        """Send ``job`` to the slot's worker and relay its messages until it ends, is cancelled or times out."""
        outcome: tuple[Status, dict[str, Any]] | None = None
        for attempt in range(2):  # a worker that died while idle is replaced once: the job never started there
            if attempt:
                self._discard(slot)
                if not self._start_worker(slot, job):
                    return  # the job failed (no worker could start)
            worker = slot.worker
            if worker is None:  # shut down meanwhile
                self._finish(slot, job, "failed", error="the job manager is shut down")
                return
            with self._lock:
                if job.finished:  # cancelled while its worker was starting: the worker stays for the next job
                    slot.busy = False
                    self._wake.notify_all()
                    return
                job.worker = worker
                job.stamps["sent"] = time.monotonic()
            try:
                worker.conn.send(("job", job.fn))
            except (OSError, EOFError):
                continue
            except Exception as exc:  # e.g. a function that cannot be pickled: the job fails, not the server
                self._finish(slot, job, "failed", error=f"the job could not start: {type(exc).__name__}: {exc}")
                return
            outcome = self._relay(worker, job)
            break
        slot.jobs_run += 1
        if outcome is None:  # killed (cancel) or died: reap it first, for its exit code
            code = self._discard(slot)
            self._finish(slot, job, "failed", error=f"the worker process ended without a result (exit code {code}"
                                              f"{': out of memory?' if code in (-9, 137) else ''})")
            return
        retire = self._retire(slot, job, outcome)
        self._finish(slot, job, outcome[0], **outcome[1])  # the result first; a retired worker is reaped after
        if retire:
            self._discard(slot)

    def _relay(self, worker: job_worker.Worker, job: Job) -> tuple[Status, dict[str, Any]] | None:
        """A job's messages into the job, until its outcome (None: the worker ended or was killed)."""
        deadline = time.monotonic() + self.limits.time_limit_s
        conn = worker.conn
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                worker.kill()
                return ("failed", {"error": f"the job exceeded its time limit of {self.limits.time_limit_s:g} s "
                                            "and was stopped", "retire": True})
            try:
                if not conn.poll(min(remaining, 1.0)):
                    continue
                kind, *payload = conn.recv()
            except (EOFError, OSError):  # the process ended (killed, or died)
                return None
            except Exception as exc:  # a message that cannot be read here (e.g. unpicklable): not the server's end
                worker.kill()
                return ("failed", {"error": f"the job's message could not be read: {type(exc).__name__}: {exc}",
                                   "retire": True})
            if kind == "started":
                self._stamp(job, started=float(payload[0]))
            elif kind == "progress":
                self._set(job, progress=max(0.0, min(1.0, float(payload[0]))), message=str(payload[1] or "running"))
            elif kind in ("done", "failed"):
                self._stamp(job, ended=float(payload[2]), received=time.monotonic())
                rss = int(payload[3])
                if len(payload) > 4:
                    self._stamp(job, cpu=float(payload[4]))
                if kind == "done":
                    return ("done", {"result": payload[0], "progress": 1.0, "message": "done", "rss": rss})
                return ("failed", {"error": str(payload[0]), "rss": rss})

    def _retire(self, slot: _Slot, job: Job, outcome: tuple[Status, dict[str, Any]]) -> bool:
        """Whether the slot's worker is retired after ``job`` (and why), instead of taking the next job."""
        extra = outcome[1]
        rss = extra.pop("rss", 0)
        if extra.pop("retire", False) or job.finished or not self.limits.reuse_workers:
            return True  # timed out, cancelled meanwhile (killed), or one process per job
        if "out of memory" in str(extra.get("error", "")):
            return True  # the worker ends itself after a MemoryError
        if rss > self.limits.recycle_rss_bytes or slot.jobs_run >= self.limits.recycle_after_jobs:
            return True  # its heap grew (fragmentation): a fresh worker gives the memory back
        return bool(getattr(job.fn, "retire_worker", False))  # e.g. a job that parsed an uploaded file

    def _discard(self, slot: _Slot) -> int | None:
        """Kill and reap the slot's worker (a warm slot starts another); returns its exit code."""
        with self._lock:
            worker, slot.worker = slot.worker, None
            self._wake.notify_all()
        return None if worker is None else worker.close()

    def _stamp(self, job: Job, **stamps: float) -> None:
        with self._lock:
            job.stamps.update(stamps)

    def _finish(self, slot: _Slot, job: Job, status: Status, **changes: Any) -> None:
        """End ``job`` on ``slot`` (the slot is free again; a job already final keeps its status)."""
        with self._lock:
            slot.busy = False
            self._wake.notify_all()
            job.worker = None
            if job.finished:  # cancelled meanwhile: a final status never changes
                return
            job.status, job.finished_s = status, time.time()
            job.message = changes.pop("message", status)
            for k, v in changes.items():
                setattr(job, k, v)
            snap, listeners = job.snapshot(), list(self._listeners.get(job.id, ()))
            self._prune()
        self._call(listeners, snap)

    def _set(self, job: Job, **changes: Any) -> None:
        with self._lock:
            if job.finished:
                return
            for k, v in changes.items():
                setattr(job, k, v)
        self._notify(job)

    def _notify(self, job: Job) -> None:
        with self._lock:
            snap = job.snapshot()
            listeners = list(self._listeners.get(job.id, ()))
        self._call(listeners, snap)

    @staticmethod
    def _call(listeners: list[Callable[[JobSnapshot], None]], snap: JobSnapshot) -> None:
        for cb in listeners:
            try:
                cb(snap)
            except Exception:  # a closed browser tab must not stop the job's bookkeeping
                log.debug("a job listener failed", exc_info=True)

    # -- reading and cancelling ---------------------------------------------------------------------
    def get(self, job_id: str) -> JobSnapshot | None:
        """A snapshot of the job, or None when it is unknown (or pruned)."""
        with self._lock:
            job = self._jobs.get(job_id)
            return None if job is None else job.snapshot()

    def counts(self) -> dict[str, int]:
        """How many jobs the table holds in each status."""
        with self._lock:
            out: dict[str, int] = dict.fromkeys(("queued", "running", *FINISHED), 0)
            for j in self._jobs.values():
                out[j.status] += 1
            return out

    def cancel(self, job_id: str) -> JobSnapshot | None:
        """Cancel a job: it reads ``cancelled`` at once; a running job's worker is SIGKILLed. None when unknown.

        Answers without waiting for anything (safe on an event loop): the killed process's memory is freed
        by the system as it exits, the slot's thread reaps it and starts the next worker, and the job's
        listeners hear of the cancel from the manager's notice thread.
        """
        with self._lock:
            job = self._jobs.get(job_id)
            if job is None:
                return None
            if job.finished:
                return job.snapshot()
            if job.status == "queued":
                self._queue.remove(job.id)
                message = "cancelled before it started"
            else:
                message = "cancelled"
            job.status, job.message, job.finished_s = "cancelled", message, time.time()
            worker, job.worker = job.worker, None
            if worker is not None:
                worker.kill()
            snap, listeners = job.snapshot(), list(self._listeners.get(job.id, ()))
            self._prune()
        if listeners:
            self._notices.put((listeners, snap))
        return snap

    def wait(self, job_id: str, timeout_s: float = 60.0) -> JobSnapshot | None:
        """Block until the job finishes (for tests and scripts)."""
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            snap = self.get(job_id)
            if snap is None or snap["status"] in FINISHED:
                return snap
            time.sleep(0.02)
        return self.get(job_id)

    def shutdown(self) -> None:
        """Cancel every job, end every worker and stop the pool's threads."""
        with self._lock:
            ids = [k for k, j in self._jobs.items() if not j.finished]
        for job_id in ids:
            self.cancel(job_id)
        with self._lock:
            self._closed = True
            self._wake.notify_all()
            workers = [s.worker for s in self._slots if s.worker is not None]
        for w in workers:
            w.kill()
        self._notices.put(None)
        for t in self._threads:
            t.join(timeout=5.0)


__all__ = [
    "FINISHED", "FastJob", "FastJobResult", "Job", "JobFn", "JobLimits", "JobManager", "JobRefused", "Status",
    "client_key", "fast_job", "fast_params",
]
