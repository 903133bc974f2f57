"""One leg in a viser scene: the URDF's meshes (ViserUrdf) and a cheap pose update.

``ViserUrdf.update_cfg`` re-poses the whole yourdfpy scene graph and re-sends every
frame (~2.2 ms here). A pose change only turns the moving joints' frames, each about
its fixed axis, so :meth:`LegView.set_joints` sends one orientation per moving
joint: ``R_origin · exp(axis · angle)`` (the transform ViserUrdf would send; mimic
joints follow their leader as the URDF's ``<mimic>`` says). Same picture, ~1 ms.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import viser
import viser.transforms as vtf
import yourdfpy
from viser.extras import ViserUrdf

from .urdf_scene import node_path


class LegView:
    """A leg drawn under ``root`` (``/leg``), posed by actuated joint name -> angle [rad]."""

    def __init__(
        self, target: viser.ViserServer | viser.ClientHandle, urdf: yourdfpy.URDF, root: str, position=(0.0, 0.0, 0.0)
    ):
        self.root = root
        self.urdf = urdf
        self.frame = target.scene.add_frame(root, show_axes=False, position=position)
        self.viser_urdf = ViserUrdf(target, urdf, root_node_name=root)
        self.actuated = tuple(self.viser_urdf.get_actuated_joint_names())
        self.viser_urdf.update_cfg(np.zeros(len(self.actuated)))  # places every frame once (the origins)
        self._moving = []
        self._last: dict[str, float] = {}
        frames = getattr(self.viser_urdf, "_joint_frames", None)
        joints = getattr(self.viser_urdf, "_joint_map_values", None)
        if frames is not None and joints is not None and len(frames) == len(joints):
            for joint, handle in zip(joints, frames, strict=False):
                if joint.type in ("revolute", "continuous"):
                    mimic = (
                        (joint.mimic.joint, float(joint.mimic.multiplier or 1.0), float(joint.mimic.offset or 0.0))
                        if joint.mimic is not None
                        else None
                    )
                    self._moving.append(
                        (
                            joint.name,
                            vtf.SO3.from_matrix(joint.origin[:3, :3]),
                            np.asarray(joint.axis, float),
                            mimic,
                            handle,
                        )
                    )
                elif joint.type != "fixed":  # prismatic or other: use the general path
                    self._moving = []
                    break

    def node(self, link: str) -> str:
        """The scene node name of a link (children drawn there move with it)."""
        return node_path(self.urdf, link, self.root)

    def set_joints_stock(self, values: Mapping[str, float]) -> None:
        """Pose the leg through viser's own ``ViserUrdf.update_cfg`` (the general path; the benchmark's baseline)."""
        self.viser_urdf.update_cfg(np.array([values[n] for n in self.actuated]))
        self._last.clear()

    def set_joints(self, values: Mapping[str, float]) -> None:
        """Pose the leg; ``values`` holds (at least) every actuated joint [rad]."""
        if not self._moving:
            self.set_joints_stock(values)
            return
        last = self._last
        for name, R0, axis, mimic, handle in self._moving:
            if mimic is None:
                a = values[name]
            else:
                leader, k, off = mimic
                a = k * values[leader] + off
            if last.get(name) != a:  # an unchanged joint sends nothing
                last[name] = a
                handle.wxyz = (R0 @ vtf.SO3.exp(axis * a)).wxyz

    def remove(self) -> None:
        """Remove the leg: its root frame, and with it every node ViserUrdf put below it.

        (``ViserUrdf.remove`` removes each joint frame after its parent went, and viser warns
        once per node about the redundant removals.)
        """
        self.frame.remove()
