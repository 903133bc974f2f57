"""Everything Teach draws in the 3D scene, kept in step with the session's pose, design and animation frames.

On DecARt: the leg axis and ankle path (:mod:`~app.scene.views.axis`), the geared knee
and the 4-bar (:mod:`~app.scene.views.knee`), part labels, motors by role and joint axes
(:mod:`~app.scene.views.labels`, :mod:`~app.scene.views.parts`); DecARt-S beside it
(:mod:`~app.scene.views.serial`); the capability views of both
(:mod:`~app.scene.views.capability`). Every drawing is updated from the
:class:`~app.scene.events.PoseChanged` event of the pose it belongs to, synchronously,
so inside an animation frame it joins that frame's atomic batch: nothing lags the leg.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from decart_kin.conventions import SERIAL_ACTUATED_JOINTS
from decart_kin.design import Design

from ..camera import Preset, preset_view
from ..events import AnimationFrame, DesignChanged, LessonFocus, PoseChanged
from ..session import Session
from ..target import PoseUpdate
from ..views.axis import AxisView
from ..views.capability import CapabilityView, LegKind, View, numbers_text
from ..views.knee import KneeView
from ..views.labels import PartLabels, decart_labels
from ..views.parts import JointAxes, MotorRoles, Role
from ..views.serial import SerialView
from .steps import Part

#: Pose sources whose DecARt-S pose comes with the animation frame (it does not follow DecARt's sole by IK).
DRIVEN_SOURCES = ("twin", "fast_replay", "animation")
_ROLE_OF: dict[str, Role] = {"pitch_motor": "swing", "length_motor": "length", "ankle_motors": "ankle"}
#: The labels a lesson step shows for each part it stresses.
LABELS_OF: dict[str, tuple[str, ...]] = {
    "leg_axis": ("leg_axis",),
    "ankle_path": ("ankle_path",),
    "gears": ("knee",),
    "four_bar": ("four_bar",),
    "length_motor": ("motor_length", "joint_length", "motor_knee"),
    "pitch_motor": ("motor_pitch", "hip"),
    "ankle_motors": ("motor_ankle_a", "motor_ankle_b", "ankle"),
    "serial_leg": ("title", "knee"),
}


@dataclass
class Display:
    """What the Teach tab shows (the checkboxes)."""

    labels: bool = True
    joint_axes: bool = False
    knee: bool = True
    axis: bool = True
    serial: bool = False
    capability: View = "none"


class TeachScene:
    """Teach's drawings of one session."""

    def __init__(self, s: Session):
        """Draw DecARt's overlays; DecARt-S and the capability views wait until shown."""
        self.s = s
        self.display = Display()
        self.preset: Preset = "three_quarter"
        view, offset = preset_view(self.preset, self._reach(), serial_shown=False)
        self.serial = SerialView(s, offset)
        self.capability = CapabilityView(s.scene)
        self.driven = False  #: an animation poses DecARt-S itself
        self.label_focus: tuple[str, ...] | None = None  #: the label keys a lesson step shows (None: all)
        #: called with the display after every change (the Teach panel keeps its checkboxes in step with a lesson's)
        self.on_display: Callable[[Display], None] | None = None
        self._build()
        s.events.subscribe(PoseChanged, lambda e: self.on_pose(e.update))
        s.events.subscribe(DesignChanged, lambda _: self._rebuild())
        s.events.subscribe(AnimationFrame, self._on_frame)

    def _reach(self) -> float:
        return self.s.design.ankle_reach_m[1] + self.s.design.l4

    def _build(self) -> None:
        s, d, disp = self.s, self.s.design, self.display
        self.axis = AxisView(s.scene, s.leg, d, visible=disp.axis)
        self.knee = KneeView(s.scene, s.leg, d, visible=disp.knee)
        self.labels = PartLabels(s.scene, s.leg, decart_labels(d, (s.requested,)), visible=disp.labels)  # the pose kept
        self.motors = MotorRoles(s.scene, s.leg, d)
        self.joint_axes = JointAxes(s.scene, s.leg, s.leg.urdf)
        self.joint_axes.set_visible(disp.joint_axes)
        self.capability.attach("decart", s.leg.root)
        self.capability.set_view(disp.capability, d)

    def _rebuild(self) -> None:
        """The leg was rebuilt for a new design: its children went with the old one; draw them again."""
        self.capability.forget()
        self._build()
        self.serial.rebuild()  # its labels laid out for the kept sole target too
        if self.serial.labels is not None:
            self.serial.labels.set_visible(self.display.labels, self.label_focus)
        if self.serial.leg is not None:
            self.capability.attach("serial", self.serial.leg.root)
            self.capability.set_view(self.display.capability, self.s.design)

    # -- per pose (under the session lock; inside an animation's atomic batch) -------
    def on_pose(self, u: PoseUpdate) -> None:
        """Redraw every overlay from this pose."""
        self.axis.on_pose(u.q)
        self.knee.on_pose(u.q)
        self.labels.follow()
        if self.serial.shown and not (self.driven and u.source in DRIVEN_SOURCES):
            self.serial.follow(u)
        self._capability(u.q)

    def _capability(self, q) -> None:
        if self.display.capability not in ("velocity", "force"):
            return
        d = self.s.design
        self.capability.on_pose("decart", d, q)
        if self.serial.shown and self.serial.q is not None:
            self.capability.on_pose("serial", d, self.serial.q)

    def capability_numbers(self) -> str:
        """The table comparing both legs' capability at the poses drawn (computed now; the panel: off the lock)."""
        return numbers_text(*self.capability_request())

    def capability_request(self) -> tuple[View, Design, dict[LegKind, tuple[float, ...]]]:
        """What the capability table is for now: (view, design, pose of each leg drawn); take it under the lock."""
        return self.display.capability, self.s.design, self.capability.poses()

    def _on_frame(self, e: AnimationFrame) -> None:
        print('FRAME', e.owner, e.serial_joints is not None, flush=True)
        if e.serial_joints is not None:
            self.driven = True
            self.serial.set_joints(e.serial_joints)
            if self.display.capability in ("velocity", "force") and self.s.last is not None:
                self._capability(self.s.last.q)

    def set_serial_q(self, q) -> None:
        """Pose DecARt-S by its joints [rad] (SERIAL_ACTUATED_JOINTS order), e.g. from a lesson clip."""
        self.driven = True
        self.serial.set_joints(dict(zip(SERIAL_ACTUATED_JOINTS, (float(v) for v in q), strict=True)))

    def release_serial(self) -> None:
        """DecARt-S follows DecARt's sole again (an animation that drove it ended)."""
        self.driven = False
        if self.serial.shown and self.s.last is not None:
            self.serial.follow(self.s.last)

    # -- display options ----------------------------------------------------------
    def set_display(self, **changes: object) -> None:
        """Change display options (keys of :class:`Display`) and redraw what they touch."""
        with self.s.lock:
            for k, v in changes.items():
                setattr(self.display, k, v)
            disp = self.display
            was_shown = self.serial.shown
            self.labels.set_visible(disp.labels, self.label_focus)
            if self.serial.labels is not None:
                self.serial.labels.set_visible(disp.labels, self.label_focus)
            self.joint_axes.set_visible(disp.joint_axes)
            if self.serial.axes is not None:
                self.serial.axes.set_visible(disp.joint_axes)
            self.knee.set_visible(disp.knee)
            self.axis.show(disp.axis, disp.axis)
            if disp.serial and not self.serial.shown:
                if self.serial.show(disp.labels, disp.joint_axes) and self.serial.leg is not None:
                    if self.serial.labels is not None:
                        self.serial.labels.set_visible(disp.labels, self.label_focus)
                    self.capability.attach("serial", self.serial.leg.root)
                    if self.s.last is not None:
                        self.serial.follow(self.s.last)
            elif not disp.serial and self.serial.shown:
                self.capability.detach("serial")
                self.serial.hide()
            if self.serial.shown != was_shown:  # the view frames the leg(s) now shown (DecARt-S stood off-screen)
                self.set_camera(self.preset)
            self.capability.set_view(disp.capability, self.s.design)
            if self.s.last is not None:
                self._capability(self.s.last.q)
            if self.on_display is not None:
                self.on_display(disp)

    def set_camera(self, preset: Preset) -> None:
        """Move this tab's camera to a preset and DecARt-S beside DecARt for that view."""
        with self.s.lock:
            self.preset = preset
            cam = getattr(self.s.target, "camera", None)
            current = None if cam is None or preset != "fit" else np.subtract(cam.look_at, cam.position)
            aspect = float(getattr(cam, "aspect", 1.6) or 1.6) if cam is not None else 1.6
            view, offset = preset_view(preset, self._reach(), self.serial.shown, current=current, aspect=aspect,
                                       decart_shown=bool(self.s.leg.frame.visible))
            self.serial.place(offset)
            if cam is not None:
                with self.s.target.atomic():
                    cam.position = view.position
                    cam.look_at = view.look_at

    def highlight(self, parts: tuple[Part, ...]) -> None:
        """Stress the parts a lesson step talks about (empty: every part plain)."""
        with self.s.lock:
            roles = tuple(_ROLE_OF[p] for p in parts if p in _ROLE_OF)
            self.motors.highlight(roles)
            if self.serial.motors is not None:
                self.serial.motors.highlight(roles)
            self.knee.highlight("gears" in parts or "four_bar" in parts)
            focus = bool(parts)
            axis = not focus or "leg_axis" in parts or "ankle_path" in parts
            path = not focus or "ankle_path" in parts
            q = self.s.last.q if self.s.last is not None else None
            self.axis.show(axis and self.display.axis, path and self.display.axis, arc="swing_arc" in parts, q=q)
            self.axis.axis.thickness = 0.008 if "leg_axis" in parts else 0.004
            if self.serial.knee_path is not None:
                self.serial.knee_path.visible = "serial_knee_path" in parts
            self.label_focus = tuple(k for p in parts for k in LABELS_OF.get(p, ())) if parts else None
            self.labels.set_visible(self.display.labels, self.label_focus)
            if self.serial.labels is not None:
                self.serial.labels.set_visible(self.display.labels, self.label_focus)
            self.s.events.publish(LessonFocus(parts=tuple(parts)))

    def visible_labels(self) -> tuple[str, ...]:
        """The texts of the part labels shown now (both legs)."""
        out = [h.text for h in self.labels.handles.values() if h.visible]
        if self.serial.labels is not None:
            out += [h.text for h in self.serial.labels.handles.values() if h.visible]
        return tuple(out)

    def close(self) -> None:
        """Nothing to stop (the session's animation is the session's)."""
