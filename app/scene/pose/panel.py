"""Pose: foot-target sliders (closed-form IK), a joint-space mode (one slider per motor), and a status line."""

from __future__ import annotations

from typing import Any

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import Design

from ..events import DesignChanged, PoseChanged
from ..session import Session
from ..target import PoseUpdate, Target, default_target

_TARGET_SLIDERS = (  # (field, label, min, max, step)
    ("x", "x forward [m]", -0.45, 0.45, 0.001),
    ("y", "y left [m]", -0.35, 0.35, 0.001),
    ("height", "height [m]", 0.1, 0.85, 0.001),
    ("roll", "roll [rad]", -0.8, 0.8, 0.001),
    ("pitch", "pitch [rad]", -1.0, 1.0, 0.001),
    ("yaw", "yaw [rad]", -0.8, 0.8, 0.001),
)


class PosePanel:
    """Drives the leg by a sole target or by its six motors; shows the sole pose, the joints and reachability."""

    MODES = ("Foot target (IK)", "Motors (joint space)")

    def __init__(self, s: Session):
        """Add the panel's controls to the current GUI container of ``s``."""
        self.s = s
        gui = s.gui
        self._sync = False
        self.mode = gui.add_dropdown(
            "Drive by",
            self.MODES,
            initial_value=self.MODES[0],
            hint="move the foot (closed-form IK) or each motor (FK)",
        )
        t = s.requested
        with gui.add_folder("Foot target (sole, hip frame)") as self.f_target:
            self.target_sliders = {
                f: gui.add_slider(label, lo, hi, step, getattr(t, f)) for f, label, lo, hi, step in _TARGET_SLIDERS
            }
        with gui.add_folder("Motors (joint space)", visible=False) as self.f_joints:
            self.joint_sliders = []
            for j, v in zip(ACTUATED_JOINTS, s.q, strict=True):
                r = s.design.joints[j]
                label = f"{j} [rad]" + (" (rods)" if j.startswith("ankle") else "")
                self.joint_sliders.append(gui.add_slider(label, r.lower, r.upper, 0.001, min(max(v, r.lower), r.upper)))
        self.stand = gui.add_button("Stand (reset the pose)")
        self.status = gui.add_markdown("")
        self.reach = gui.add_markdown("")

        for sl in self.target_sliders.values():
            sl.on_update(self._on_target_slider)
        for js in self.joint_sliders:
            js.on_update(self._on_joint_slider)
        self.mode.on_update(self._on_mode)
        self.stand.on_click(lambda _: self._stand())
        s.events.subscribe(PoseChanged, lambda e: self.on_pose(e.update))
        s.events.subscribe(DesignChanged, lambda e: self.on_design(e.design))

    # callbacks (viser's thread pool) -----------------------------------------
    def _on_target_slider(self, _event: Any) -> None:
        with self.s.lock:
            if self._sync:
                return
            v = {f: float(sl.value) for f, sl in self.target_sliders.items()}
        self.s.set_target(Target(**v), source="sliders")

    def _on_joint_slider(self, _event: Any) -> None:
        with self.s.lock:
            if self._sync:
                return
            q = [float(sl.value) for sl in self.joint_sliders]
        self.s.set_joints(q, source="joints")

    def _on_mode(self, _event: Any) -> None:
        joints = self.mode.value == self.MODES[1]
        self.f_joints.visible = joints
        self.f_target.visible = not joints

    def _stand(self) -> None:
        self.s.set_target(default_target(self.s.design), source="reset")

    # drawing (called under the session lock) --------------------------------
    def on_pose(self, u: PoseUpdate) -> None:
        """Leave the read-outs to the text thread (a drag is not slowed by text)."""
        self.s.defer("pose", lambda: self._show(u))

    def _show(self, u: PoseUpdate) -> None:
        self._sync = True
        try:
            if u.source not in ("sliders",):
                shown = u.requested if u.source == "gizmo" else u.reached
                for f, sl in self.target_sliders.items():
                    sl.value = min(max(getattr(shown, f), sl.min), sl.max)  # type: ignore[misc]  # viser's setter
            if u.source != "joints" or u.clamped:
                for js, v in zip(self.joint_sliders, u.q, strict=True):
                    js.value = min(max(v, js.min), js.max)  # type: ignore[misc]  # viser's setter
        finally:
            self._sync = False
        r = u.reached
        joints = " · ".join(f"{j} {v:+.3f}" for j, v in zip(ACTUATED_JOINTS, u.q, strict=True))
        self.status.content = (
            f"**Sole** x {r.x:+.3f} y {r.y:+.3f} height {r.height:.3f} m, "
            f"roll {r.roll:+.3f} pitch {r.pitch:+.3f} yaw {r.yaw:+.3f} rad  \n"
            f"**Joints [rad]** {joints}"
        )
        if u.clamped:
            self.reach.content = f"**Clamped to the joint range.** {u.message}. The leg shows the clamped angles."
        elif u.reachable:
            self.reach.content = "**Reachable**: the leg is at the target."
        else:
            self.reach.content = (
                f"**Out of reach.** {u.message}. The leg stays at the nearest reachable pose on the way "
                "(the red ball marks the target)."
            )

    def on_design(self, design: Design) -> None:
        """The joint sliders span the new design's joint ranges."""
        self._sync = True
        try:
            for js, j in zip(self.joint_sliders, ACTUATED_JOINTS, strict=True):
                r = design.joints[j]
                js.min, js.max = r.lower, r.upper
        finally:
            self._sync = False
