"""Buttons for the named poses (stretched, half-sitting, crouched, ankle moved at full compaction).

The poses come from :func:`decart_kin.poses.named_poses` (their one home); a click poses the
leg by its six actuated joints through the session, like the joint sliders do.
"""

from __future__ import annotations

from decart_kin.poses import NamedPose, named_poses

from .session import Session


class NamedPosesBox:
    """A button group of the named poses in the current GUI container of ``s``."""

    def __init__(self, s: Session, where: str):
        """Add the buttons; ``where`` names the tab.

        No hint: viser shows a button group's hint over the control above it while the pointer rests on a
        button, and above these buttons is the knee slider a person reaches for next.
        """
        self.s = s
        self.where = where
        self.labels = tuple(p.label for p in named_poses(s.design))
        self.group = s.gui.add_button_group("Named poses", self.labels)
        self.group.on_click(lambda e: self.go(str(e.target.value)))
        self.last: NamedPose | None = None  #: the pose last applied

    def go(self, label: str) -> None:
        """Pose the leg at the named pose with this label (or key)."""
        with self.s.lock:
            for p in named_poses(self.s.design):
                if label in (p.label, p.name):
                    self.s.stop_animation()
                    self.last = p
                    self.s.set_joints(p.joints, source="joints")
                    return
