"""The leg axis, the ankle's straight path, the swing arc, and DecARt-S's curved knee path, drawn apart.

In DecARt the ankle stays on the hip link's -z axis (the leg axis) at any leg length,
so the axis and the path the ankle takes while only the leg-length motor turns are
both fixed in the ``hip_link`` frame: the axis is a thin black line from the
hip-pitch axis to the ankle (its length follows the pose); the path is a wide,
dashed orange band between the shortest and the longest reach with end ticks, so
the axis shows through its gaps. The swing arc (only the pitch motor turns) is the
ankle's circle about the hip-pitch axis over the leg-pitch range, in the
``hip_roll_link`` frame. For DecARt-S the knee motor moves the ankle on an arc about
the knee, in its ``thigh`` frame.
"""

from __future__ import annotations

import numpy as np
import viser

from decart_kin import sole
from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import Design

from ..theme import AXIS_BLACK, AXIS_WIDTH_M, LOCUS_ORANGE, LOCUS_WIDTH_M, SWING_ARC_RGB
from .leg import LegView

_PITCH, _LENGTH = ACTUATED_JOINTS.index("leg_pitch"), ACTUATED_JOINTS.index("leg_length")
AXIS_OVERSHOOT = 1.06  #: the axis is drawn this far past the ankle
_DASHES = 9


def ankle_path_segments(design: Design) -> np.ndarray:
    """(n, 2, 3) dashes [m] of the ankle's straight path in the hip_link frame, plus two end ticks."""
    lo, hi = design.ankle_reach_m
    edges = np.linspace(lo, hi, 2 * _DASHES)
    dashes = [[(0.0, 0.0, -edges[2 * i]), (0.0, 0.0, -edges[2 * i + 1])] for i in range(_DASHES)]
    ticks = [[(-0.03, 0.0, -r), (0.03, 0.0, -r)] for r in (lo, hi)]
    return np.array(dashes + ticks, np.float32)


def _segments(pts: np.ndarray) -> np.ndarray:
    """(n-1, 2, 3) float32 segments joining consecutive points of ``pts`` (n, 3), as viser draws a polyline."""
    return np.stack([pts[:-1], pts[1:]], 1).astype(np.float32)


def swing_arc(design: Design, q, n: int = 40) -> np.ndarray:
    """(n-1, 2, 3) segments of :func:`decart_kin.sole.swing_arc` (the ankle's arc, hip_roll_link frame)."""
    return _segments(sole.swing_arc(design, q, n))


class AxisView:
    """Leg axis, ankle path and swing arc of one DecARt leg view."""

    def __init__(self, scene: viser.SceneApi, leg: LegView, design: Design, visible: bool = True):
        """Add the three overlays (the swing arc hidden until a step shows it)."""
        self.design = design
        hip = leg.node("hip_link")
        self.axis = scene.add_line_segments(
            f"{hip}/teach_leg_axis", np.zeros((1, 2, 3), np.float32), np.array(AXIS_BLACK, np.uint8),
            thickness=AXIS_WIDTH_M, visible=visible,
        )
        self.path = scene.add_line_segments(
            f"{hip}/teach_ankle_path", ankle_path_segments(design), np.array(LOCUS_ORANGE, np.uint8),
            thickness=LOCUS_WIDTH_M, visible=visible,
        )
        self.arc = scene.add_line_segments(
            f"{leg.node('hip_roll_link')}/teach_swing_arc", np.zeros((1, 2, 3), np.float32),
            np.array(SWING_ARC_RGB, np.uint8), thickness=0.008, visible=False,
        )
        self._j3: float | None = None

    def axis_points(self, q) -> np.ndarray:
        """(1, 2, 3) the axis segment [m] in the hip_link frame for pose ``q``."""
        la = self.design.leg_length(float(q[_LENGTH]))
        return np.array([[(0.0, 0.0, 0.0), (0.0, 0.0, -AXIS_OVERSHOOT * la)]], np.float32)

    def on_pose(self, q) -> None:
        """Follow a pose (only the leg length changes the drawings)."""
        j3 = float(q[_LENGTH])
        if j3 != self._j3:
            self._j3 = j3
            self.axis.points = self.axis_points(q)
            if self.arc.visible:
                self.arc.points = swing_arc(self.design, q)

    def show(self, axis: bool, path: bool, arc: bool = False, q=None) -> None:
        """Which overlays are visible (``q``: the pose the arc is drawn for)."""
        self.axis.visible, self.path.visible = axis, path
        if arc and q is not None:
            self.arc.points = swing_arc(self.design, q)
        self.arc.visible = arc

    def remove(self) -> None:
        """Remove the overlays."""
        for h in (self.axis, self.path, self.arc):
            h.remove()


def serial_knee_path(upper_m: np.ndarray, lower_m: np.ndarray, lo: float, hi: float, n: int = 40) -> np.ndarray:
    """(n-1, 2, 3) segments of :func:`decart_kin.sole.serial_knee_arc` (DecARt-S's ankle path, thigh frame)."""
    return _segments(sole.serial_knee_arc(upper_m, lower_m, lo, hi, n))
