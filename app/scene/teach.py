"""Teach: why the leg is telescopic.

The leg axis (hip-pitch axis to the ankle), the foot's locus while only the
leg-length motor turns (a straight line through the hip-pitch axis: forward
kinematics over the leg-length range, the other joints held), animations that move
one motor only, and DecARt-S beside DecARt doing the same leg-pitch swing.
"""

from __future__ import annotations

import math

import numpy as np

from decart_kin.kinematics import forward_kinematics

from .. import lib
from .animate import Animator
from .leg import LegView
from .session import PoseUpdate, Session

AXIS_COLOR = (20, 20, 20)
LOCUS_COLOR = (240, 150, 0)
SERIAL_OFFSET_M = (0.0, -0.45, 0.0)  #: DecARt-S stands this far to the right of DecARt


class TeachPanel:
    def __init__(self, s: Session):
        self.s = s
        g = s.gui
        self.anim = Animator()
        self.serial_leg: LegView | None = None
        self.serial_label = None
        g.add_markdown(
            "**Quasi-telescopic:** turning only the leg-length motor moves the foot on a straight line "
            "through the hip-pitch axis (orange: the ankle's path), so swinging (leg-pitch motor) and "
            "lengthening are decoupled."
        )
        self.show_axis = g.add_checkbox("Show leg axis and length-motor locus", True)
        self.b_length = g.add_button("Move only the length motor")
        self.b_pitch = g.add_button("Move only the pitch motor")
        self.b_stop = g.add_button("Stop", color="gray")
        self.serial_ok = lib.available("serial")
        if self.serial_ok:
            self.show_serial = g.add_checkbox("Show DecARt-S beside (serial twin)", False)
            self.b_swing = g.add_button("Swing both (same leg-pitch swing)")
            self.show_serial.on_update(lambda _: self._toggle_serial())
            self.b_swing.on_click(lambda _: self._swing_both())
        else:
            g.add_markdown("**DecARt-S: not available yet** (`decart_kin.serial` is not in this build).")
        self.note = g.add_markdown("")
        self.axis = s.scene.add_line_segments(
            "/teach/axis", np.zeros((1, 2, 3), np.float32), np.array(AXIS_COLOR, np.uint8), thickness=0.004
        )
        self.locus = s.scene.add_line_segments(
            "/teach/locus", np.zeros((1, 2, 3), np.float32), np.array(LOCUS_COLOR, np.uint8), thickness=0.006
        )
        self.show_axis.on_update(lambda _: self._visibility())
        self.b_length.on_click(lambda _: self._one_motor(3))
        self.b_pitch.on_click(lambda _: self._one_motor(2))
        self.b_stop.on_click(lambda _: self.anim.stop())
        s.on_pose(self.on_pose)
        s.on_design(self.on_design)

    def _visibility(self) -> None:
        with self.s.lock:
            v = bool(self.show_axis.value)
            self.axis.visible = v
            self.locus.visible = v
            if self.s.last is not None:
                self.on_pose(self.s.last)

    def on_pose(self, u: PoseUpdate) -> None:
        if not self.show_axis.value:
            return
        d = self.s.design
        q = np.array(u.q)
        r = d.joints["leg_length"]
        sweep = np.repeat(q[None, :], 24, axis=0)
        sweep[:, 3] = np.linspace(r.lower, r.upper, 24)
        fk = forward_kinematics(d, np.vstack([q[None, :], sweep]))
        ankle = fk.ankle_m[0]
        self.axis.points = np.array([[np.zeros(3), 1.12 * ankle]], np.float32)
        ankles = fk.ankle_m[1:]  # the ankle (foot point): on the leg axis for every leg length
        self.locus.points = np.stack([ankles[:-1], ankles[1:]], axis=1).astype(np.float32)
        if self.serial_leg is not None:
            self._pose_serial(u.q)

    def on_design(self, design) -> None:
        if self.serial_leg is not None:
            self._remove_serial()
            self._add_serial()

    # one motor at a time ---------------------------------------------------
    def _one_motor(self, k: int) -> None:
        s = self.s
        q0 = list(s.q)
        d = s.design
        name = ("hip_yaw", "hip_roll", "leg_pitch", "leg_length")[k]
        r = d.joints[name]
        if k == 3:
            lo, hi = r.lower + 0.02, r.upper
            self.note.content = "Only the **leg-length motor** turns: the foot slides along the orange line."

            def value(t: float) -> float:
                return lo + (hi - lo) * 0.5 * (1 - math.cos(2 * math.pi * t / 3.0))
        else:
            amp = min(0.5, r.upper - q0[k], q0[k] - r.lower)
            self.note.content = "Only the **leg-pitch motor** turns: the leg swings at a constant length."

            def value(t: float) -> float:
                return q0[k] + amp * math.sin(2 * math.pi * t / 3.0)

        def frame(t: float) -> bool:
            if s.closed:
                return False
            q = list(q0)
            q[k] = value(t)
            s.set_joints(q, source="animation")
            return True

        self.anim.start(frame, duration_s=6.0, done=lambda: s.set_joints(q0, source="animation"))

    # DecARt-S beside ---------------------------------------------------------
    def _toggle_serial(self) -> None:
        with self.s.lock:
            if self.show_serial.value and self.serial_leg is None:
                self._add_serial()
                if self.s.last is not None:
                    self._pose_serial(self.s.last.q)
            elif not self.show_serial.value and self.serial_leg is not None:
                self._remove_serial()

    def _add_serial(self) -> None:
        from .urdf_scene import serial_urdf

        try:
            self.serial_leg = LegView(self.s.target, serial_urdf(self.s.design), "/decart_s", position=SERIAL_OFFSET_M)
        except Exception as exc:  # a converter being written may still refuse a design
            self.note.content = f"Warning: DecARt-S could not be built: {exc}"
            self.serial_leg = None
            return
        x, y, z = SERIAL_OFFSET_M
        self.serial_label = self.s.scene.add_label("/decart_s_label", "DecARt-S (serial)", position=(x, y, z + 0.2))
        self.s.scene.add_label("/decart_label", "DecARt", position=(0.0, 0.0, 0.2))

    def _remove_serial(self) -> None:
        if self.serial_leg is not None:
            self.serial_leg.remove()
            self.serial_leg = None
        if self.serial_label is not None:
            self.serial_label.remove()
            self.serial_label = None

    def _pose_serial(self, q) -> None:
        """DecARt-S with DecARt's hip and ankle joint angles, its knee stretched (it has no length motor)."""
        leg = self.serial_leg
        if leg is None:
            return
        vals = {
            "hip_yaw": q[0],
            "hip_roll": q[1],
            "leg_pitch": q[2],
            "knee": 0.0,
            "ankle_roll": q[4],
            "ankle_pitch": q[5],
        }
        leg.set_joints({n: vals.get(n, 0.0) for n in leg.actuated})

    def _swing_both(self) -> None:
        s = self.s
        with s.lock:
            self.show_serial.value = True
        self.s.set_joints([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], source="animation")
        tilt = math.radians(30.0)
        self.note.content = (
            "Both legs swing the same 60° with the leg-pitch motor (30° behind to 30° ahead): the same motors and "
            "masses; the FAST tab compares how fast each can do it."
        )

        def frame(t: float) -> bool:
            if s.closed:
                return False
            a = tilt * math.cos(math.pi * t / 1.5)
            s.set_joints([0.0, 0.0, a, 0.0, 0.0, -a], source="animation")
            return True

        self.anim.start(frame, duration_s=6.0)

    def close(self) -> None:
        self.anim.stop()
