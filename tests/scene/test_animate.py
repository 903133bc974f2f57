"""The animator keeps its frame rate: frames on a fixed clock, not a period plus each frame's own time."""

from __future__ import annotations

import threading
import time

import pytest

from app.scene.animate import Animator


class FakeClock:
    """A clock that moves only when a frame works or the animator waits (no wall-clock time in the test)."""

    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t

    def wait(self, stop: threading.Event, seconds: float) -> bool:
        self.t += max(seconds, 0.0)
        return stop.is_set()


@pytest.mark.parametrize("work_s", [0.0, 0.010, 0.030])
def test_frames_come_on_the_clock_whatever_a_frame_costs(work_s):
    """30 fps for 1 s: frames at k/30 s, the last at 1 s exactly, when a frame takes 0, 10 or 30 ms (< one period)."""
    clock = FakeClock()
    times: list[float] = []
    done = threading.Event()

    def frame(t: float) -> None:
        times.append(t)
        clock.t += work_s

    a = Animator(clock=clock, wait=clock.wait)
    a.start(frame, duration_s=1.0, fps=30.0, done=lambda _finished: done.set())
    assert done.wait(10.0)
    assert len(times) == 31 and times[-1] == 1.0  # k/30 for k = 0..30: the end is drawn, once
    assert times == pytest.approx([k / 30.0 for k in range(31)], abs=1e-9)


def test_a_frame_longer_than_the_period_does_not_make_a_burst():
    """A frame of 50 ms at 30 fps: the next frame waits a whole period after it, never 0 s."""
    clock = FakeClock()
    times: list[float] = []
    done = threading.Event()

    def frame(t: float) -> None:
        times.append(t)
        clock.t += 0.050

    a = Animator(clock=clock, wait=clock.wait)
    a.start(frame, duration_s=1.0, fps=30.0, done=lambda _finished: done.set())
    assert done.wait(10.0)
    gaps = [b - c for b, c in zip(times[1:], times[:-1], strict=False)]
    assert min(gaps) == pytest.approx(0.050 + 1 / 30.0, abs=1e-9) and max(gaps) == pytest.approx(min(gaps))


def test_stop_ends_the_animation_early():
    """Stop: the done callback says not finished, and no frame comes after it."""
    seen: list[float] = []
    finished: list[bool] = []
    done = threading.Event()
    a = Animator()
    a.start(seen.append, duration_s=30.0, fps=50.0, done=lambda f: (finished.append(f), done.set()))
    while not seen:
        time.sleep(0.01)
    a.stop(wait=True)
    assert done.wait(5.0) and finished == [False]
    n = len(seen)
    time.sleep(0.1)
    assert len(seen) == n
