"""Untrusted model files are parsed and checked outside the server's process, in a short-lived, capped process.

The C++ readers behind FAST (urdfdom through Pinocchio, MuJoCo's MjSpec) can crash (a stack overflow on a
deep tree), loop or allocate gigabytes on a hostile file, and memory a parser took is kept by the process
afterwards. So the server never parses an uploaded model itself: :func:`run_isolated` runs the check in a
fresh process (forked from the job workers' fork server, :func:`app.jobs._worker.context`, which has the
library imported) with

* its address space capped at :data:`PARSE_MEMORY_BYTES` (``RLIMIT_AS``),
* its CPU time capped at :data:`PARSE_CPU_S` (``RLIMIT_CPU``), and a wall-clock limit of :data:`PARSE_WALL_S`,
* at most :data:`MAX_PARALLEL` such processes at once (others wait up to :data:`GATE_WAIT_S`, then 429),

and the file has passed :func:`decart_kin.model_prescan.prescan` (with ``uploaded=True``) in the server
first, so a C++ reader never sees a tree deeper or larger than the stated bounds. A process that crashed,
ran out of time or of memory becomes an :class:`~decart_kin.errors.InvalidModelFile` (422) naming the bound;
the server's process is untouched, and the child's memory goes back to the system as it exits.
"""

from __future__ import annotations

import resource
import signal
import threading
from collections.abc import Callable
from typing import Any, Final

from decart_kin.errors import DecartError, InvalidModelFile

from .jobs import JobRefused
from .jobs import _worker as job_worker

PARSE_MEMORY_BYTES: Final = 2 * 1024**3  #: address space of a parsing process [bytes] (the libraries: ~0.9 GiB)
PARSE_CPU_S: Final = 20  #: CPU time of a parsing process [s] (a peer model: < 1 s)
PARSE_WALL_S: Final = 40.0  #: wall-clock time of a parsing process [s]
MAX_PARALLEL: Final = 2  #: parsing processes at once
GATE_WAIT_S: Final = 20.0  #: how long a parse waits for a free place [s]

_gate = threading.BoundedSemaphore(MAX_PARALLEL)


def _limit(memory_bytes: int, cpu_s: int) -> None:
    for which, value in ((resource.RLIMIT_AS, memory_bytes), (resource.RLIMIT_CPU, cpu_s)):
        _soft, hard = resource.getrlimit(which)
        soft = value if hard == resource.RLIM_INFINITY else min(value, hard)
        resource.setrlimit(which, (soft, hard))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # a crash leaves no core file behind


def _child(conn: Any, fn: Callable[..., Any], args: tuple, memory_bytes: int, cpu_s: int) -> None:
    """Entry point of a parsing process: cap itself, run ``fn(*args)``, send ("ok", value) or why not."""
    try:
        _limit(memory_bytes, cpu_s)
        try:
            conn.send(("ok", fn(*args)))
        except MemoryError:
            conn.send(("memory", ""))
        except DecartError as exc:
            conn.send(("refused", str(exc)[:4000]))
        except Exception as exc:  # noqa: BLE001 - any other failure of a reader on a hostile file is a refusal
            conn.send(("error", f"{type(exc).__name__}: {str(exc)[:500]}"))
    finally:
        conn.close()


def _died(source: str, exitcode: int | None) -> InvalidModelFile:
    sig = -exitcode if exitcode is not None and exitcode < 0 else None
    if sig in (signal.SIGXCPU, signal.SIGKILL):
        return InvalidModelFile(f"{source}: reading the model used more than {PARSE_CPU_S} s of CPU time "
                                f"(the limit of a model check); it is refused")
    if sig is not None:
        return InvalidModelFile(f"{source}: the model reader crashed on this file ({signal.Signals(sig).name}); "
                                f"it is refused (the server is unaffected)")
    return InvalidModelFile(f"{source}: the model check ended without an answer (exit status {exitcode}); "
                            f"it is refused")


def run_isolated(fn: Callable[..., Any], *args: Any, source: str = "the model") -> Any:
    """``fn(*args)`` computed in a capped process of its own (see the module docstring); returns its value.

    ``fn`` and ``args`` must be picklable and the value small. A library refusal in the child is raised
    again here as :class:`InvalidModelFile` with its message; a crash, the CPU or memory cap or the wall
    clock gives one that names the bound. :class:`JobRefused` (429) when no place frees in time.
    """
    if not _gate.acquire(timeout=GATE_WAIT_S):
        raise JobRefused(f"{MAX_PARALLEL} model checks are running; try again in a moment", MAX_PARALLEL)
    try:
        ctx = job_worker.context()
        ours, theirs = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_child, args=(theirs, fn, args, PARSE_MEMORY_BYTES, PARSE_CPU_S),
                           daemon=True, name="decart-model-check")
        proc.start()
        theirs.close()
        try:
            if not ours.poll(PARSE_WALL_S):
                proc.kill()
                raise InvalidModelFile(f"{source}: reading the model took longer than {PARSE_WALL_S:g} s (the "
                                       f"limit of a model check); it is refused")
            try:
                kind, value = ours.recv()
            except (EOFError, OSError):
                proc.join(5.0)
                raise _died(source, proc.exitcode) from None
        finally:
            ours.close()
            if proc.is_alive():
                proc.join(2.0)
            if proc.is_alive():
                proc.kill()
            proc.join(5.0)
    finally:
        _gate.release()
    if kind == "ok":
        return value
    if kind == "memory":
        raise InvalidModelFile(f"{source}: reading the model needs more than {PARSE_MEMORY_BYTES / 2**30:g} GiB "
                               f"of memory (the limit of a model check); it is refused")
    if kind == "refused":
        raise InvalidModelFile(value)
    raise InvalidModelFile(f"{source}: the model reader failed on this file: {value}")


__all__ = ["GATE_WAIT_S", "MAX_PARALLEL", "PARSE_CPU_S", "PARSE_MEMORY_BYTES", "PARSE_WALL_S", "run_isolated"]
