"""The Walk tab: the tab's design walking live (a worker process), pushed, charted; and DecARt-S beside.

The simulation runs in a worker process (:mod:`._worker`); a pump thread of this tab takes its
messages: the compiled plant (drawn once, :class:`~._body.BipedView`), then frames, each drawn in one
``atomic()`` batch with its overlays (footsteps, CoM, contact forces, push arrow, ALIP text), and
the result. The walk's world stands beside the leg, at :data:`WALK_ORIGIN` in the scene; every
position this tab reports (``GET /api/scene``) is in the simulation's own world frame.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np

from decart_kin.conventions import MOTORS
from decart_kin.design import dumps

from ..events import DesignChanged, SessionClosed
from ..session import Session
from ._body import BipedView
from ._charts import WalkCharts, WalkHistory
from ._worker import MAX_LIVE_S, WalkProcess, WalkRefused, WalkRequest, refusal_message

#: The biped's motors in the plant's actuator order (the charts' series; a run's own names are checked against them).
MOTOR_NAMES: Final = tuple(f"{side}_{m}" for side in ("left", "right") for m in MOTORS)
#: Where the walk's world (its ground at z = 0) sits in the scene: beside the leg, to its left [m].
WALK_ORIGIN: Final = (0.0, 2.0, 0.0)
#: DecARt-S walks this far to the right of DecARt when shown beside it [m] (its own simulation).
SERIAL_OFFSET_Y: Final = -1.0
#: Push directions of the GUI -> (the simulation's direction, sign).
PUSH_DIRECTIONS: Final = {"forward": ("sagittal", 1.0), "backward": ("sagittal", -1.0),
                          "left": ("lateral", 1.0), "right": ("lateral", -1.0)}
PUSH_S: Final = 0.2  #: every push of the tab lasts 200 ms (the walking issue's pushes)
#: A push counts as recovered when the robot is still up this long after the push ended [s].
RECOVER_S: Final = 2.0
FORCE_SCALE_M_PER_N: Final = 0.002  #: contact force arrows: 2 mm per N
PUSH_SCALE_M_PER_N: Final = 0.004  #: push arrow: 4 mm per N
CHART_EVERY_S: Final = 0.25  #: charts are redrawn at most this often [s of wall time]
RTF_WINDOW_S: Final = 3.0  #: the real-time factor is measured over this much wall time [s]
#: The searches the tab runs (label -> ``decart walk`` options).
SEARCHES: Final = {"max flat speed": {"find": "max-speed"},
                   "max push, sagittal": {"find": "max-push", "direction": "sagittal"},
                   "max push, lateral": {"find": "max-push", "direction": "lateral"}}
REPLAY_SPEEDS: Final = {"0.25x": 0.25, "0.5x": 0.5, "1x": 1.0, "2x": 2.0}
REPLAY_FPS: Final = 30.0  #: replay frames per wall second
CAMERA_OFFSET: Final = (1.3, -2.1, 0.45)  #: follow camera, from the torso [m]


@dataclass
class PushState:
    """The latest push of the tab and what became of it."""

    direction: str = ""
    force_n: float = 0.0
    click_sim_s: float | None = None  #: the newest simulated time the tab had when the button was clicked [s]
    applied_s: float | None = None  #: simulated time the push was seen in the simulation [s]
    outcome: str = ""  #: "" (pending) / "recovered" / "fell"
    arrow_frames: int = 0  #: frames drawn with the push arrow shown


@dataclass
class Runner:
    """One walking process of the tab (DecARt, or DecARt-S beside it) and what it sent."""

    name: str
    proc: WalkProcess
    offset_y: float
    view: BipedView | None = None
    motor_names: tuple[str, ...] = ()
    motor_effort: np.ndarray = field(default_factory=lambda: np.zeros(0))
    frame: dict[str, Any] | None = None
    frames: int = 0
    result: dict[str, Any] | None = None
    record: dict[str, Any] | None = None
    error: str = ""
    xs: deque[tuple[float, float]] = field(default_factory=lambda: deque(maxlen=30))
    walls: deque[tuple[float, float]] = field(default_factory=lambda: deque(maxlen=400))  #: (worker wall, sim) [s]
    drawn: deque[float] = field(default_factory=lambda: deque(maxlen=400))

    @property
    def done(self) -> bool:
        """The process sent its result or an error, or is gone."""
        return self.result is not None or bool(self.error)


def _vec(frame: dict[str, Any], key: str) -> np.ndarray | None:
    v = frame.get(key)
    return None if v is None else np.asarray(v, float)


class WalkPanel:
    """Speed slider, Start/Stop/Reset, follow camera, DecARt-S beside, push controls, status and charts."""

    def __init__(self, s: Session):
        """Add the controls to the current GUI container of ``s``."""
        self.s = s
        g = s.gui
        self.runners: list[Runner] = []
        self.history = WalkHistory()
        self.push = PushState()
        self.state = "idle"
        self._pump: threading.Thread | None = None
        self._gen = 0
        self._last_chart = 0.0
        self._nodes: list[Any] = []
        self.replay_playing = False
        self.replay_index: int | None = None  #: the recorded frame drawn by the replay (None: not replaying)
        self._replay_gen = 0
        self._scrub_echo = False
        self.search_job: str | None = None
        self.search_status = ""  #: the search job's status ("queued", "running", "done", "failed", "cancelled")
        #: (design digest, search) -> the figure found, for this design and the ones before it in this tab
        self.limits: dict[tuple[str, str], str] = {}
        g.add_markdown(
            "**Walk**: the tab's design as a 35 kg biped in MuJoCo (every closed chain), driven by the ALIP "
            "footstep planner and the whole-body QP, simulated in a worker process and drawn here live.")
        self.speed = g.add_slider("Walk speed [m/s]", min=0.0, max=1.5, step=0.05, initial_value=0.5,
                                  hint="commanded forward speed; changes a running walk through its speed ramp")
        self.duration = g.add_slider("Walk length [s]", min=2.0, max=MAX_LIVE_S, step=1.0, initial_value=20.0,
                                     hint="simulated seconds before the walk ends by itself")
        self.b_start = g.add_button("Start walk")
        self.b_stop = g.add_button("Stop walk")
        self.b_reset = g.add_button("Reset")
        self.follow = g.add_checkbox("Follow camera", True, hint="the camera keeps the torso in view")
        self.serial = g.add_checkbox(
            "DecARt-S beside", False,
            hint="DecARt-S under the same controller, 1 m to the right: a second simulation process "
                 "(twice the CPU: on this 2-core machine both walk at about half the speed)")
        self.status = g.add_markdown("Press **Start walk**.")
        with g.add_folder("Push"):
            self.push_dir = g.add_dropdown("Push direction", tuple(PUSH_DIRECTIONS), initial_value="forward")
            self.push_force = g.add_number("Push force [N]", initial_value=60.0, min=0.0, max=500.0, step=5.0,
                                           hint="held on the torso for 200 ms")
            self.b_push = g.add_button("Push")
            self.push_text = g.add_markdown("A push needs a running walk.")
        self.alip_text = g.add_markdown("")
        with g.add_folder("Replay the last walk"):
            self.replay_time = g.add_slider("Replay time [s]", min=0.0, max=1.0, step=1.0 / 30.0, initial_value=0.0,
                                            hint="scrub: the pose and every overlay of the recorded frame at once")
            self.replay_speed = g.add_dropdown("Replay speed", tuple(REPLAY_SPEEDS), initial_value="1x",
                                               hint="1x is real time")
            self.b_play = g.add_button("Play / pause replay")
            self.replay_text = g.add_markdown("A walk that has ended can be replayed here.")
        with g.add_folder("This design's walking limits (search jobs)"):
            self.search_kind = g.add_dropdown("Search", tuple(SEARCHES), initial_value="max flat speed",
                                              hint="bisection of fresh seeded simulations (decart walk --find), "
                                                   "a job of the server's pool: minutes on this machine")
            self.b_search = g.add_button("Run search")
            self.b_search_cancel = g.add_button("Cancel search")
            self.search_progress = g.add_progress_bar(0.0, animated=False)
            self.search_text = g.add_markdown("No search run in this tab yet.")
        with g.add_folder("Charts"):
            self.charts = WalkCharts(g, MOTOR_NAMES)
        self.b_start.on_click(lambda _: None if self.start() else None)
        self.b_stop.on_click(lambda _: self.stop())
        self.b_reset.on_click(lambda _: self.reset())
        self.b_push.on_click(lambda _: None if self.push_now(str(self.push_dir.value), float(self.push_force.value))
                             else None)
        self.speed.on_update(lambda _: self._on_speed())
        self.replay_time.on_update(lambda _: self._on_scrub())
        self.b_play.on_click(lambda _: self.toggle_replay())
        self.b_search.on_click(lambda _: None if self.search(str(self.search_kind.value)) else None)
        self.b_search_cancel.on_click(lambda _: self.cancel_search())
        s.events.subscribe(DesignChanged, self._on_design)
        s.events.subscribe(SessionClosed, lambda _e: self.close())
        self.root = s.scene.add_frame("/walk", show_axes=False, position=WALK_ORIGIN)
        self._overlays()

    # ------------------------------------------------------------- scene
    def _overlays(self) -> None:
        sc = self.s.scene
        self.ground = sc.add_grid("/walk/ground", width=24.0, height=6.0, cell_size=0.25, section_size=1.0,
                                  position=(10.0, 0.0, 0.0))
        self.steps = sc.add_point_cloud("/walk/footsteps", points=np.zeros((1, 3), np.float32),
                                        colors=(30, 110, 200), point_size=0.05, point_shape="square", visible=False)
        self.com = sc.add_icosphere("/walk/com", radius=0.035, color=(230, 120, 0), visible=False)
        self.com_line = sc.add_line_segments("/walk/com_drop", points=np.zeros((1, 2, 3), np.float32),
                                             colors=(230, 120, 0), thickness=0.006, visible=False)
        self.forces = sc.add_line_segments("/walk/contact_forces", points=np.zeros((1, 2, 3), np.float32),
                                           colors=(20, 160, 60), thickness=0.01, visible=False)
        self.push_arrow = sc.add_arrows("/walk/push", points=np.zeros((1, 2, 3), np.float32),
                                        colors=(220, 30, 30), shaft_radius=0.015, head_radius=0.04,
                                        head_length=0.08, visible=False)
        self.label = sc.add_label("/walk/label", "", position=(0.0, 0.0, 1.3), visible=False)

    # ------------------------------------------------------------- controls
    def start(self) -> str:
        """Start a live walk of the tab's design (and DecARt-S beside when ticked); returns the status text."""
        with self.s.lock:
            if self.runners and not all(r.done for r in self.runners):
                return self._say("A walk is running: **Stop walk** first.")
            self._end_runners()
            names = ["decart", "decart_s"] if self.serial.value else ["decart"]
            why = refusal_message(len(names))
            if why is not None:
                self.s.notify("Walk refused", why)
                return self._say(f"Refused: {why}")
            self.history.clear()
            self.push = PushState()
            self._gen += 1
            self.replay_playing, self.replay_index = False, None
            self._replay_gen += 1
            toml = dumps(self.s.design)
            try:
                for i, name in enumerate(names):
                    req = WalkRequest(robot=name, design_toml=toml, speed_mps=float(self.speed.value),
                                      duration_s=float(self.duration.value))
                    self.runners.append(Runner(name=name, proc=WalkProcess(req),
                                               offset_y=0.0 if i == 0 else SERIAL_OFFSET_Y))
            except WalkRefused as exc:
                self._end_runners()
                self.s.notify("Walk refused", str(exc))
                return self._say(f"Refused: {exc}")
            self.state = "starting"
            self.push_text.content = "Push when it walks."
            gen = self._gen
            self._pump = threading.Thread(target=self._pump_loop, args=(gen,), daemon=True, name="decart-walk-pump")
            self._pump.start()
            return self._say("Starting: the worker builds the biped and its controller (a few seconds)…")

    def stop(self) -> None:
        """Stop the live walk (the processes end; the last pose stays drawn)."""
        with self.s.lock:
            if not self.runners:
                return
            if self.state in ("starting", "walking"):
                self.state = "stopped"
            runners = list(self.runners)
        for r in runners:
            r.proc.send(("stop",))
        threading.Thread(target=self._reap, args=(runners,), daemon=True).start()

    def reset(self) -> None:
        """Stop the walk and clear the scene and charts."""
        with self.s.lock:
            self._end_runners()
            self.history.clear()
            self.push = PushState()
            self.state = "idle"
            self.replay_playing, self.replay_index = False, None
            self._replay_gen += 1
            with self.s.target.atomic():
                for node in (self.steps, self.com, self.com_line, self.forces, self.push_arrow, self.label):
                    node.visible = False
            self.charts.update(self.history, 0.0)
            self._say("Press **Start walk**.")
            self.push_text.content = "A push needs a running walk."
            self.alip_text.content = ""

    def push_now(self, direction: str, force_n: float) -> str:
        """Push the running walk at once (200 ms on the torso); returns the push text."""
        with self.s.lock:
            if direction not in PUSH_DIRECTIONS:
                msg = f"push direction {direction!r}: expected one of {', '.join(PUSH_DIRECTIONS)}"
                self.push_text.content = msg
                return msg
            if not (math.isfinite(force_n) and 0.0 < force_n <= 500.0):
                msg = f"push force {force_n!r} N: expected more than 0 and at most 500 N"
                self.push_text.content = msg
                return msg
            r = self.runners[0] if self.runners else None
            if r is None or self.state != "walking" or r.done:
                msg = "No walk is running: **Start walk** first."
                self.push_text.content = msg
                return msg
            kind, sign = PUSH_DIRECTIONS[direction]
            t_now = float(r.frame["t"]) if r.frame else 0.0
            self.push = PushState(direction=direction, force_n=force_n, click_sim_s=t_now)
            for run in self.runners:
                run.proc.send(("push", kind, sign * force_n, PUSH_S))
            msg = f"Pushed {direction} with {force_n:g} N for 200 ms at t = {t_now:.2f} s: watching…"
            self.push_text.content = msg
            return msg

    def _on_speed(self) -> None:
        with self.s.lock:
            for r in self.runners:
                if not r.done:
                    r.proc.send(("speed", float(self.speed.value)))

    def _on_design(self, _e: DesignChanged) -> None:
        """A design change restarts a running walk with the new design."""
        with self.s.lock:
            running = self.runners and not all(r.done for r in self.runners)
            if running:
                self._end_runners()
                self.state = "idle"
        if running:
            threading.Thread(target=self.start, daemon=True).start()

    def close(self) -> None:
        """The tab went: every process of the walk ends (killed after a short grace); a search is cancelled."""
        self.cancel_search()
        self._gen += 1
        runners, self.runners = list(self.runners), []
        for r in runners:
            r.proc.send(("stop",))
        threading.Thread(target=self._reap, args=(runners, 0.5), daemon=True).start()

    def _end_runners(self) -> None:
        """Stop the processes (in the background) and take the bipeds out of the scene (lock held)."""
        self._gen += 1
        runners, self.runners = list(self.runners), []
        for r in runners:
            r.proc.send(("stop",))
            if r.view is not None:
                r.view.remove()
        if runners:
            threading.Thread(target=self._reap, args=(runners,), daemon=True).start()

    @staticmethod
    def _reap(runners: list[Runner], grace_s: float = 2.0) -> None:
        for r in runners:
            r.proc.stop(grace_s)

    def _say(self, text: str) -> str:
        self.status.content = text
        return text

    # ------------------------------------------------------------- the pump
    def _pump_loop(self, gen: int) -> None:
        """Take every message of this walk's processes and draw them, until the walk ends or is replaced."""
        while True:
            with self.s.lock:
                if gen != self._gen or self.s.closed:
                    return
                runners = list(self.runners)
            if not runners:
                return
            newest: dict[int, dict[str, Any]] = {}
            for i, r in enumerate(runners):
                msg = r.proc.get(0.02 if i else 0.05)
                while msg is not None:
                    self._take(gen, r, msg, newest, i)
                    msg = r.proc.get(0.0) if msg[0] == "frame" else None
                if not r.done and not r.proc.alive:
                    msg = r.proc.get(0.2)  # a last message may still be in the queue
                    if msg is not None:
                        self._take(gen, r, msg, newest, i)
                    elif not r.done:
                        r.error = f"the walk's worker ended (exit code {r.proc.process.exitcode})"
                if not r.done and r.proc.overdue:
                    r.error = "the walk ran longer than its wall-time bound and was stopped"
                    r.proc.send(("stop",))
            if newest:
                self._draw(gen, runners, newest)
            with self.s.lock:
                if gen != self._gen:
                    return
                if all(r.done for r in runners):
                    self._finish(runners)
                    break
        self._reap(runners)

    def _take(self, gen: int, r: Runner, msg: tuple[Any, ...], newest: dict[int, dict[str, Any]], i: int) -> None:
        kind = msg[0]
        if kind == "model":
            self._add_view(gen, r, msg)
        elif kind == "frame":
            frame = msg[1]
            r.frames += 1
            r.walls.append((float(frame.get("wall_s", time.monotonic())), float(frame["t"])))
            self._remember(r, frame, i == 0)
            r.frame = frame
            newest[i] = frame
        elif kind == "done":
            r.result, r.record = msg[1], msg[2]
        elif kind == "error":
            r.error = str(msg[1])

    def _add_view(self, gen: int, r: Runner, msg: tuple[Any, ...]) -> None:
        import mujoco

        path = str(msg[1])
        try:
            model = mujoco.MjModel.from_binary_path(path)
        finally:
            try:
                os.unlink(path)
            except OSError:
                pass
        r.motor_names = tuple(msg[2])
        r.motor_effort = np.asarray(msg[3], float)
        with self.s.lock, self.s.target.atomic():
            if gen != self._gen:
                return
            root = f"/walk/{r.name}"
            node = self.s.scene.add_frame(root, show_axes=False, position=(0.0, r.offset_y, 0.0))
            self._nodes.append(node)
            r.view = BipedView(self.s.scene, model, root)

    def _remember(self, r: Runner, frame: dict[str, Any], main: bool) -> None:
        """Chart history and the actual speed (the torso's forward speed over the last ~0.5 s of frames)."""
        t = float(frame["t"])
        x = float(frame["torso_pos"][0])
        r.xs.append((t, x))
        speed = frame.get("speed")
        if speed is None:
            t0, x0 = r.xs[0] if len(r.xs) < 16 else r.xs[-16]
            speed = (x - x0) / (t - t0) if t > t0 else 0.0
        frame["_speed"] = float(speed)
        if not main:
            return
        tau = _vec(frame, "motor_tau")
        eff = _vec(frame, "motor_effort")
        if eff is None and len(r.motor_effort):
            eff = r.motor_effort
        ratio = None if tau is None or eff is None or len(tau) != len(eff) else np.abs(tau) / eff
        if ratio is not None and r.motor_names and r.motor_names != MOTOR_NAMES:  # the charts' order
            by_name = dict(zip(r.motor_names, ratio, strict=True))
            ratio = np.array([by_name.get(n, np.nan) for n in MOTOR_NAMES])
        res = frame.get("loop_residual_m")
        self.history.add(t, float(frame.get("speed_cmd", 0.0)), float(speed), ratio,
                         None if res is None else float(res), len(r.motor_names) or 12)
        self._watch_push(frame)

    def _watch_push(self, frame: dict[str, Any]) -> None:
        p = self.push
        if p.click_sim_s is None or p.outcome:
            return
        t = float(frame["t"])
        push = _vec(frame, "push")
        if p.applied_s is None and push is not None and float(np.linalg.norm(push)) > 0.0:
            p.applied_s = float(frame.get("push_started_s", t))
        if frame.get("fell"):
            p.outcome = "fell"
        elif p.applied_s is not None and t >= p.applied_s + PUSH_S + RECOVER_S:
            p.outcome = "recovered"

    def _draw(self, gen: int, runners: list[Runner], newest: dict[int, dict[str, Any]]) -> None:
        """One atomic batch: every biped's pose and the overlays of the main one's newest frame."""
        with self.s.lock, self.s.target.atomic():
            if gen != self._gen or self.s.closed:
                return
            for i, frame in newest.items():
                r = runners[i]
                if r.view is not None:
                    r.view.pose(frame["qpos"])
                    r.drawn.append(time.monotonic())
            main = newest.get(0)
            if main is not None:
                self.state = "walking" if self.state == "starting" else self.state
                self._overlay(main)
                self._text(runners)
                now = time.monotonic()
                if now - self._last_chart >= CHART_EVERY_S:
                    self._last_chart = now
                    self.charts.update(self.history, float(main["t"]))

    def _overlay(self, f: dict[str, Any]) -> None:
        com = _vec(f, "com")
        if com is not None:
            self.com.position = tuple(com)
            self.com.visible = True
            self.com_line.points = np.array([[com, [com[0], com[1], 0.0]]], np.float32)
            self.com_line.visible = True
        steps = f.get("footsteps") or []
        if steps:
            self.steps.points = np.asarray(steps, np.float32).reshape(-1, 3)
            self.steps.visible = True
        contacts = f.get("contact_forces") or []
        if contacts:
            seg = [[np.asarray(p, float), np.asarray(p, float) + FORCE_SCALE_M_PER_N * np.asarray(fv, float)]
                   for p, fv in contacts]
            self.forces.points = np.asarray(seg, np.float32)
            self.forces.visible = True
        else:
            self.forces.visible = False
        push = _vec(f, "push")
        torso = np.asarray(f["torso_pos"], float)
        if push is not None and float(np.linalg.norm(push)) > 0.0:
            tail = torso - PUSH_SCALE_M_PER_N * push
            self.push_arrow.points = np.array([[tail, torso]], np.float32)
            self.push_arrow.visible = True
            if self.push.click_sim_s is not None:
                self.push.arrow_frames += 1
        else:
            self.push_arrow.visible = False
        self.label.position = (float(torso[0]), float(torso[1]), float(torso[2]) + 0.55)
        self.label.text = f"t = {float(f['t']):.3f} s   x = {torso[0]:.2f} m"
        self.label.visible = True
        if self.follow.value:
            look = np.asarray(WALK_ORIGIN) + np.array([torso[0], torso[1] + 0.5 * SERIAL_OFFSET_Y
                                                       * bool(self.serial.value), 0.55])
            cam = getattr(self.s.target, "camera", None)
            if cam is not None:
                cam.look_at = tuple(look)
                cam.position = tuple(look + np.asarray(CAMERA_OFFSET))

    def _text(self, runners: list[Runner]) -> None:
        r = runners[0]
        f = r.frame or {}
        rtf = self.rtf(r)
        pace = ("real time" if rtf is None or rtf >= 0.95 else
                f"**slow motion ×{rtf:.2f}**: this machine simulates {rtf:.2f} s of walking per second")
        lines = [f"**{self.state}** · t = {float(f.get('t', 0.0)):.3f} s · torso x = "
                 f"{float(f.get('torso_pos', [0.0])[0]):.2f} m · speed {float(f.get('_speed', 0.0)):.2f} m/s "
                 f"(commanded {float(f.get('speed_cmd', 0.0)):.2f}) · {pace}"]
        for other in runners[1:]:
            of = other.frame or {}
            lines.append(f"DecARt-S: t = {float(of.get('t', 0.0)):.2f} s, torso x = "
                         f"{float(of.get('torso_pos', [0.0])[0]):.2f} m")
        self.status.content = "  \n".join(lines)
        alip = f.get("alip") or {}
        c, ll = alip.get("c"), alip.get("l")
        if c is not None and ll is not None:
            self.alip_text.content = (
                f"**ALIP** (stance {f.get('stance', '?')}): CoM from the contact point "
                f"x {c[0]:+.3f} m, y {c[1]:+.3f} m; angular momentum about it "
                f"L_y {ll[0]:+.2f}, L_x {ll[1]:+.2f} kg m²/s")
        p = self.push
        if p.click_sim_s is not None:
            seen = ("not seen in the simulation yet" if p.applied_s is None else
                    f"reached the simulation at t = {p.applied_s:.3f} s "
                    f"({1e3 * (p.applied_s - p.click_sim_s):.0f} ms of simulated time after the click)")
            verdict = {"": "watching…", "recovered": f"**recovered** (still walking {RECOVER_S:g} s after it)",
                       "fell": "**fell**"}[p.outcome]
            self.push_text.content = f"Push {p.direction} {p.force_n:g} N, 200 ms: {seen}; {verdict}"

    def _finish(self, runners: list[Runner]) -> None:
        r = runners[0]
        if r.record is not None and len(r.record.get("t", ())):
            t_end = float(r.record["t"][-1])
            self.replay_time.max = max(t_end, 0.1)
            self._scrub_echo = True
            try:
                self.replay_time.value = self.replay_time.max  # type: ignore[misc]  # viser's setter
            finally:
                self._scrub_echo = False
            self.replay_text.content = f"Recorded {len(r.record['t'])} frames ({t_end:.2f} s): scrub or play."
        if r.error:
            self.state = "failed"
            self._say(f"The walk failed: {r.error}")
            return
        res = r.result or {}
        if self.push.click_sim_s is not None and not self.push.outcome:
            self.push.outcome = "fell" if res.get("walked") is False else self.push.outcome
        if self.state == "stopped" or res.get("walked") is None:
            self.state = "stopped"
            self._say(f"Stopped at t = {float((r.frame or {}).get('t', 0.0)):.2f} s.")
        elif res.get("walked"):
            self.state = "finished"
            self._say(f"Walked {float(res.get('distance_m', 0.0)):.2f} m in {float(res.get('duration_s', 0.0)):.1f} s "
                      f"(mean {float(res.get('mean_speed_mps', 0.0)):.2f} m/s, {res.get('steps')} steps; "
                      f"real-time factor {float(res.get('real_time_factor', 0.0)):.2f}).")
        else:
            self.state = "fell"
            self._say(f"**Fell** at t = {float(res.get('fell_at_s') or 0.0):.2f} s ({res.get('limited_by', '')}).")
        if len(runners) > 1 and runners[1].result:
            s_res = runners[1].result
            self.status.content += (f"  \nDecARt-S: {'walked' if s_res.get('walked') else 'fell'}, "
                                    f"{float(s_res.get('distance_m', 0.0)):.2f} m.")

    # ------------------------------------------------------------- searches
    def search(self, label: str) -> str:
        """Run one search (:data:`SEARCHES`) on the tab's design as a job; returns the status text."""
        from ...jobs import client_key
        from ...walk_jobs import walk_job

        with self.s.lock:
            if label not in SEARCHES:
                msg = f"search {label!r}: expected one of {', '.join(SEARCHES)}"
            elif self.search_job is not None and self.search_status in ("queued", "running"):
                msg = "A search is running: cancel it first."
            else:
                digest = self.s.design.digest()
                try:
                    job = walk_job(SEARCHES[label], design_toml=dumps(self.s.design))
                    self.search_job = self.s.state.jobs.submit(
                        "walk", f"Walk tab: {label}", job,
                        on_change=lambda snap: self._on_search(label, digest, snap),
                        client=client_key("tab", getattr(self.s.target, "client_id", "server")))
                    self.search_status = "queued"
                    msg = f"Searching {label} for design {digest[:8]}: queued…"
                except Exception as exc:  # a refusal (busy pool, bound on work) is this tab's message
                    msg = f"Search refused: {exc}"
            self.search_text.content = msg
            return msg

    def cancel_search(self) -> None:
        """Cancel the running search job."""
        with self.s.lock:
            job = self.search_job
        if job is not None:
            self.s.state.jobs.cancel(job)

    def _on_search(self, label: str, digest: str, snap: Mapping[str, Any]) -> None:
        with self.s.lock:
            if self.s.closed:
                return
            status = str(snap["status"])
            self.search_status = status
            self.search_progress.value = 100.0 * float(snap.get("progress") or 0.0)  # type: ignore[misc]
            if status == "done":
                res = snap.get("result") or {}
                key = "max_speed_mps" if label == "max flat speed" else "max_push_n"
                v = res.get(key)
                unit = "m/s" if key == "max_speed_mps" else "N"
                self.limits[(digest, label)] = "not found (the lowest trial failed)" if v is None else f"{v:g} {unit}"
            elif status in ("failed", "cancelled"):
                self.limits.setdefault((digest, label), status if status == "cancelled" else
                                       f"failed: {snap.get('error', '')}")
            rows = ["| design | search | found |", "|---|---|---|"]
            now = self.s.design.digest()
            for (d, lab), v in self.limits.items():
                rows.append(f"| {d[:8]}{' (this)' if d == now else ''} | {lab} | {v} |")
            head = (f"{label}: {status} {100 * float(snap.get('progress') or 0):.0f} %"
                    f"{' · ' + str(snap.get('message')) if snap.get('message') else ''}")
            self.search_text.content = head + ("\n\n" + "\n".join(rows) if self.limits else "")

    # ------------------------------------------------------------- replay
    def _replayable(self) -> tuple[Runner, dict[str, Any]] | None:
        r = self.runners[0] if self.runners else None
        if r is None or r.record is None or r.view is None or not len(r.record.get("t", ())):
            return None
        return r, r.record

    def _record_frame(self, rec: dict[str, Any], i: int) -> dict[str, Any]:
        alip = np.asarray(rec["alip"][i], float) if "alip" in rec and len(rec["alip"]) > i else None
        steps = np.asarray(rec.get("footsteps", np.zeros((0, 3))), float).reshape(-1, 3)
        torso = np.asarray(rec["torso_pos"][i], float)
        return {"t": float(rec["t"][i]), "qpos": rec["qpos"][i], "torso_pos": torso, "com": rec["com"][i],
                "footsteps": steps[steps[:, 0] <= torso[0] + 0.3].tolist(),
                "speed_cmd": float(rec["speed_cmd"][i]) if "speed_cmd" in rec else 0.0,
                "alip": None if alip is None else {"c": alip[:2].tolist(), "l": alip[2:4].tolist()}}

    def show_replay(self, t_s: float) -> int | None:
        """Draw the recorded frame at ``t_s`` [s] (the newest at or before it) in one batch; returns its index."""
        with self.s.lock:
            got = self._replayable()
            if got is None or any(not r.done for r in self.runners):
                self.replay_text.content = "Nothing to replay: a walk must have ended (Stop, or its end)."
                return None
            r, rec = got
            if r.view is None:
                self.replay_text.content = "Nothing to replay: the walk ended before its robot was drawn."
                return None
            t = np.asarray(rec["t"], float)
            i = int(np.clip(np.searchsorted(t, t_s, side="right") - 1, 0, len(t) - 1))
            f = self._record_frame(rec, i)
            with self.s.target.atomic():
                r.view.pose(f["qpos"])
                self.push_arrow.visible = False
                self._overlay(f)
                self.charts.update(self.history, f["t"])
                self.replay_index = i
                self.replay_text.content = (f"Replay: t = {f['t']:.2f} s of {t[-1]:.2f} s, torso x = "
                                            f"{f['torso_pos'][0]:.2f} m {'(playing)' if self.replay_playing else ''}")
            return i

    def _on_scrub(self) -> None:
        if self._scrub_echo:
            return
        with self.s.lock:
            self.replay_playing = False
            self._replay_gen += 1
        self.show_replay(float(self.replay_time.value))

    def toggle_replay(self) -> None:
        """Play the recorded walk from the slider's time at the chosen speed, or pause it."""
        with self.s.lock:
            if self.replay_playing:
                self.replay_playing = False
                self._replay_gen += 1
                return
            got = self._replayable()
            if got is None or any(not r.done for r in self.runners):
                self.replay_text.content = "Nothing to replay: a walk must have ended (Stop, or its end)."
                return
            t_end = float(got[1]["t"][-1])
            self.replay_time.max = max(t_end, 0.1)
            self.replay_playing = True
            self._replay_gen += 1
            gen = self._replay_gen
        threading.Thread(target=self._play, args=(gen, t_end), daemon=True, name="decart-walk-replay").start()

    def _play(self, gen: int, t_end: float) -> None:
        t = float(self.replay_time.value)
        if t >= t_end:
            t = 0.0
        last = time.monotonic()
        while True:
            with self.s.lock:
                if gen != self._replay_gen or self.s.closed or not self.replay_playing:
                    return
                self._scrub_echo = True
                try:
                    self.replay_time.value = min(t, t_end)  # type: ignore[misc]  # viser's setter
                finally:
                    self._scrub_echo = False
            self.show_replay(t)
            if t >= t_end:
                with self.s.lock:
                    if gen == self._replay_gen:
                        self.replay_playing = False
                return
            time.sleep(max(0.0, 1.0 / REPLAY_FPS - (time.monotonic() - last)))
            now = time.monotonic()
            t += (now - last) * REPLAY_SPEEDS.get(str(self.replay_speed.value), 1.0)
            last = now

    # ------------------------------------------------------------- read-outs
    @staticmethod
    def rtf(r: Runner) -> float | None:
        """Simulated seconds per wall second over the last :data:`RTF_WINDOW_S` of frames (None: under 1 s seen).

        Both clocks are the worker's (each frame carries the worker's wall time), so frames that reach
        the tab in a burst do not inflate it.
        """
        if len(r.walls) < 2:
            return None
        w1, t1 = r.walls[-1]
        w0, t0 = next(((w, t) for w, t in r.walls if w1 - w <= RTF_WINDOW_S), r.walls[0])
        return (t1 - t0) / (w1 - w0) if w1 - w0 >= 1.0 and t1 > t0 else None

    @staticmethod
    def draw_rate(r: Runner) -> float | None:
        """Poses drawn per wall second over the last :data:`RTF_WINDOW_S` (None: too few)."""
        d = [w for w in r.drawn if r.drawn[-1] - w <= RTF_WINDOW_S]
        return (len(d) - 1) / (d[-1] - d[0]) if len(d) >= 2 and d[-1] > d[0] else None

    def snapshot(self) -> dict[str, Any]:
        """What the tab's walk shows now (for ``GET /api/scene``; positions in the simulation's frame)."""
        with self.s.lock:
            r = self.runners[0] if self.runners else None
            f = (r.frame or {}) if r else {}
            p = self.push
            return {
                "state": self.state,
                "running": bool(r is not None and not r.done),
                "t_s": float(f["t"]) if f else None,
                "torso_pos": [float(c) for c in f["torso_pos"]] if f else None,
                "frames": r.frames if r else 0,
                "real_time_factor": self.rtf(r) if r else None,
                "frames_drawn_per_s": self.draw_rate(r) if r else None,
                "speed_cmd_mps": float(f.get("speed_cmd", 0.0)) if f else None,
                "serial": [{"t_s": float(o.frame["t"]), "torso_pos": [float(c) for c in o.frame["torso_pos"]]}
                           for o in self.runners[1:] if o.frame],
                "push": {"direction": p.direction, "force_n": p.force_n, "click_sim_s": p.click_sim_s,
                         "applied_s": p.applied_s, "outcome": p.outcome, "arrow_shown": bool(self.push_arrow.visible),
                         "arrow_frames": p.arrow_frames,
                         "text": str(self.push_text.content)} if p.click_sim_s is not None else None,
                "result": r.result if r else None,
                "replay": {"playing": self.replay_playing, "index": self.replay_index,
                           "frames": len(r.record["t"]) if r and r.record is not None else 0,
                           "t_s": float(r.record["t"][self.replay_index])
                           if r and r.record is not None and self.replay_index is not None else None,
                           "torso_pos": [float(c) for c in r.record["torso_pos"][self.replay_index]]
                           if r and r.record is not None and self.replay_index is not None else None},
                "status": str(self.status.content),
                "search": {"status": self.search_status, "text": str(self.search_text.content),
                           "limits": [{"design_digest": d, "search": lab, "found": v}
                                      for (d, lab), v in self.limits.items()]},
            }

