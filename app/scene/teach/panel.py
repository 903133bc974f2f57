"""The Teach tab: a guided lesson on why the leg is telescopic, a scene that names its parts, capability views.

Folders: **Lesson** (:mod:`app.scene.teach.lesson`, numbered steps with Back/Next, each with its
camera, highlighted parts, animation and chart), **Scene** (labels, joint axes, geared
knee and 4-bar, leg axis and ankle path, DecARt-S beside, camera presets, the legend),
**Capability** (velocity ellipsoid, force polytope, reachable foot region of both legs)
and **Try one motor** (free play: only the length motor, only the pitch motor, the same
swing on both legs, with play/pause, scrubber and speed). Drawing lives in
:class:`~app.scene.teach.scene.TeachScene`.
"""

from __future__ import annotations

import functools
from typing import Any

from decart_kin.conventions import SERIAL_ACTUATED_JOINTS
from decart_kin.errors import DecartError
from decart_kin.twin_swing import TwinSwing, twin_swing

from ..camera import PRESET_LABELS, PRESETS, Preset
from ..events import AnimationFrame, DesignChanged, PoseChanged
from ..offlock import Job, LatestOnly
from ..session import Session
from ..views.capability import VIEW_LABELS, VIEWS, View, explain, numbers_text
from ..views.leg import LegView
from .clips import ClipData, build_clip, twin
from .lesson import LessonPanel
from .scene import TeachScene
from .timeline import Timeline

LEGEND = (
    "**Legend.** Motors by role: green leg-pitch (swing), purple leg-length, teal ankle A/B, grey-brown hip. "
    "Thin **black** line: the leg axis (hip-pitch axis to ankle). Wide dashed **orange**: the ankle's path when "
    "only the leg-length motor turns. Gold outline: the 4-bar. Pink: joint axes."
)
_SPEED_ROWS = (  # (label, DecARt joint, DecARt-S joint)
    ("leg pitch motor", "leg_pitch", "leg_pitch"),
    ("leg-length motor (DecARt) / knee (DecARt-S)", "leg_length", "knee"),
    ("ankle pitch", "ankle_pitch", "ankle_pitch"),
)


CAP_PROMPT = ("Pick a view: it is drawn at the ankle of DecARt and of DecARt-S (tick *Show DecARt-S beside*) "
              "at the current pose.")
CAP_PROMPT_SERIAL = "Pick a view: it is drawn at the ankle of DecARt and of DecARt-S (shown) at the current pose."



class TeachPanel:
    """The Teach tab of one session."""

    def __init__(self, s: Session):
        """Add the tab's folders to the current GUI container of ``s`` and Teach's drawings to its scene."""
        self.s = s
        self.scene = TeachScene(s)
        g = s.gui
        self.twin: TwinSwing | None = None  #: the last twin swing played ("Swing both")
        self.twin_frames = 0  #: frames of the twin swing drawn (for tests and /api/scene)
        self._twin_clip: ClipData | None = None
        with g.add_folder("Lesson", expand_by_default=True):
            self.lesson = LessonPanel(s, self.scene)
        with g.add_folder("Scene", expand_by_default=False):
            d = self.scene.display
            self.show_labels = g.add_checkbox("Labels", d.labels, hint="name the motors, joints and parts")
            self.show_axes = g.add_checkbox("Joint axes", d.joint_axes)
            self.show_knee = g.add_checkbox("Geared knee and 4-bar", d.knee)
            self.show_axis = g.add_checkbox("Leg axis and ankle path", d.axis)
            self.show_serial = g.add_checkbox("Show DecARt-S beside (same sole target)", d.serial)
            self.camera = g.add_button_group("Camera", tuple(PRESET_LABELS[p] for p in PRESETS))
            g.add_markdown(LEGEND)
        with g.add_folder("Capability", expand_by_default=False):
            self.cap_view = g.add_dropdown("Show", tuple(VIEW_LABELS[v] for v in VIEWS), initial_value="None")
            self.cap_text = g.add_markdown(CAP_PROMPT)
            self.cap_numbers = g.add_markdown("")
        with g.add_folder("Try one motor", expand_by_default=False):
            self.b_length = g.add_button("Move only the length motor")
            self.b_pitch = g.add_button("Move only the pitch motor")
            self.b_swing = g.add_button("Swing both (same foot swing)")
            self.b_stop = g.add_button("Stop", color="gray")
            self.tools = Timeline(s, "teach_motor")
            self.note = g.add_markdown("")
            self.speeds = g.add_markdown("")
        self._boxes = ((self.show_labels, "labels"), (self.show_axes, "joint_axes"), (self.show_knee, "knee"),
                       (self.show_axis, "axis"), (self.show_serial, "serial"))
        self._syncing = False
        for box, key in self._boxes:
            box.on_update(functools.partial(self._toggle, box, key))
        self.scene.on_display = self._show_display
        self.camera.on_click(lambda e: self._camera(str(e.target.value)))
        self.cap_view.on_update(lambda _: self._capability())
        self.cap_worker = LatestOnly(s, "teach-capability")
        self.b_length.on_click(lambda _: self.one_motor("length_only"))
        self.b_pitch.on_click(lambda _: self.one_motor("pitch_only"))
        self.b_swing.on_click(lambda _: self.swing_both())
        self.b_stop.on_click(lambda _: s.stop_animation())
        s.events.subscribe(AnimationFrame, self._count_twin)
        s.events.subscribe(PoseChanged, lambda _: self._capability_later())
        s.events.subscribe(DesignChanged, lambda _: setattr(self.speeds, "content", ""))  # old design's peaks
        self.scene.set_camera("three_quarter")

    # -- compatibility with the scene snapshot -----------------------------------------
    @property
    def serial_leg(self) -> LegView | None:
        """DecARt-S's leg view when it is shown."""
        return self.scene.serial.leg

    def _count_twin(self, e: AnimationFrame) -> None:
        if e.owner == "teach_twin":
            self.twin_frames += 1

    # -- scene options --------------------------------------------------------------------
    def _toggle(self, box: Any, key: str, _event: object) -> None:
        """A display checkbox changed: show or hide its part of the Teach scene."""
        if self._syncing:
            return
        self.scene.set_display(**{key: bool(box.value)})

    def _show_display(self, disp: Any) -> None:
        """The display changed (a checkbox or a lesson step): the checkboxes and the capability text follow it."""
        self._syncing = True
        try:
            for box, key in self._boxes:
                if bool(box.value) != bool(getattr(disp, key)):
                    box.value = bool(getattr(disp, key))  # type: ignore[misc]  # viser's setter
        finally:
            self._syncing = False
        if disp.capability == "none":
            self.cap_text.content = CAP_PROMPT_SERIAL if disp.serial else CAP_PROMPT

    def _camera(self, label: str) -> None:
        preset: Preset = next(p for p in PRESETS if PRESET_LABELS[p] == label)
        self.scene.set_camera(preset)

    def _capability(self) -> None:
        view: View = next(v for v in VIEWS if VIEW_LABELS[v] == self.cap_view.value)
        try:
            self.scene.set_display(capability=view)
        except DecartError as exc:  # the region of a design whose IK refuses every node, say
            self.cap_text.content = f"This view cannot be drawn for this design: {exc}"
            return
        self.cap_text.content = explain(view) if view != "none" else ""
        self._queue_numbers()

    def _capability_later(self) -> None:
        if self.scene.display.capability in ("velocity", "force"):
            self._queue_numbers()

    def _queue_numbers(self) -> None:
        """Recompute the numbers table off the session lock for the poses drawn now (shown if still current)."""
        with self.s.lock:
            want = self.scene.capability_request()

        def current() -> bool:  # same view, the same design object, the same poses drawn
            view, design, poses = self.scene.capability_request()
            return view == want[0] and design is want[1] and poses == want[2]

        self.cap_worker.submit(Job(compute=functools.partial(numbers_text, *want),
                                   show=functools.partial(setattr, self.cap_numbers, "content"), current=current))

    # -- free play ---------------------------------------------------------------------
    def one_motor(self, clip_name: str) -> None:
        """Only the leg-length (``length_only``) or only the leg-pitch motor (``pitch_only``) turns."""
        s = self.s
        self.speeds.content = ""  # the last twin swing's peaks: this clip is another motion
        with s.lock:
            clip = build_clip(s.design, clip_name)  # type: ignore[arg-type]
            q_rest = s.q
            caption = ("Only the **leg-length motor** turns: the ankle slides along the orange line; the knee gears "
                       "counter-rotate." if clip_name == "length_only" else
                       "Only the **leg-pitch motor** turns: the leg swings at a constant length.")
            self.tools.load(clip, lambda k: s.set_joints(clip.q_decart[k], source="animation"),  # type: ignore[index]
                            caption, repeats=1, owner="teach_motor",
                            on_end=lambda finished: finished and s.set_joints(q_rest, source="animation"))

    def swing_both(self) -> None:
        """Both legs follow the same sole swing (FAST's start and end points, slowed to 1.5 s)."""
        s = self.s
        with s.lock:
            self.show_serial.value = True  # type: ignore[misc]  # viser's setter; runs set_display(serial=True)
            if not self.scene.serial.shown:
                self.note.content = self.scene.serial.message
                return
            try:
                clip = twin(s.design)
                self.twin = twin_swing(s.design, duration_s=clip.duration_s, samples=len(clip.t_s))
            except DecartError as exc:
                self.note.content = f"Warning: the swing cannot be shown for this design: {exc}"
                return
            self.twin_frames = 0
            self._twin_clip = clip
            q_rest = s.q
            tw = self.twin

            def draw(k: int) -> None:
                joints = dict(zip(SERIAL_ACTUATED_JOINTS, (float(v) for v in tw.q_serial[k]), strict=True))
                s.events.publish(AnimationFrame(owner="teach_twin", frame=self.twin_frames + 1,
                                                serial_joints=joints))
                s.set_joints(tw.q_decart[k], source="twin")
                s.defer("teach_speeds", functools.partial(self._show_speeds, tw, k))

            def end(finished: bool) -> None:
                # The peaks stay once the legs stop (the table vanished with the animation, its point unread).
                s.defer("teach_speeds", lambda: setattr(self.speeds, "content", _peak_table(tw)))
                if finished:  # ran its repeats: back to where it started (a Stop leaves the legs where they are)
                    self.scene.release_serial()
                    s.set_joints(q_rest, source="animation")

            caption = (
                "Both soles follow **the same swing** (30° behind to 30° ahead, foot flat), each leg by its own IK. "
                "DecARt swings with its **pitch motor** and only trims its length; DecARt-S must **bend and "
                "stretch its knee** through the swing (speeds below)."
            )
            self.tools.load(clip, draw, caption, repeats=3, owner="teach_twin", on_end=end)

    def _show_speeds(self, tw: TwinSwing, k: int) -> None:
        if self.s.animation_owner != "teach_twin":
            return  # the swing ended before this text came due
        qd = dict(zip(tw.joints_decart, tw.qd_decart[k], strict=True))
        qs = dict(zip(tw.joints_serial, tw.qd_serial[k], strict=True))
        pd, ps = tw.peak_speed_decart_radps, tw.peak_speed_serial_radps
        lines = [
            f"**Motor speeds [rad/s]** at t = {tw.t_s[k]:.2f} s of {tw.t_s[-1]:.2f} s (peak over the swing)",
            "",
            "| motor | DecARt | DecARt-S |",
            "|---|---|---|",
        ]
        for label, jd, js in _SPEED_ROWS:
            lines.append(f"| {label} | {qd[jd]:+.2f} ({pd[jd]:.2f}) | {qs[js]:+.2f} ({ps[js]:.2f}) |")
        self.speeds.content = "\n".join(lines)

    def close(self) -> None:
        """Forget the clips (the session stops its animation)."""
        self.tools.close()
        self.lesson.timeline.close()


def _peak_table(tw: TwinSwing) -> str:
    """The peak motor speeds of both legs over a finished swing (what stays after the animation)."""
    pd, ps = tw.peak_speed_decart_radps, tw.peak_speed_serial_radps
    lines = [
        f"**Peak motor speeds [rad/s]** over the {tw.t_s[-1]:.2f} s swing (ended; *Swing both* plays it again)",
        "",
        "| motor | DecARt | DecARt-S |",
        "|---|---|---|",
    ]
    lines += [f"| {label} | {pd[jd]:.2f} | {ps[js]:.2f} |" for label, jd, js in _SPEED_ROWS]
    return "\n".join(lines)
