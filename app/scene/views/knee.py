"""The geared knee drawn as two meshing spur gears that turn with the knee, and the 4-bar's parallel link.

The gear meshes come from :mod:`decart_kin.knee` (trimesh, from the design's knee
geometry). Each is a child of the link it is fixed to (upper gear: thigh, lower
gear: shin), so it turns with that link in the very scene update that poses the leg:
they counter-rotate about the two knee axes. The URDF's plain gear cylinders are
hidden (their nodes replaced by empty, hidden frames). The 4-bar is drawn as a
highlighted parallelogram outline (thigh, knee link, parallel bar, hip link), each
side fixed in its own link's frame, so it too moves with the leg by itself.
"""

from __future__ import annotations

import numpy as np
import viser

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import Design
from decart_kin.knee import four_bar_points, gear_mesh, knee_gear_pair

from ..theme import FOUR_BAR_GOLD, GEAR_STEEL, HIGHLIGHT_RGB
from .leg import LegView

_LENGTH = ACTUATED_JOINTS.index("leg_length")
#: Visuals of the generated URDF that these meshes replace.
URDF_GEAR_VISUALS = ("knee_gear_upper", "knee_gear_lower")
#: The link each side of the 4-bar outline belongs to, in :meth:`decart_kin.knee.FourBar.outline`'s order.
FOUR_BAR_LINKS = ("thigh", "knee_link", "parallel_bar", "hip_link")


class KneeView:
    """Gear meshes on the thigh and shin, and the 4-bar outline, of one DecARt leg view."""

    def __init__(self, scene: viser.SceneApi, leg: LegView, design: Design, visible: bool = True):
        """Add the gears under the leg's thigh and shin nodes and the 4-bar outline under its hip link."""
        self.scene = scene
        self.design = design
        self.leg = leg
        pair = knee_gear_pair(design)
        self.pair = pair
        for name in URDF_GEAR_VISUALS:  # hide the URDF's cylinders: the meshes below take their place
            scene.add_frame(f"{leg.node('knee_link')}/{name}", show_axes=False, visible=False)
        meshes = (gear_mesh(pair), gear_mesh(pair, lower=True))
        self.upper, self.lower = (
            scene.add_mesh_simple(
                f"{leg.node(link)}/teach_gear_{which}",
                m.vertices.astype(np.float32),
                m.faces.astype(np.uint32),
                color=GEAR_STEEL,
                position=tuple(at),
                visible=visible,
                cast_shadow=False,
            )
            for link, which, m, at in (
                ("thigh", "upper", meshes[0], pair.upper_in_thigh_m),
                ("shin", "lower", meshes[1], pair.lower_in_shin_m),
            )
        )
        # each side of the parallelogram is part of one link: drawn fixed in that link's frame, it moves with
        # the leg in the same browser frame (new segment points would be drawn a frame after the joints)
        poses = leg.link_poses()
        hip_inv = np.linalg.inv(poses["hip_link"])
        outline = self._outline(float(leg.last_angles.get("leg_length", 0.0)))
        self.four_bar: list[viser.LineSegmentsHandle] = []
        for link, seg in zip(FOUR_BAR_LINKS, outline, strict=True):
            T = np.linalg.inv(hip_inv @ poses[link])  # hip_link -> this link
            local = seg @ T[:3, :3].T + T[:3, 3]
            self.four_bar.append(scene.add_line_segments(
                f"{leg.node(link)}/teach_four_bar", local[None].astype(np.float32),
                np.array(FOUR_BAR_GOLD, np.uint8), thickness=0.012, visible=visible))

    def _outline(self, j3: float) -> np.ndarray:
        pts = four_bar_points(self.design, j3).outline()  # (4, 2, 3): thigh, knee-link side, bar, hip-link side
        side = np.array([0.0, -0.045, 0.0])  # drawn just beside the leg (the links sit at y = 0)
        return (pts + side).astype(np.float32)

    def _colour(self, rgb: tuple[int, int, int]) -> None:
        for h in (self.upper, self.lower):
            h.color = rgb

    def on_pose(self, q) -> None:
        """Nothing to redraw: the gears and the 4-bar's sides move with their links by themselves."""

    def set_visible(self, visible: bool) -> None:
        """Show or hide the gears and the 4-bar outline."""
        for h in (self.upper, self.lower, *self.four_bar):
            h.visible = visible

    def highlight(self, on: bool) -> None:
        """Draw the gears and the 4-bar in the highlight colour (a lesson step about them) or plainly."""
        self._colour(HIGHLIGHT_RGB if on else GEAR_STEEL)
        for side in self.four_bar:
            side.colors = np.array(HIGHLIGHT_RGB if on else FOUR_BAR_GOLD, np.uint8)
            side.thickness = 0.018 if on else 0.012

    def remove(self) -> None:
        """Remove the meshes and the outline (the leg's own nodes go with the leg)."""
        for h in (self.upper, self.lower, *self.four_bar):
            h.remove()
