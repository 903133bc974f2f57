"""The GUI of one tab: a tab group with the Pose, Rods, Teach, Design, FAST, Export, Study and Walk panels.

:func:`build_panels` is the only place that knows every panel; the panels know only
their session (and talk through its events).
"""

from __future__ import annotations

from dataclasses import dataclass

from .compare.panel import ComparePanel
from .design.panel import DesignPanel
from .export.panel import ExportPanel
from .fast.panel import FastPanel
from .named_poses import NamedPosesBox
from .pose.panel import PosePanel
from .rods.panel import RodsOverlay
from .session import Session
from .study.panel import StudyPanel
from .teach.panel import TeachPanel
from .walk import WalkPanel

INTRO = (
    "**DecARt leg explorer.** Drag the gizmo on the foot or move the sliders: the closed-form IK "
    "poses the leg. Blue/red lines are the ankle rods that carry the load. "
    "API: [/docs](/docs)."
)


@dataclass(frozen=True)
class Panels:
    """The panels of one tab (the server reads them for ``GET /api/scene``)."""

    pose: PosePanel
    rods: RodsOverlay
    teach: TeachPanel
    design: DesignPanel
    fast: FastPanel
    compare: ComparePanel
    export: ExportPanel
    study: StudyPanel
    named_poses: NamedPosesBox  #: the named poses on the Pose tab (the Rods tab has its own)
    walk: WalkPanel | None = None  #: the Walk tab


def build_panels(s: Session) -> Panels:
    """Every panel of one tab, in a tab group; then the session draws its first pose."""
    s.gui.add_markdown(INTRO)
    tabs = s.gui.add_tab_group()
    with tabs.add_tab("Pose"):
        pose = PosePanel(s)
        named = NamedPosesBox(s, "pose")
    with tabs.add_tab("Rods"):
        rods = RodsOverlay(s)
    with tabs.add_tab("Teach"):
        teach = TeachPanel(s)
    with tabs.add_tab("Design"):
        design = DesignPanel(s)
    with tabs.add_tab("FAST"):
        fast = FastPanel(s)
    with tabs.add_tab("A/B"):
        compare = ComparePanel(s)
    with tabs.add_tab("Export"):
        export = ExportPanel(s)
    with tabs.add_tab("Study"):
        study = StudyPanel(s)
    with tabs.add_tab("Walk"):
        walk = WalkPanel(s)
    s.start()
    return Panels(pose=pose, rods=rods, teach=teach, design=design, fast=fast, compare=compare, export=export,
                  study=study, named_poses=named, walk=walk)
