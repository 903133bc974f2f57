"""3D labels naming the leg's parts: motors, joints, leg axis, ankle path, geared knee and 4-bar (toggle "labels").

Each label is a child of the link it names, placed in that link's frame, so it moves
with the leg in the same scene update and costs nothing per frame. The leg axis and
the ankle path both lie on the hip link's -z axis (the ankle stays on the leg axis), so
their labels are children of the hip link too.

Many parts meet at the hip (the hip axes, the pitch, length and both ankle motors, the
length joint, the top of the leg axis): their labels stand off their parts at staggered
heights, each with a thin leader line back to the part it names, so no two labels share
a spot in the three-quarter or the side view (a test holds every pair apart).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from decart_kin.design import Design

from .leg import LegView

Vec = tuple[float, float, float]
LEADER_RGB = (90, 90, 90)
LEADER_WIDTH_M = 0.002


@dataclass(frozen=True)
class LabelSpot:
    """A label: its key, text, the link it hangs on, its position [m] in that link's frame.

    ``part`` (same frame) is the point it names when the label stands off it; a leader line joins the two.
    """

    key: str
    text: str
    link: str
    position: Vec
    part: Vec | None = None


#: The leg-pitch motor's label (both legs: the motor sits beside the hip, on its +y side).
PITCH_MOTOR = LabelSpot("motor_pitch", "leg-pitch motor (swing)", "hip_roll_link", (0.07, 0.09, 0.14),
                        part=(0.0, 0.09, 0.02))


def decart_labels(design: Design) -> tuple[LabelSpot, ...]:
    """The labels of the DecARt leg (positions from the design's geometry)."""
    l1, l2, l3 = design.l1, design.l2, design.l3
    lo, hi = design.ankle_reach_m
    spots = [
        LabelSpot("hip", "hip: yaw, roll and pitch axes meet", "hip_roll_link", (-0.08, -0.06, 0.17),
                  part=(0.0, 0.0, 0.0)),
        PITCH_MOTOR,
        LabelSpot("motor_length", "leg-length motor", "hip_link", (0.09, -0.08, -l1 - 0.01),
                  part=(0.0, -0.08, -l1)),
        LabelSpot("joint_length", "leg-length joint", "hip_link", (0.10, 0.0, -l1 - 0.07),
                  part=(0.0, 0.0, -l1)),
        LabelSpot("knee", "geared knee (two meshing gears)", "knee_link", (0.05, 0.06, -0.5 * l3)),
        LabelSpot("four_bar", "4-bar: parallel link", "parallel_bar", (-0.02, -0.05, 0.45 * l2)),
        LabelSpot("ankle", "ankle: roll then pitch", "ankle_link", (0.04, 0.0, 0.0)),
        LabelSpot("leg_axis", "leg axis (hip-pitch axis to ankle)", "hip_link", (-0.04, 0.0, -1.9 * lo)),
        LabelSpot("ankle_path", "ankle path (length motor only)", "hip_link", (-0.04, 0.0, -0.5 * (lo + hi) - 0.03)),
    ]
    if design.rods is not None:
        g = design.rods
        z = -l1 + g.motor_height + 0.03
        for ch, sign, dz in (("a", 1.0, 0.09), ("b", -1.0, -0.05)):  # A (far side in the side view) higher
            spots.append(LabelSpot(f"motor_ankle_{ch}", f"ankle motor {ch.upper()}", "hip_link",
                                   (g.motor_x - 0.11, sign * 0.085, z + dz), part=(g.motor_x, sign * 0.085, z)))
    return tuple(spots)


def serial_labels(design: Design) -> tuple[LabelSpot, ...]:
    """The labels of DecARt-S (its merged ``thigh`` carries the motors; ``shin`` starts at the knee)."""
    return (
        LabelSpot("title", "DecARt-S (serial twin)", "hip_roll_link", (0.0, 0.0, 0.16)),
        PITCH_MOTOR,
        LabelSpot("motor_knee", "leg-length motor, drives the knee", "thigh", (0.0, -0.08, -design.l1)),
        LabelSpot("knee", "knee joint (one axis)", "shin", (0.05, 0.0, 0.0)),
        LabelSpot("ankle", "ankle: roll then pitch", "ankle_link", (0.04, 0.0, 0.0)),
    )


class PartLabels:
    """The labels of one leg view; ``set_visible`` is the "labels" toggle."""

    def __init__(self, scene: viser.SceneApi, leg: LegView, spots: tuple[LabelSpot, ...], visible: bool = True):
        """Add every label (and the leader line of a label standing off its part) under its link's node."""
        self.handles: dict[str, viser.LabelHandle] = {}
        self.leaders: dict[str, viser.LineSegmentsHandle] = {}
        for s in spots:
            node = leg.node(s.link)
            self.handles[s.key] = scene.add_label(
                f"{node}/teach_label_{s.key}",
                s.text,
                position=s.position,
                visible=visible,
                font_screen_scale=0.85,
                anchor="center-left",
            )
            if s.part is not None:
                self.leaders[s.key] = scene.add_line_segments(
                    f"{node}/teach_leader_{s.key}", np.array([[s.part, s.position]], np.float32),
                    np.array(LEADER_RGB, np.uint8), thickness=LEADER_WIDTH_M, visible=visible,
                )

    @property
    def texts(self) -> dict[str, str]:
        """Key -> text of every label (for tests and the panel's legend)."""
        return {k: h.text for k, h in self.handles.items()}

    def set_visible(self, visible: bool, only: tuple[str, ...] | None = None) -> None:
        """Show or hide the labels; with ``only``, show just those keys (a lesson step's parts)."""
        for k, h in self.handles.items():
            h.visible = visible and (only is None or k in only)
            if k in self.leaders:
                self.leaders[k].visible = h.visible

    def remove(self) -> None:
        """Remove the labels."""
        for h in self.handles.values():
            h.remove()
        for line in self.leaders.values():
            line.remove()
