"""The live walk's worker process: one :func:`decart_kin.walk._simulate` run, its frames through a queue.

The simulation's CPU work never runs in the server's process (it would stall every other tab's
callbacks): :class:`WalkProcess` starts a *spawned* process (:data:`CONTEXT`) that builds the robot,
writes its compiled MuJoCo plant to a temporary ``.mjb`` file for the tab's drawing, then walks,
sending about 30 frames per simulated second on a bounded queue (a frame the tab has not taken yet
is dropped, never queued without bound). Commands (speed, push, stop) go the other way on a pipe,
which the simulation polls at every control step through its ``live`` hook (a ``poll()`` of the pipe:
microseconds). When the machine is faster than real time the worker sleeps to hold real time.

The worker dies on every exit path: a stop command or a closed pipe ends the run; the parent
kills it (SIGKILL) if it does not end within :data:`STOP_GRACE_S`; it ends itself when its parent
process is gone (a watchdog thread compares ``os.getppid()``); its run is bounded in simulated time
(:data:`MAX_LIVE_S`), wall time (:data:`MAX_WALL_S`, the parent kills it) and address space
(:data:`MEMORY_LIMIT_BYTES`). At most :data:`MAX_WALK_PROCESSES` run at once in the server.
"""

from __future__ import annotations

import inspect
import math
import multiprocessing
import os
import queue
import tempfile
import threading
import time
from dataclasses import dataclass
from typing import Any, Final

#: spawn: a fresh interpreter (no copy of the server's threads and locks, as fork would make).
CONTEXT: Final = multiprocessing.get_context("spawn")
#: Most walking processes at once in the server, over every tab (a tab's DecARt-S beside is a second one).
MAX_WALK_PROCESSES: Final = 3
#: Longest live walk [s of simulated time].
MAX_LIVE_S: Final = 60.0
#: A worker still running this long after its start is killed [s of wall time] (MAX_LIVE_S at RTF 0.1).
MAX_WALL_S: Final = 600.0
#: Address space of a worker [bytes] (as the FAST job workers: Pinocchio, MuJoCo and proxsuite fit in it).
MEMORY_LIMIT_BYTES: Final = 3 * 1024**3
#: A worker asked to stop is killed if it has not ended after this long [s].
STOP_GRACE_S: Final = 2.0
#: The simulation makes a frame every this much simulated time [s]: at this machine's RTF of ~0.2 that is ~24
#: frames per wall second (the fixed 1/30 s of a recorded walk would give 6); see SEND_PERIOD_S for fast machines.
FRAME_PERIOD_S: Final = 1.0 / 120.0
#: The worker sends at most one frame per this much wall time [s] (30 frames/s to the browser).
SEND_PERIOD_S: Final = 1.0 / 30.0
#: Frames the queue holds before the worker drops new ones (about a second of walking).
QUEUE_FRAMES: Final = 32

_slots_lock = threading.Lock()
_running: set[int] = set()  # ids of WalkProcess objects holding a slot


class WalkRefused(Exception):
    """No live walk can start now (the server's limit of walking processes is reached)."""


@dataclass(frozen=True)
class WalkRequest:
    """What one worker walks: the robot (its :class:`~decart_kin.walk.config.RobotRef` fields) and the run.

    Attributes:
        robot: ``decart`` or ``decart_s``.
        design_toml: the tab's design (TOML text).
        speed_mps: commanded speed at the start [m/s].
        duration_s: simulated time of the run [s] (at most :data:`MAX_LIVE_S`).
        seed: the run's seed (terrain, nothing else is random).
        terrain: ``flat`` or ``rough:H`` (as ``decart walk --terrain``).
        record: keep the trajectory (sent back with the result, for replay).
        real_time: hold the simulation to real time when the machine is faster than that.
    """

    robot: str
    design_toml: str
    speed_mps: float
    duration_s: float
    seed: int = 0
    terrain: str = "flat"
    record: bool = True
    real_time: bool = True


def slots_in_use() -> int:
    """Walking processes running now in this server."""
    with _slots_lock:
        return len(_running)


def refusal_message(wanted: int) -> str | None:
    """Why ``wanted`` more walking processes cannot start now (None: they can)."""
    with _slots_lock:
        busy = len(_running)
    return None if busy + wanted <= MAX_WALK_PROCESSES else _refusal(busy, wanted)


def _refusal(busy: int, wanted: int) -> str:
    return (f"{busy} live walk process(es) are running in this server's tabs and this needs {wanted} more; "
            f"the limit is {MAX_WALK_PROCESSES} on this 2-core machine. Stop a walk (here or in another tab) "
            "and try again.")


class WalkProcess:
    """The server's handle of one walking worker: start it, send it commands, take its messages, stop it.

    Messages (``get``): ``("model", path)`` the plant's ``.mjb`` file (the receiver deletes it),
    ``("frame", dict)``, ``("done", result_json, record_or_None)``, ``("error", text)``.
    """

    def __init__(self, request: WalkRequest):
        """Take a slot and start the process.

        Raises:
            WalkRefused: the server runs :data:`MAX_WALK_PROCESSES` already.
        """
        self.request = request
        with _slots_lock:
            if len(_running) >= MAX_WALK_PROCESSES:
                raise WalkRefused(_refusal(len(_running), 1))
            _running.add(id(self))
        self.queue: Any = CONTEXT.Queue(maxsize=QUEUE_FRAMES)
        self._conn, child = CONTEXT.Pipe(duplex=False)  # (receive end, send end): the child reads commands
        self._recv, self._send = self._conn, child
        self.started_s = time.monotonic()
        self._released = False
        try:
            self.process = CONTEXT.Process(target=worker_main, args=(request, self.queue, self._recv, os.getpid()),
                                           daemon=True, name="decart-walk")
            self.process.start()
        except BaseException:
            self._release()
            raise
        self._recv.close()  # the child holds its own copy

    # -- commands -----------------------------------------------------------
    def send(self, command: tuple[Any, ...]) -> bool:
        """Send a command (``("speed", v)``, ``("push", direction, force_n, duration_s)``, ``("stop",)``)."""
        try:
            self._send.send(command)
            return True
        except (OSError, ValueError, BrokenPipeError):
            return False

    def get(self, timeout_s: float) -> tuple[Any, ...] | None:
        """The next message, or None after ``timeout_s``."""
        try:
            return self.queue.get(timeout=timeout_s)
        except (queue.Empty, OSError, ValueError, EOFError):
            return None

    @property
    def alive(self) -> bool:
        """The process runs."""
        return self.process.is_alive()

    @property
    def overdue(self) -> bool:
        """Running longer than :data:`MAX_WALL_S`."""
        return time.monotonic() - self.started_s > MAX_WALL_S

    def stop(self, grace_s: float = STOP_GRACE_S) -> int | None:
        """Ask the run to stop, kill the process if it is still there after ``grace_s``; free the slot.

        Safe to call more than once and from any thread; returns the exit code (None if not reaped).
        """
        self.send(("stop",))
        self.process.join(timeout=grace_s)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(timeout=5.0)
        try:
            self._send.close()
        except OSError:
            pass
        self.queue.cancel_join_thread()
        self.queue.close()
        self._release()
        return self.process.exitcode

    def _release(self) -> None:
        with _slots_lock:
            if not self._released:
                self._released = True
                _running.discard(id(self))


# ----------------------------------------------------------------- the worker side
def _cap_memory(limit: int) -> None:
    import resource

    try:
        _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    except (ValueError, OSError):
        pass


def _watch_parent(parent_pid: int) -> None:
    """End this process when its parent is gone (even while the simulation is inside a long step)."""
    while True:
        time.sleep(0.5)
        if os.getppid() != parent_pid:
            os._exit(0)


class _Commands:
    """The worker's end of the command pipe, read at the simulation's control rate (one ``poll()`` a step)."""

    def __init__(self, conn: Any):
        self.conn = conn
        self.stop = False
        self.speed: float | None = None
        self.pushes: list[tuple[str, float, float]] = []

    def poll(self) -> bool:
        """Read every waiting command; True when something new came."""
        new = False
        try:
            while self.conn.poll():
                cmd = self.conn.recv()
                new = True
                if cmd[0] == "stop":
                    self.stop = True
                elif cmd[0] == "speed":
                    self.speed = float(cmd[1])
                elif cmd[0] == "push":
                    self.pushes.append((str(cmd[1]), float(cmd[2]), float(cmd[3])))
        except (EOFError, OSError):  # the parent closed its end: stop
            self.stop = True
            new = True
        return new


def _live_input(cmds: _Commands) -> Any:
    """The simulation's ``live`` callable (None when this simulate() has no live hook)."""
    from decart_kin.walk.config import Push

    try:
        from decart_kin.walk.live import LiveInput
    except ImportError:
        return None

    def live(t: float) -> Any:
        if not cmds.poll():
            return None
        push = None
        if cmds.pushes:
            direction, force, duration = cmds.pushes.pop(0)
            push = Push(force_n=force, at_s=min(t, 120.0), direction=direction,  # type: ignore[arg-type]
                        duration_s=duration)
        speed, cmds.speed = cmds.speed, None
        return LiveInput(speed_mps=speed, push=push, stop=cmds.stop)

    return live


def worker_main(request: WalkRequest, out: Any, conn: Any, parent_pid: int) -> None:
    """The process's body: build the robot, send the plant, walk, send the result; never raises."""
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True, name="decart-walk-watch").start()
    _cap_memory(MEMORY_LIMIT_BYTES)
    try:
        _walk(request, out, conn)
    except BaseException as exc:  # everything goes back as a message: the tab shows it
        try:
            out.put(("error", f"{type(exc).__name__}: {exc}"), timeout=2.0)
        except Exception:
            pass
    finally:
        out.close()
        out.join_thread()


def _walk(request: WalkRequest, out: Any, conn: Any) -> None:
    import mujoco

    from decart_kin.errors import Cancelled
    from decart_kin.walk import simulate
    from decart_kin.walk._simulate import build_plant
    from decart_kin.walk.config import RobotRef, Terrain, WalkConfig

    cmds = _Commands(conn)
    robot = RobotRef(name=request.robot, design_toml=request.design_toml).build()
    terrain = Terrain.parse(request.terrain)
    config = WalkConfig(speed_mps=request.speed_mps, duration_s=min(request.duration_s, MAX_LIVE_S),
                        seed=request.seed, terrain=terrain)
    model, _data, _torso = build_plant(robot, config)
    fd, path = tempfile.mkstemp(prefix="decart-walk-", suffix=".mjb")
    os.close(fd)
    mujoco.mj_saveModel(model, path, None)
    out.put(("model", path, list(robot.motor_names), [float(e) for e in robot.motor_effort]))
    live = _live_input(cmds)
    wall0 = [0.0]
    sent = [-math.inf]

    def on_frame(frame: dict[str, Any]) -> None:
        t = float(frame["t"])
        if wall0[0] == 0.0:
            wall0[0] = time.perf_counter() - t
        if request.real_time:  # faster than real time: wait for the wall clock
            ahead = t - (time.perf_counter() - wall0[0])
            if ahead > 0:
                time.sleep(ahead)
        now = time.perf_counter()
        if now - sent[0] < SEND_PERIOD_S and not frame.get("fell"):
            return  # more frames than the browser can use: keep the wall rate at most 1 / SEND_PERIOD_S
        sent[0] = now
        frame["wall_s"] = now - wall0[0]
        try:
            out.put_nowait(("frame", frame))
        except queue.Full:  # the tab is behind: drop this frame, never block the simulation
            pass

    def cancel() -> bool:
        if live is None:  # no live hook: stop through cancel (polled every 50 ms of simulated time)
            cmds.poll()
        return cmds.stop

    kwargs: dict[str, Any] = {"on_frame": on_frame, "cancel": cancel, "record": request.record}
    params = inspect.signature(simulate).parameters
    if live is not None and "live" in params:
        kwargs["live"] = live
    if "frame_period_s" in params:
        kwargs["frame_period_s"] = FRAME_PERIOD_S
    try:
        result = simulate(robot, config, **kwargs)
    except Cancelled as exc:
        out.put(("done", {"walked": None, "limited_by": f"stopped by the user ({exc})"}, None), timeout=5.0)
        return
    record = result.extra.pop("record", None) if request.record else None
    out.put(("done", result.to_json(), record), timeout=5.0)
