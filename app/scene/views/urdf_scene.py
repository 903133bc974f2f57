"""yourdfpy URDF objects ready to draw (:class:`~app.scene.views.leg.LegView`; pure glue, no kinematics).

The objects are fresh copies from :func:`decart_kin.models.scene_robot`, the one way from a design to its models.

A scene node is named after its URDF frame, under its parent's node; a visual named
like its own link (the generated ``thigh``, ``shin``, ``foot``...) would take the
link frame's node name. The visuals are renamed ``<name>_visual`` here before the
scene graph is built.
"""

from __future__ import annotations

import yourdfpy

from decart_kin.design import Design
from decart_kin.models import scene_robot


def _viewable(robot: yourdfpy.Robot) -> yourdfpy.URDF:
    links = {link.name for link in robot.links} | {j.name for j in robot.joints}
    for link in robot.links:
        for v in link.visuals:
            if v.name is None or v.name in links:
                v.name = f"{v.name or link.name}_visual"
    return yourdfpy.URDF(robot=robot, build_scene_graph=True, load_meshes=False)


def decart_urdf(design: Design) -> yourdfpy.URDF:
    """A fresh (mutable: posing changes it) URDF object of the DecARt leg of ``design``."""
    return _viewable(scene_robot(design))


def serial_urdf(design: Design) -> yourdfpy.URDF:
    """A fresh (mutable) URDF object of the DecARt-S leg of ``design``."""
    return _viewable(scene_robot(design, serial=True))


def node_path(urdf: yourdfpy.URDF, frame: str, root: str) -> str:
    """The scene node name of a URDF frame (link or visual) under ``root``: ``root/visual/<ancestors>/<frame>``."""
    graph = urdf.scene.graph
    parts = []
    while frame != graph.base_frame:
        parts.append(frame)
        frame = graph.transforms.parents[frame]
    return "/".join([f"{root}/visual", *parts[::-1]])
