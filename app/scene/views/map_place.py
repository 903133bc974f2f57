"""Where the Study tab's map panel stands beside the leg, and where a click's ray meets it (geometry, no viser).

The map (:class:`app.scene.study.map.StudyMap`) draws the study picture there; the part labels
(:mod:`app.scene.views.labels`) keep clear of it in the side views that frame the leg and the map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..camera import leg_box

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
