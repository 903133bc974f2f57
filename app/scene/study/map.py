"""The Study tab's map in the 3D scene: the study picture on an upright panel beside the leg, clickable.

viser's GUI images do not report clicks, its scene images do (with the click's ray). The map is
drawn as a scene image in the leg's sagittal plane, left of the leg as the side camera sees it, so
a person clicks a cell of the map (or a point of the FAST lines) and watches the leg beside it
change. :func:`ray_to_pixel` turns a click's ray into a pixel of the picture;
:meth:`decart_kin.study.picture.Picture.nearest` turns the pixel into a point.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from decart_kin.study.picture import Picture

from ..camera import frame_box, leg_box
from ..session import Session
from ..views.map_place import SIDE, WXYZ, MapPlacement, placement, ray_to_pixel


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
        self.click(event.ray_origin, event.ray_direction)

    def click(self, ray_origin: Any, ray_direction: Any) -> None:
        """What a click on the map does: the point nearest where the click's ray (world frame) meets it is picked."""
        picture, where = self.picture, self.where
        if picture is None or where is None:
            return
        px = ray_to_pixel(ray_origin, ray_direction, where, picture.size_px)
        index = None if px is None else picture.nearest(*px)
        if index is not None:
            self.on_pick(index)

    def remove(self) -> None:
        """Take the panel out of the scene."""
        if self._node is not None:
            self._node.remove()
            self._node = None
