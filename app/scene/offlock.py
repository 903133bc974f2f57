"""Work a panel shows but a pose update need not wait for: computed off the session lock, newest request only.

The pose path (under the session lock) submits a job built from a snapshot of what it
drew: ``compute()`` (pure, no scene access) runs on this worker's thread without the lock;
its result is then shown under the lock by ``show(result)``, but only if ``current()``
still holds there (the pose or design did not move on meanwhile; a newer job is then
already queued). A newer submit replaces a job not started yet, and jobs run at most
``hz`` times a second, so a drag at 100 Hz costs a few computations, not a hundred, and
the lock is never held while they run.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .events import SessionClosed
from .session import TEXT_HZ, Session

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Job:
    """One request: compute off the lock, then show under it if still current."""

    compute: Callable[[], Any]
    show: Callable[[Any], None]
    current: Callable[[], bool]


class LatestOnly:
    """One worker thread per panel (started on the first submit) that runs the newest :class:`Job`."""

    def __init__(self, s: Session, name: str, hz: float = TEXT_HZ):
        """A worker for session ``s`` (``name`` names its thread); it stops when the session closes."""
        self.s = s
        self.name = name
        self.period_s = 1.0 / hz
        self._cond = threading.Condition()
        self._job: Job | None = None
        self._thread: threading.Thread | None = None
        self._closed = False
        self._busy = False
        self.shown = 0  #: results shown so far (for tests)
        self.dropped = 0  #: results computed for a pose that had moved on (not shown)
        s.events.subscribe(SessionClosed, lambda _: self.close())

    def submit(self, job: Job) -> None:
        """Queue ``job`` (replacing one not started yet)."""
        with self._cond:
            if self._closed:
                return
            self._job = job
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name=f"decart-{self.name}", daemon=True)
                self._thread.start()
            self._cond.notify()

    @property
    def idle(self) -> bool:
        """No job waiting (the last one submitted has run or been replaced and run)."""
        with self._cond:
            return self._job is None and not self._busy

    def _run(self) -> None:
        while True:
            with self._cond:
                while self._job is None and not self._closed:
                    self._cond.wait()
                if self._closed:
                    return
                job, self._job = self._job, None
                self._busy = True
            try:
                if job is not None:
                    self._do(job)
            except Exception:  # one bad computation must not stop the worker: the next pose tries again
                log.exception("%s: a background computation failed", self.name)
            finally:
                with self._cond:
                    self._busy = False
            time.sleep(self.period_s)

    def _do(self, job: Job) -> None:
        result = job.compute()  # no lock held: the pose path never waits for this
        with self.s.lock:
            if self.s.closed:
                return
            if job.current():
                job.show(result)
                self.shown += 1
            else:
                self.dropped += 1

    def close(self) -> None:
        """Stop the worker (a queued job is dropped)."""
        with self._cond:
            self._closed = True
            self._job = None
            self._cond.notify()
