"""Camera presets (side, front, three-quarter, fit) and where DecARt-S stands beside DecARt for each.

Pure geometry, no viser: a :class:`CameraView` is a position and a look-at point [m]
in the world frame (x forward, y left, z up; DecARt's hip-pitch axis at the origin).
DecARt-S stands *beside* DecARt as the camera sees it: offset along the view's
horizontal right direction, so both legs are at the same depth and look the same size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

Preset = Literal["side", "front", "three_quarter", "fit"]
PRESETS: tuple[Preset, ...] = ("side", "front", "three_quarter", "fit")
PRESET_LABELS: dict[Preset, str] = {
    "side": "Side (sagittal)",
    "front": "Front",
    "three_quarter": "Three-quarter",
    "fit": "Fit to the leg(s)",
}
#: Distance [m] between DecARt's and DecARt-S's hip-pitch axes, across the view, for legs up to
#: :data:`SERIAL_GAP_REACH_M` long (the shipped design's 0.77 m); longer legs stand apart in proportion.
SERIAL_GAP_M = 0.9
SERIAL_GAP_REACH_M = 0.77
#: View directions (from the camera to the scene), unit after normalisation.
_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "side": (0.0, 1.0, 0.0),  # from the robot's right (-y): x (forward) points right on screen
    "front": (-1.0, 0.0, 0.0),  # from ahead of the robot
    "three_quarter": (-0.62, 0.74, 0.16),  # front-right, slightly from below the hip
}
FOV_RAD = math.radians(75.0)  #: viser's default vertical field of view
_MARGIN = 1.15
#: Share of the window's width the GUI panel covers on the right (the legs are framed in the rest).
PANEL_FRACTION = 0.31


@dataclass(frozen=True)
class CameraView:
    """A camera pose: ``position`` and ``look_at`` [m], world frame (z up)."""

    position: tuple[float, float, float]
    look_at: tuple[float, float, float]

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from the camera to the look-at point."""
        d = np.subtract(self.look_at, self.position)
        return d / np.linalg.norm(d)


def right_of(direction: np.ndarray) -> np.ndarray:
    """The horizontal unit vector pointing right on screen for a camera looking along ``direction`` (z up)."""
    r = np.cross(np.asarray(direction, float), [0.0, 0.0, 1.0])
    n = np.linalg.norm(r)
    return r / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])


def serial_gap_m(reach_m: float) -> float:
    """Distance [m] between the two legs' hip-pitch axes for legs ``reach_m`` long (hip-pitch axis to sole).

    The legs' boxes (:func:`leg_box`) are 0.9 reach wide, and the camera steps back in proportion to
    the reach, so the labels' text grows with it too: the gap grows with the reach above the shipped leg's.
    """
    return SERIAL_GAP_M * max(1.0, reach_m / SERIAL_GAP_REACH_M)


def serial_offset(direction: np.ndarray, reach_m: float = SERIAL_GAP_REACH_M) -> tuple[float, float, float]:
    """Where DecARt-S's root goes [m] so it stands right of DecARt at the same depth for a view ``direction``."""
    r = serial_gap_m(reach_m) * right_of(direction)
    return (float(r[0]), float(r[1]), 0.0)


def frame_box(direction: np.ndarray, lo: np.ndarray, hi: np.ndarray, aspect: float = 1.6,
              fov_rad: float = FOV_RAD, panel: float = PANEL_FRACTION) -> CameraView:
    """A camera looking along ``direction`` that shows the box [lo, hi] [m] whole (pinhole, vertical ``fov_rad``).

    The box is framed in the left ``1 - panel`` of the window (the GUI panel covers the rest): the camera
    is shifted right so the box's centre appears in the middle of the free part.
    """
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    centre = 0.5 * (np.asarray(lo, float) + np.asarray(hi, float))
    half = 0.5 * (np.asarray(hi, float) - np.asarray(lo, float))
    right = right_of(d)
    up = np.cross(right, d)
    corners = centre + half * np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
    rel = corners - centre
    w = np.abs(rel @ right).max()
    h = np.abs(rel @ up).max()
    depth = np.abs(rel @ d).max()
    t = math.tan(0.5 * fov_rad)
    free = max(aspect * (1.0 - panel), 0.2)
    dist = _MARGIN * max(h / t, w / (t * free)) + depth
    half_width = (dist - depth) * t * aspect  # half the window's width at the box's front face [m]
    shift = panel * half_width * right  # the box's centre moves to the middle of the free part
    pos, look = centre - dist * d + shift, centre + shift
    return CameraView(position=tuple(float(v) for v in pos), look_at=tuple(float(v) for v in look))  # type: ignore[arg-type]


def leg_box(reach_m: float, serial_at: tuple[float, float, float] | None,
            decart: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A box [m] around DecARt (unless ``decart`` is False) and DecARt-S at ``serial_at`` (when shown)."""
    lo0 = np.array([-0.45 * reach_m, -0.15, -1.05 * reach_m])
    hi0 = np.array([0.45 * reach_m, 0.15, 0.12])
    boxes = [(lo0, hi0)] if decart or serial_at is None else []
    if serial_at is not None:
        s = np.asarray(serial_at, float)
        boxes.append((lo0 + s, hi0 + s))
    return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)


def preset_view(preset: Preset, reach_m: float, serial_shown: bool, current: np.ndarray | None = None,
                aspect: float = 1.6, decart_shown: bool = True) -> tuple[CameraView, tuple[float, float, float]]:
    """(camera, DecARt-S offset) for a preset; ``fit`` keeps the ``current`` view direction (or three-quarter).

    The camera frames the legs shown: DecARt (unless ``decart_shown`` is False) and DecARt-S beside it.
    """
    if preset == "fit":
        direction = np.asarray(current, float) if current is not None else np.array(_DIRECTIONS["three_quarter"])
    else:
        direction = np.array(_DIRECTIONS[preset])
    offset = serial_offset(direction, reach_m)
    lo, hi = leg_box(reach_m, offset if serial_shown else None, decart=decart_shown)
    return frame_box(direction, lo, hi, aspect=aspect), offset
