"""Picklable job functions for the job tests (imported by the worker processes by module name)."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar


@dataclass(frozen=True)
class Sleep:
    """Write the worker's pid, hold ``alloc_mb`` MB, report progress, sleep ``seconds``."""

    seconds: float
    pid_file: str = ""
    alloc_mb: int = 0

    def __call__(self, progress: Callable[[float, str], None], cancel: threading.Event) -> dict:
        """Run in the worker."""
        block = b"\x01" * (self.alloc_mb * 1024 * 1024)  # written, so it is resident
        if self.pid_file:
            Path(self.pid_file).write_text(str(os.getpid()))
        t0 = time.monotonic()
        while time.monotonic() - t0 < self.seconds:
            progress((time.monotonic() - t0) / self.seconds, "sleeping")
            time.sleep(0.01)
        return {"slept_s": self.seconds, "held": len(block)}


@dataclass(frozen=True)
class Allocate:
    """Try to allocate ``mb`` MB (more than the worker may use)."""

    mb: int

    def __call__(self, progress: Callable[[float, str], None], cancel: threading.Event) -> dict:
        """Run in the worker."""
        block = bytearray(self.mb * 1024 * 1024)
        return {"held": len(block)}


@dataclass(frozen=True)
class Die:
    """End the worker process abruptly, as a crash in native code would."""

    code: int = 3

    def __call__(self, progress: Callable[[float, str], None], cancel: threading.Event) -> dict:
        """Run in the worker."""
        os._exit(self.code)


@dataclass(frozen=True)
class SleepOnce(Sleep):
    """A :class:`Sleep` whose worker is replaced after it (as an uploaded file's job's worker is)."""

    retire_worker: ClassVar[bool] = True


# -- functions run_isolated runs in a model-check process (issue 21 items 1-2) ---------------------------
def crash() -> None:
    """Die as a C++ reader does on a stack overflow (SIGSEGV)."""
    import signal

    os.kill(os.getpid(), signal.SIGSEGV)


def spin() -> None:
    """Burn CPU forever (a reader that loops)."""
    while True:
        pass


def hog(gib: float) -> int:
    """Allocate and touch ``gib`` GiB (a model that expands while it parses)."""
    block = bytearray(int(gib * 1024**3))
    block[::4096] = b"\x01" * len(block[::4096])
    return len(block)


def pid() -> int:
    """The process id of the process this runs in."""
    return os.getpid()


def nap(seconds: float) -> None:
    """Sleep without using CPU (a reader blocked on something)."""
    time.sleep(seconds)
