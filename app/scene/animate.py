"""The animation runner of a session: one animation at a time on a thread, stopped by a new one or by Stop."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable


class Animator:
    """Calls ``frame(t_s)`` at ``fps`` for ``duration_s`` on a thread; ``frame`` returning False stops early.

    :meth:`start` stops the running animation first (without waiting for its thread,
    so it may be called from a frame or under a lock the frames take); callers that
    must not see a stray frame of the old animation guard their frames themselves
    (the session does, with a generation number).
    """

    def __init__(
        self,
        clock: Callable[[], float] = time.perf_counter,
        wait: Callable[[threading.Event, float], object] = threading.Event.wait,
    ) -> None:
        """An idle animator; ``clock`` [s] and ``wait(stop, seconds)`` are the real ones unless a test fakes them."""
        self._clock = clock
        self._wait = wait
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    def start(
        self,
        frame: Callable[[float], bool | None],
        duration_s: float,
        fps: float = 30.0,
        done: Callable[[bool], None] | None = None,
    ) -> None:
        """Run ``frame`` on a new thread; ``done(finished)`` runs at the end (finished False when stopped)."""
        stop = threading.Event()

        def run() -> None:
            clock, wait = self._clock, self._wait
            t0 = clock()
            tick = t0
            finished = True
            while not stop.is_set():
                t = clock() - t0
                last = t >= duration_s - 1e-9  # the end is drawn once, at duration_s exactly
                if frame(duration_s if last else t) is False:
                    finished = False
                    break
                if last:
                    break
                # frames on a fixed clock (a frame's own time is not added to the period); when a frame
                # overran its tick, the next one waits a whole period rather than bursting to catch up
                tick += 1.0 / fps
                now = clock()
                if tick < now:
                    tick = now + 1.0 / fps
                wait(stop, tick - now)
            if stop.is_set():
                finished = False
            if done is not None:
                done(finished)

        with self._lock:
            self._stop.set()
            self._stop = stop
            self._thread = threading.Thread(target=run, name="decart-animation", daemon=True)
            self._thread.start()

    @property
    def running(self) -> bool:
        """Whether an animation thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def stop(self, wait: bool = False) -> None:
        """Stop the animation; with ``wait`` until its thread ends (never so under a lock its frames take)."""
        with self._lock:
            self._stop.set()
            th = self._thread
        if wait and th is not None and th is not threading.current_thread():
            th.join(timeout=1.0)
