"""Where a study's batches run: a local process pool (default), an embedded Dask LocalCluster or a cluster.

All three offer the same small interface (:class:`Backend`).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable
from typing import Any, Literal, Protocol

from ..errors import InvalidInput
from .scheduler_probe import probe_scheduler, timeouts

BackendKind = Literal["pool", "local_cluster", "scheduler"]
#: Most workers of a local pool or an embedded LocalCluster.
MAX_WORKERS = 64


class Backend(Protocol):
    """Runs functions on workers and hands back futures (``.result()``, ``.cancel()``)."""

    kind: BackendKind
    workers: int

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        """Schedule ``fn(*args)`` on a worker."""

    def wait_first(self, futures: Iterable[Any], timeout_s: float | None = None) -> tuple[set[Any], set[Any]]:
        """Block until at least one future is done (or ``timeout_s`` passed): (done, not done)."""

    def close(self) -> None:
        """Stop the workers this backend started (a remote cluster is left running)."""


PARENT_POLL_S = 0.5  #: how often a pool worker checks that the process that started it is still alive [s]


def _worker_init() -> None:
    # Ctrl-C is handled by the coordinator, which cancels and shuts the pool down cleanly.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # A worker holds both ends of its own call-queue pipe, so it never reads end-of-file when the coordinator
    # dies without shutting the pool down (kill -9, a server stopped while a study runs): it would sleep on as
    # an orphan holding its memory. It exits as soon as it is re-parented instead.
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


class LocalPool:
    """A ``concurrent.futures`` process pool (spawned workers, Ctrl-C ignored in them, gone with their parent)."""

    kind: BackendKind = "pool"

    def __init__(self, workers: int | None = None):
        """Start ``workers`` processes (default: the CPU count)."""
        n = workers if workers is not None else (os.cpu_count() or 1)
        _check_workers(n, "--jobs")
        self.workers = n
        self._pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                            initializer=_worker_init)

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        """Schedule ``fn(*args)``."""
        return self._pool.submit(fn, *args)

    def wait_first(self, futures: Iterable[Any], timeout_s: float | None = None) -> tuple[set[Any], set[Any]]:
        """(done, not done) once one is done or ``timeout_s`` passed."""
        done, pending = cf.wait(list(futures), timeout=timeout_s, return_when=cf.FIRST_COMPLETED)
        return set(done), set(pending)

    def close(self) -> None:
        """Cancel queued work and stop the processes."""
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskBackend:
    """A ``dask.distributed`` client: of an embedded ``LocalCluster`` (``workers``) or of ``address``."""

    def __init__(self, address: str | None = None, workers: int | None = None,
                 connect_timeout_s: float | None = None, handshake_timeout_s: float | None = None):
        """Connect to ``address`` or start a LocalCluster of ``workers`` single-threaded processes.

        An address is probed first (:func:`~decart_kin.study.scheduler_probe.probe_scheduler`: tcp:// only,
        connect and handshake bounded by the two timeouts [s], by default the probe module's).
        """
        from distributed import Client, LocalCluster

        self._cluster = None
        if address is not None:
            self.kind: BackendKind = "scheduler"
            connect_s, handshake_s = timeouts(connect_timeout_s, handshake_timeout_s)
            url = probe_scheduler(address, connect_s, handshake_s).url
            try:
                self.client = _bounded_client(url, connect_s + handshake_s)
            except (OSError, TimeoutError, ValueError, TypeError, MemoryError) as exc:
                raise InvalidInput(f"--scheduler {address[:100]!r}: cannot connect to a Dask scheduler there "
                                   f"({type(exc).__name__}: {str(exc)[:200]}); give tcp://HOST:PORT of a running "
                                   "`dask scheduler`") from None
            self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))
        else:
            n = 1 if workers is None else workers
            _check_workers(n, "--workers")
            self.kind = "local_cluster"
            self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                         dashboard_address=None, silence_logs=40)
            self.client = Client(self._cluster)
            self.workers = n

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        """Schedule ``fn(*args)`` (never deduplicated: ``pure=False``)."""
        return self.client.submit(fn, *args, pure=False)

    def wait_first(self, futures: Iterable[Any], timeout_s: float | None = None) -> tuple[set[Any], set[Any]]:
        """(done, not done) once one is done or ``timeout_s`` passed."""
        from distributed import wait

        futures = list(futures)
        try:
            res = wait(futures, timeout=timeout_s, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return set(), set(futures)
        return set(res.done), set(res.not_done)

    def close(self) -> None:
        """Close the client, and the embedded cluster if this backend started it."""
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def _bounded_client(url: str, timeout_s: float) -> Any:
    """``distributed.Client(url)`` within ``timeout_s`` (+1 s) in all: Dask bounds the connect, not the handshake.

    The probe has already seen a handshake on its own connection; this bounds the client's, so a scheduler
    that answers once and then stays silent cannot hang the command (the stuck thread is a daemon).
    """
    from distributed import Client

    box: dict[str, Any] = {}

    def connect() -> None:
        try:
            box["client"] = Client(url, timeout=f"{timeout_s}s")
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread as it is
            box["error"] = exc

    t = threading.Thread(target=connect, name="dask-connect", daemon=True)
    t.start()
    t.join(timeout_s + 1.0)
    if t.is_alive():
        raise TimeoutError(f"no complete Dask handshake within {timeout_s:g} s")
    if "error" in box:
        raise box["error"]
    return box["client"]


def _check_workers(n: int, flag: str) -> None:
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_WORKERS:
        raise InvalidInput(f"{flag} {n!r}: out of range; valid range [1, {MAX_WORKERS}]")


def make_backend(scheduler: str | None = None, workers: int | None = None, jobs: int | None = None) -> Backend:
    """``--scheduler ADDRESS`` > ``--workers N`` (LocalCluster) > the local process pool (``--jobs N``)."""
    if scheduler is not None and workers is not None:
        raise InvalidInput("--scheduler and --workers exclude each other (a remote cluster brings its own workers)")
    if scheduler is not None:
        return DaskBackend(address=scheduler)
    if workers is not None:
        return DaskBackend(workers=workers)
    return LocalPool(jobs)
