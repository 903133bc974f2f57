"""The worker side of :mod:`app.jobs`: pre-started, pre-imported worker processes that take jobs over a pipe.

A fork server is started once and imports the library (:data:`PRELOAD`), so a worker process starts in
milliseconds with everything imported. A worker caps its own address space, then serves jobs one at a
time from a duplex pipe until the pipe closes: it receives ``("job", fn)``, answers ``("started", t)``,
``("progress", fraction, message)`` (at most every :data:`PROGRESS_EVERY_S`), then ``("done", result,
t_start, t_end, rss_bytes, cpu_s)`` or ``("failed", message, t_start, t_end, rss_bytes)``; the ``t`` are
``time.monotonic()`` stamps (one clock for every process on Linux). A job that runs out of memory ends its
worker (its heap may be damaged). The server kills a worker (SIGKILL) to cancel or time out its job and
starts another; nothing a job does reaches the server's process.
"""

from __future__ import annotations

import multiprocessing
import os
import resource
import threading
import time
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

#: Modules the fork server imports once, so that every worker has them already.
PRELOAD = ["pinocchio", "proxsuite", "mujoco", "scipy.linalg", "decart_kin.fast", "decart_kin.serial",
           "decart_kin.rods", "decart_kin.models", "decart_kin.actuators", "app.jobs._fast", "app.jobs"]
PROGRESS_EVERY_S = 0.05  #: a worker sends at most this often a progress message [s]

_ctx_lock = threading.Lock()
_ctx: Any = None


def context() -> Any:
    """The multiprocessing context of the workers (``forkserver``, preloading :data:`PRELOAD`)."""
    global _ctx
    with _ctx_lock:
        if _ctx is None:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(PRELOAD)
            _ctx = ctx
        return _ctx


@dataclass
class Worker:
    """The server's handle of one worker process: its process and its end of the job pipe."""

    process: Any
    conn: Connection
    killed: bool = False  #: SIGKILL was sent (the process is ending or gone)

    @property
    def pid(self) -> int:
        """The worker's process id."""
        return int(self.process.pid)

    def kill(self) -> None:
        """SIGKILL the worker (the system frees its memory as it exits); no-op if it has ended."""
        self.killed = True
        try:
            self.process.kill()
        except (OSError, ValueError, AttributeError):
            pass

    def close(self, timeout_s: float = 5.0) -> int | None:
        """Kill the worker, close the pipe and reap the process; returns its exit code (None if not reaped)."""
        self.kill()
        try:
            self.conn.close()
        except OSError:
            pass
        self.process.join(timeout=timeout_s)
        if self.process.exitcode is not None:  # reaped: what a killed job left in the temp dir goes now
            from ..tempdirs import remove_of

            remove_of(self.pid)
        return self.process.exitcode


def start(ctx: Any, memory_limit_bytes: int) -> Worker:
    """Start a worker process (it waits for jobs on the returned pipe)."""
    ours, theirs = ctx.Pipe(duplex=True)
    process = ctx.Process(target=serve, args=(theirs, memory_limit_bytes), daemon=True, name="decart-worker")
    try:
        process.start()
    finally:
        theirs.close()  # the child holds its own copy: EOF here means the child is gone
    return Worker(process=process, conn=ours)


def rss_bytes() -> int:
    """This process's resident set size [bytes] (0 where /proc is missing)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def _cap_address_space(memory_limit_bytes: int) -> None:
    if memory_limit_bytes <= 0:
        return
    try:
        _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        limit = memory_limit_bytes if hard == resource.RLIM_INFINITY else min(memory_limit_bytes, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    except (ValueError, OSError):
        pass


def serve(conn: Connection, memory_limit_bytes: int) -> None:
    """Entry point of a worker process: cap the address space, then run jobs until the pipe closes."""
    _cap_address_space(memory_limit_bytes)
    try:
        while True:
            try:
                message = conn.recv()
            except (EOFError, OSError):  # the server closed the pipe (or is gone): end quietly
                return
            if not (isinstance(message, tuple) and message and message[0] == "job"):
                return
            if not run_one(conn, message[1], memory_limit_bytes):
                return
    finally:
        conn.close()


def run_one(conn: Connection, fn: Any, memory_limit_bytes: int) -> bool:
    """Run one job's ``fn(progress, cancel)`` and send its outcome; False when the worker must end."""
    last = [0.0]

    def progress(fraction: float, message: str = "") -> None:
        now = time.monotonic()
        if now - last[0] >= PROGRESS_EVERY_S or fraction >= 1.0:
            last[0] = now
            conn.send(("progress", float(fraction), str(message)))

    t_start, cpu_start = time.monotonic(), time.process_time()
    conn.send(("started", t_start))
    try:
        result = fn(progress, threading.Event())
    except MemoryError:
        del fn
        conn.send(("failed", f"the job ran out of memory (a worker may use {memory_limit_bytes / 2**30:.1f} GiB)",
                   t_start, time.monotonic(), rss_bytes()))
        return False  # the heap may be damaged: this worker ends, the server starts another
    except Exception as exc:  # reported as the job's error; the server is another process
        from decart_kin.errors import DecartError

        text = str(exc) if isinstance(exc, DecartError) else f"{type(exc).__name__}: {exc}"
        conn.send(("failed", text, t_start, time.monotonic(), rss_bytes()))
        return True
    t_end = time.monotonic()
    try:
        conn.send(("done", result, t_start, t_end, rss_bytes(), time.process_time() - cpu_start))
    except OSError:  # the server is gone
        return False
    except Exception as exc:  # the result cannot be pickled: the job fails, the worker stays
        conn.send(("failed", f"the job's result could not be sent: {type(exc).__name__}: {exc}", t_start, t_end,
                   rss_bytes()))
    return True
