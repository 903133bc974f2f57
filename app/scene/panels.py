"""The GUI of one tab: a tab group with the Pose, Rods, Teach, Design, FAST and Export panels."""

from __future__ import annotations

from decart_kin.conventions import ACTUATED_JOINTS

from .session import PoseUpdate, Session, Target

INTRO = (
    "**DecARt leg explorer.** Drag the gizmo on the foot or move the sliders: the closed-form IK "
    "poses the leg. Blue/red lines are the ankle rods that carry the load. "
    "API: [/docs](/docs)."
)

_TARGET_SLIDERS = (  # (field, label, min, max, step)
    ("x", "x forward [m]", -0.45, 0.45, 0.001),
    ("y", "y left [m]", -0.35, 0.35, 0.001),
    ("height", "height [m]", 0.1, 0.85, 0.001),
    ("roll", "roll [rad]", -0.8, 0.8, 0.001),
    ("pitch", "pitch [rad]", -1.0, 1.0, 0.001),
    ("yaw", "yaw [rad]", -0.8, 0.8, 0.001),
)


class PosePanel:
    """Foot-target sliders (IK), a joint-space mode (one slider per motor), and a status line."""

    MODES = ("Foot target (IK)", "Motors (joint space)")

    def __init__(self, s: Session):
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
            for j, v in zip(ACTUATED_JOINTS, s.q, strict=False):
                r = s.design.joints[j]
                label = f"{j} [rad]" + (" (rods)" if j.startswith("ankle") else "")
                self.joint_sliders.append(gui.add_slider(label, r.lower, r.upper, 0.001, min(max(v, r.lower), r.upper)))
        self.stand = gui.add_button("Stand (reset the pose)")
        self.status = gui.add_markdown("")
        self.reach = gui.add_markdown("")

        for sl in self.target_sliders.values():
            sl.on_update(self._on_target_slider)
        for sl in self.joint_sliders:
            sl.on_update(self._on_joint_slider)
        self.mode.on_update(self._on_mode)
        self.stand.on_click(lambda _: self._stand())
        s.on_pose(self.on_pose)
        s.on_design(self.on_design)

    # callbacks (viser's thread pool) -----------------------------------------
    def _on_target_slider(self, _event) -> None:
        with self.s.lock:
            if self._sync:
                return
            v = {f: float(sl.value) for f, sl in self.target_sliders.items()}
        self.s.set_target(Target(**v), source="sliders")

    def _on_joint_slider(self, _event) -> None:
        with self.s.lock:
            if self._sync:
                return
            q = [float(sl.value) for sl in self.joint_sliders]
        self.s.set_joints(q, source="joints")

    def _on_mode(self, _event) -> None:
        joints = self.mode.value == self.MODES[1]
        self.f_joints.visible = joints
        self.f_target.visible = not joints

    def _stand(self) -> None:
        from .session import default_target

        self.s.set_target(default_target(self.s.design), source="reset")

    # drawing (called under the session lock) --------------------------------
    def on_pose(self, u: PoseUpdate) -> None:
        self.s.defer("pose", lambda: self._show(u))

    def _show(self, u: PoseUpdate) -> None:
        self._sync = True
        try:
            if u.source not in ("sliders",):
                shown = u.requested if u.source == "gizmo" else u.reached
                for f, sl in self.target_sliders.items():
                    sl.value = min(max(getattr(shown, f), sl.min), sl.max)
            if u.source != "joints":
                for sl, v in zip(self.joint_sliders, u.q, strict=False):
                    sl.value = min(max(v, sl.min), sl.max)
        finally:
            self._sync = False
        r = u.reached
        joints = " · ".join(f"{j} {v:+.3f}" for j, v in zip(ACTUATED_JOINTS, u.q, strict=False))
        self.status.content = (
            f"**Sole** x {r.x:+.3f} y {r.y:+.3f} height {r.height:.3f} m, "
            f"roll {r.roll:+.3f} pitch {r.pitch:+.3f} yaw {r.yaw:+.3f} rad  \n"
            f"**Joints [rad]** {joints}"
        )
        if u.reachable:
            self.reach.content = "**Reachable**: the leg is at the target."
        else:
            self.reach.content = (
                f"**Out of reach.** {u.message}. The leg stays at the nearest reachable pose on the way "
                "(the red ball marks the target)."
            )

    def on_design(self, design) -> None:
        self._sync = True
        try:
            for sl, j in zip(self.joint_sliders, ACTUATED_JOINTS, strict=False):
                r = design.joints[j]
                sl.min, sl.max = r.lower, r.upper
        finally:
            self._sync = False


def build_panels(s: Session) -> list:
    """Every panel of one tab, in a tab group."""
    from .design_panel import DesignPanel
    from .export_panel import ExportPanel
    from .fast_panel import FastPanel
    from .rods_overlay import RodsOverlay
    from .teach import TeachPanel

    s.gui.add_markdown(INTRO)
    tabs = s.gui.add_tab_group()
    panels: list = []
    with tabs.add_tab("Pose"):
        panels.append(PosePanel(s))
    with tabs.add_tab("Rods"):
        panels.append(RodsOverlay(s))
    with tabs.add_tab("Teach"):
        panels.append(TeachPanel(s))
    with tabs.add_tab("Design"):
        panels.append(DesignPanel(s))
    with tabs.add_tab("FAST"):
        panels.append(FastPanel(s))
    with tabs.add_tab("Export"):
        panels.append(ExportPanel(s))
    return panels
