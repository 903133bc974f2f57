"""One leg in a viser scene, drawn from its yourdfpy URDF with viser's public scene API, and posed cheaply.

The leg is a root frame, one frame per URDF joint (named like
:func:`~app.scene.views.urdf_scene.node_path`: child links nest under their parents) and
the link meshes under their link's frame. A pose change only turns the moving
joints' frames about their fixed axes, so :meth:`LegView.set_joints` sends one
orientation per moving joint: ``R_origin · exp(axis · angle)`` (mimic joints
follow their leader as the URDF's ``<mimic>`` says). :meth:`LegView.set_joints_general`
re-poses through yourdfpy's scene graph and re-sends every joint frame, as
``viser.extras.ViserUrdf.update_cfg`` does (the benchmark's baseline).
"""

from __future__ import annotations

import hashlib
import io
import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import trimesh
import viser
import viser.transforms as vtf
import yourdfpy

from ..quaternions import Quat, turned_wxyz
from ..theme import RGB
from .urdf_scene import node_path

GLB_CACHE_SIZE = 256  #: link meshes whose GLB export is kept (a design change mostly redraws the same meshes)
_glb_cache: OrderedDict[bytes, bytes] = OrderedDict()
_glb_lock = threading.Lock()


def glb_bytes(mesh: trimesh.Trimesh) -> bytes:
    """The GLB export of ``mesh`` (what ``add_mesh_trimesh`` sends), cached by the mesh's content.

    The key hashes the vertices, the faces and the colours; a design change that leaves a
    link's shape and colour as they were (a mass, a motor, most lengths for most links)
    reuses the export instead of running trimesh's GLB writer again.
    """
    visual = mesh.visual
    if not isinstance(visual, trimesh.visual.ColorVisuals) or visual.kind not in ("vertex", "face"):
        return _export_glb(mesh)  # a texture, a material or no colour: no content key, export every time
    h = hashlib.blake2b(digest_size=20)
    colors = visual.vertex_colors if visual.kind == "vertex" else visual.face_colors
    for part in (mesh.vertices, mesh.faces, colors):
        a = np.ascontiguousarray(part)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    h.update(str(visual.kind).encode())
    key = h.digest()
    with _glb_lock:
        data = _glb_cache.get(key)
        if data is not None:
            _glb_cache.move_to_end(key)
            return data
    data = _export_glb(mesh)
    with _glb_lock:
        _glb_cache[key] = data
        while len(_glb_cache) > GLB_CACHE_SIZE:
            _glb_cache.popitem(last=False)
    return data


def _export_glb(mesh: trimesh.Trimesh) -> bytes:
    with io.BytesIO() as buf:
        mesh.export(buf, file_type="glb")
        return buf.getvalue()


@dataclass(frozen=True)
class _MovingJoint:
    name: str
    origin: Quat  #: wxyz of the joint origin's rotation
    axis: tuple[float, float, float]  #: unit axis
    scale: float  #: the URDF axis' length (the angle is scaled by it, as exp(axis * angle) does)
    mimic: tuple[str, float, float] | None  #: (leader, multiplier, offset)
    frame: viser.FrameHandle


class LegView:
    """A leg drawn under ``root`` (e.g. ``/leg``), posed by actuated joint name -> angle [rad]."""

    def __init__(
        self,
        target: viser.ViserServer | viser.ClientHandle,
        urdf: yourdfpy.URDF,
        root: str,
        position: tuple[float, float, float] = (0.0, 0.0, 0.0),
        color: RGB | None = None,
        opacity: float | None = None,
    ):
        """Draw ``urdf`` (a scene-graph URDF, see :mod:`app.scene.views.urdf_scene`) under ``root`` at ``position`` [m].

        ``color``/``opacity`` draw every mesh in one colour (a ghost); by default meshes keep the URDF's colours.
        """
        self.root = root
        self.urdf = urdf
        scene = target.scene
        self.frame = scene.add_frame(root, show_axes=False, position=position)
        self.actuated: tuple[str, ...] = tuple(urdf.actuated_joint_names)
        urdf.update_cfg(np.zeros(len(self.actuated)))
        visual = f"{root}/visual"
        scene.add_frame(visual, show_axes=False)
        self._joint_frames: list[tuple[yourdfpy.Joint, viser.FrameHandle]] = []
        for joint in urdf.joint_map.values():
            T = urdf.get_transform(joint.child, joint.parent)
            handle = scene.add_frame(node_path(urdf, joint.child, root), show_axes=False,
                                     wxyz=tuple(vtf.SO3.from_matrix(T[:3, :3]).wxyz), position=tuple(T[:3, 3]))
            self._joint_frames.append((joint, handle))
        graph = urdf.scene.graph
        for name, mesh in urdf.scene.geometry.items():
            parent = graph.transforms.parents[name]
            m = mesh.copy()
            m.apply_transform(urdf.get_transform(name, parent))
            path = node_path(urdf, name, root)
            if color is None:
                scene.add_glb(path, glb_data=glb_bytes(m), cast_shadow=False, receive_shadow=False)
            else:
                scene.add_mesh_simple(path, np.asarray(m.vertices), np.asarray(m.faces), color=color,
                                      opacity=opacity, cast_shadow=False, receive_shadow=False)
        self.moving: tuple[_MovingJoint, ...] = self._moving_joints()
        self.last_angles: dict[str, float] = {}  #: the angle each moving joint was last drawn at [rad]
        self._poses: dict[str, np.ndarray] | None = None  # link -> pose in the root frame, at the angles drawn

    def _moving_joints(self) -> tuple[_MovingJoint, ...]:
        out = []
        for joint, handle in self._joint_frames:
            if joint.type in ("revolute", "continuous"):
                mimic = (
                    (joint.mimic.joint, float(joint.mimic.multiplier or 1.0), float(joint.mimic.offset or 0.0))
                    if joint.mimic is not None
                    else None
                )
                axis = np.asarray(joint.axis, float)
                n = float(np.linalg.norm(axis))
                if not n > 0.0:
                    raise ValueError(f"joint {joint.name!r}: axis {joint.axis} has no direction")
                o = vtf.SO3.from_matrix(joint.origin[:3, :3]).wxyz
                u = axis / n
                out.append(_MovingJoint(joint.name, (float(o[0]), float(o[1]), float(o[2]), float(o[3])),
                                        (float(u[0]), float(u[1]), float(u[2])), n, mimic, handle))
            elif joint.type != "fixed":
                raise ValueError(f"joint {joint.name!r}: type {joint.type!r}; a LegView draws revolute joints only")
        return tuple(out)

    @property
    def joint_frames(self) -> tuple[tuple[str, viser.FrameHandle], ...]:
        """(joint name, the scene frame of its child link) for every URDF joint."""
        return tuple((j.name, h) for j, h in self._joint_frames)

    def node(self, link: str) -> str:
        """The scene node name of a link (children drawn there move with it)."""
        return node_path(self.urdf, link, self.root)

    def set_joints_general(self, values: Mapping[str, float]) -> None:
        """Pose the leg through yourdfpy's scene graph, re-sending every joint frame (ViserUrdf's way)."""
        self.urdf.update_cfg(np.array([values[n] for n in self.actuated]))
        for joint, handle in self._joint_frames:
            T = self.urdf.get_transform(joint.child, joint.parent)
            handle.wxyz = tuple(vtf.SO3.from_matrix(T[:3, :3]).wxyz)
            handle.position = tuple(T[:3, 3])
        self.last_angles.clear()
        self._poses = None

    def link_poses(self) -> dict[str, np.ndarray]:
        """Every link's pose (4, 4) in the leg's root frame at the angles drawn (the joint frames as sent).

        What overlays kept in the root frame (labels) are placed with: a label whose parent is a moving
        link is drawn one browser frame behind it (viser's label renderer reads the parent's world matrix
        before that frame's transforms are applied), one under the still root frame is not.
        """
        if self._poses is None:
            moving = {j.name: j for j in self.moving}
            rel: dict[str, tuple[str, np.ndarray]] = {}
            for joint, _ in self._joint_frames:
                T = np.array(joint.origin, float)
                j = moving.get(joint.name)
                if j is not None:
                    a = self.last_angles.get(joint.name, 0.0)
                    T[:3, :3] = vtf.SO3(np.asarray(turned_wxyz(j.origin, j.axis, j.scale * a))).as_matrix()
                rel[joint.child] = (joint.parent, T)
            poses: dict[str, np.ndarray] = {}

            def pose(link: str) -> np.ndarray:
                if link not in poses:
                    parent = rel.get(link)
                    poses[link] = np.eye(4) if parent is None else pose(parent[0]) @ parent[1]
                return poses[link]

            for link in rel:
                pose(link)
            for joint, _ in self._joint_frames:
                pose(joint.parent)
            self._poses = poses
        return self._poses

    def set_joints(self, values: Mapping[str, float]) -> None:
        """Pose the leg; ``values`` holds (at least) every actuated joint [rad]."""
        self._poses = None
        last = self.last_angles
        for j in self.moving:
            if j.mimic is None:
                a = float(values[j.name])
            else:
                leader, k, off = j.mimic
                a = k * float(values[leader]) + off
            if last.get(j.name) != a:  # an unchanged joint sends nothing
                last[j.name] = a
                j.frame.wxyz = turned_wxyz(j.origin, j.axis, j.scale * a)

    def remove(self) -> None:
        """Remove the leg: its root frame, and with it every node below it."""
        self.frame.remove()


__all__ = ["LegView"]
