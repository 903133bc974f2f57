"""The Study tab's map in the 3D scene: the study picture on an upright panel beside the leg, clickable.

viser's GUI images do not report clicks, its scene images do (with the click's ray). The map is
drawn as a scene image in the leg's sagittal plane, left of the leg as the side camera sees it, so
a person clicks a cell of the map (or a point of the FAST lines) and watches the leg beside it
change. :func:`ray_to_pixel` turns a click's ray into a pixel of the picture;
:meth:`decart_kin.study.picture.Picture.nearest` turns the pixel into a point.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from decart_kin.study.picture import Picture

from ..camera import frame_box, leg_box
from ..session import Session

#: Height of the map panel as a share of the leg's reach.
HEIGHT_OF_REACH = 1.1
#: Gap [m] between the leg's box and the map's right edge.
GAP_M = 0.08
#: The map's orientation: image columns along world +x, image rows along world -z (an upright panel
#: facing -y, the side camera). viser draws an image's pixel rows along the node's +y and columns
#: along +x, so this is a rotation of -90 degrees about x.
WXYZ = (math.cos(-math.pi / 4), math.sin(-math.pi / 4), 0.0, 0.0)
#: The side camera's view direction (from the robot's right).
SIDE = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class MapPlacement:
    """Where the map panel stands: centre ``position`` [m] (world), size ``width_m`` x ``height_m``."""

    position: tuple[float, float, float]
    width_m: float
    height_m: float

    @property
    def rotation(self) -> np.ndarray:
        """World-from-panel rotation matrix (columns: the panel's x, y and normal in the world)."""
        w, x, y, z = WXYZ
        return np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ])

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """The panel's bounding box [m] (lo, hi), world frame."""
        c = np.asarray(self.position)
        half = np.array([self.width_m / 2, 0.01, self.height_m / 2])
        return c - half, c + half

    def pixel_world(self, col_px: float, row_px: float, size_px: tuple[int, int]) -> np.ndarray:
        """World point [m] of a pixel of a ``size_px`` = (width, height) picture on the panel."""
        w, h = size_px
        local = np.array([(col_px / w - 0.5) * self.width_m, (row_px / h - 0.5) * self.height_m, 0.0])
        return np.asarray(self.position) + self.rotation @ local


def placement(reach_m: float, size_px: tuple[int, int]) -> MapPlacement:
    """The map panel left of the leg (side view), as tall as ``HEIGHT_OF_REACH`` of the reach, aspect of the picture."""
    height = HEIGHT_OF_REACH * reach_m
    width = height * size_px[0] / size_px[1]
    lo, _ = leg_box(reach_m, None)
    cx = float(lo[0]) - GAP_M - width / 2
    return MapPlacement(position=(cx, 0.0, -0.5 * reach_m), width_m=width, height_m=height)


def ray_to_pixel(origin: Any, direction: Any, where: MapPlacement, size_px: tuple[int, int]
                 ) -> tuple[float, float] | None:
    """(column, row) [px] where a click ray (world frame) meets the panel; None when it misses or runs parallel."""
    o, d = np.asarray(origin, float), np.asarray(direction, float)
    rot = where.rotation
    normal = rot[:, 2]
    denom = float(d @ normal)
    if abs(denom) < 1e-9:
        return None
    t = float((np.asarray(where.position) - o) @ normal) / denom
    if t < 0:
        return None
    local = rot.T @ (o + t * d - np.asarray(where.position))
    w, h = size_px
    col = (local[0] / where.width_m + 0.5) * w
    row = (local[1] / where.height_m + 0.5) * h
    if not (0 <= col <= w and 0 <= row <= h):
        return None
    return float(col), float(row)


class StudyMap:
    """The clickable map of one tab's study in its scene (hidden until a picture is shown)."""

    NAME = "/study_map"

    def __init__(self, s: Session, on_pick: Callable[[int], None]):
        """Nothing drawn yet; ``on_pick(index)`` runs (on viser's thread pool) when a point is clicked."""
        self.s = s
        self.on_pick = on_pick
        self.picture: Picture | None = None
        self.where: MapPlacement | None = None
        self.enabled = True
        self.clicks = 0  #: clicks on the map (on a point or not)
        self._node: Any = None

    def show(self, picture: Picture, frame_camera: bool = False) -> None:
        """Draw ``picture`` on the panel (replacing the last); ``frame_camera`` turns the camera to the leg and map."""
        reach = self.s.design.ankle_reach_m[1] + self.s.design.l4
        self.picture = picture
        self.where = where = placement(reach, picture.size_px)
        if self._node is None:
            self._node = self.s.scene.add_image(self.NAME, picture.image, where.width_m, where.height_m,
                                                format="png", wxyz=WXYZ, position=where.position,
                                                cast_shadow=False, receive_shadow=False, visible=self.enabled)
            self._node.on_click(self._clicked)
        else:
            self._node.image = picture.image
            self._node.render_width, self._node.render_height = where.width_m, where.height_m
            self._node.position = where.position
        if frame_camera:
            self.frame_camera()

    def set_enabled(self, on: bool) -> None:
        """Show or hide the panel (the picture is kept)."""
        self.enabled = on
        if self._node is not None:
            self._node.visible = on

    def frame_camera(self) -> None:
        """Turn this tab's camera to the side view framing the leg and the map."""
        cam = getattr(self.s.target, "camera", None)
        if cam is None or self.where is None:
            return
        reach = self.s.design.ankle_reach_m[1] + self.s.design.l4
        lo0, hi0 = leg_box(reach, None)
        lo1, hi1 = self.where.box()
        aspect = float(getattr(cam, "aspect", 1.6) or 1.6)
        view = frame_box(SIDE, np.minimum(lo0, lo1), np.maximum(hi0, hi1), aspect=aspect)
        with self.s.target.atomic():
            cam.position = view.position
            cam.look_at = view.look_at

    def _clicked(self, event: Any) -> None:
        self.clicks += 1
        picture, where = self.picture, self.where
        if picture is None or where is None:
            return
        px = ray_to_pixel(event.ray_origin, event.ray_direction, where, picture.size_px)
        index = None if px is None else picture.nearest(*px)
        if index is not None:
            self.on_pick(index)

    def remove(self) -> None:
        """Take the panel out of the scene."""
        if self._node is not None:
            self._node.remove()
            self._node = None
