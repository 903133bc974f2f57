"""yourdfpy URDF objects ready for :class:`viser.extras.ViserUrdf` (pure glue, no kinematics).

viser names a visual's scene node after the visual, under its link's node; a visual
named like its own link (the generated ``thigh``, ``shin``, ``foot``...) would replace
the link's frame node, and ``update_cfg`` then fails on a removed frame. The
visuals are renamed ``<name>_visual`` here before the scene graph is built.
"""

from __future__ import annotations

import io

import yourdfpy

from decart_kin.design import Design
from decart_kin.urdf_build import build_robot

from .. import lib


def _viewable(robot: yourdfpy.Robot) -> yourdfpy.URDF:
    links = {link.name for link in robot.links} | {j.name for j in robot.joints}
    for link in robot.links:
        for v in link.visuals:
            if v.name is None or v.name in links:
                v.name = f"{v.name or link.name}_visual"
    return yourdfpy.URDF(robot=robot, build_scene_graph=True, load_meshes=False)


def decart_urdf(design: Design) -> yourdfpy.URDF:
    """A fresh (mutable: ViserUrdf poses it) URDF object of the DecARt leg of ``design``."""
    return _viewable(build_robot(design))


def serial_urdf(design: Design) -> yourdfpy.URDF:
    """A fresh URDF object of DecARt-S, from :func:`decart_kin.serial.serial_urdf_bytes` (raises NotAvailable)."""
    data = lib.serial_urdf_bytes(design)
    parsed = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, load_meshes=False)
    return _viewable(parsed.robot)


def node_path(urdf: yourdfpy.URDF, link: str, root: str) -> str:
    """The viser node name ViserUrdf gives ``link`` under ``root`` (its ``/visual`` frame)."""
    graph = urdf.scene.graph
    parts = []
    while link != graph.base_frame:
        parts.append(link)
        link = graph.transforms.parents[link]
    return "/".join([f"{root}/visual", *parts[::-1]])
