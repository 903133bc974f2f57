"""A per-tab animation runner: one animation at a time, stopped by a new one, by Stop, or when the tab closes."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable


class Animator:
    """Calls ``frame(t_s)`` at ``fps`` for ``duration_s`` on a thread; ``frame`` returning False stops early."""

    def __init__(self) -> None:
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    def start(
        self,
        frame: Callable[[float], bool | None],
        duration_s: float,
        fps: float = 30.0,
        done: Callable[[], None] | None = None,
    ) -> None:
        self.stop()
        stop = threading.Event()

        def run() -> None:
            t0 = time.perf_counter()
            while not stop.is_set():
                t = time.perf_counter() - t0
                if t > duration_s or frame(min(t, duration_s)) is False:
                    break
                stop.wait(1.0 / fps)
            if done is not None and not stop.is_set():
                done()

        with self._lock:
            self._stop = stop
            self._thread = threading.Thread(target=run, name="decart-animation", daemon=True)
            self._thread.start()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def stop(self, wait: bool = True) -> None:
        """Stop the animation; with ``wait`` (default) until its thread ends (never call it so under a lock
        the frame function takes: pass ``wait=False`` there)."""
        with self._lock:
            self._stop.set()
            th = self._thread
        if wait and th is not None and th is not threading.current_thread():
            th.join(timeout=1.0)
