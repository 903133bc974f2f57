"""The biped's bodies in the viser scene, drawn from a compiled MuJoCo model's geoms and posed by qpos.

Every visual geom (boxes, spheres, capsules, cylinders, ellipsoids, meshes; not the collision-only
group 3, not the ground) becomes a mesh node under a frame node of its body, at the geom's own pose
in the body. A pose is ``mj_kinematics`` of a qpos on a local ``MjData``; then each body frame takes
its world pose. The caller batches one pose's changes (``atomic()``).
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np
import trimesh

#: MuJoCo's collision-only geom group in the biped plant (visual geoms are in the other groups).
COLLISION_GROUP: Final = 3


def geom_mesh(model: Any, g: int) -> trimesh.Trimesh | None:
    """A triangle mesh of geom ``g`` in its own frame (None: a plane, heightfield or unknown type)."""
    import mujoco

    t = int(model.geom_type[g])
    size = np.asarray(model.geom_size[g], float)
    T = mujoco.mjtGeom
    if t == T.mjGEOM_BOX:
        return trimesh.creation.box(extents=2.0 * size)
    if t == T.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=1, radius=float(size[0]))
    if t == T.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(height=2.0 * float(size[1]), radius=float(size[0]), count=[10, 6])
    if t == T.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=float(size[0]), height=2.0 * float(size[1]), sections=14)
    if t == T.mjGEOM_ELLIPSOID:
        m = trimesh.creation.icosphere(subdivisions=1, radius=1.0)
        m.apply_scale(size)
        return m
    if t == T.mjGEOM_MESH:
        mid = int(model.geom_dataid[g])
        v0, nv = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
        f0, nf = int(model.mesh_faceadr[mid]), int(model.mesh_facenum[mid])
        return trimesh.Trimesh(np.array(model.mesh_vert[v0:v0 + nv]), np.array(model.mesh_face[f0:f0 + nf]),
                               process=False)
    return None


class BipedView:
    """One biped in the scene under ``root`` (a frame node the caller may move, e.g. to stand beside another)."""

    def __init__(self, scene: Any, model: Any, root: str, tint: tuple[int, int, int] | None = None):
        """Add a frame per body that has visual geoms, and each geom's mesh under it."""
        import mujoco

        self.scene = scene
        self.model = model
        self.data = mujoco.MjData(model)
        self.root = root
        self.nodes: list[Any] = []
        self.bodies: list[tuple[int, Any]] = []
        frames: dict[int, Any] = {}
        for g in range(model.ngeom):
            b = int(model.geom_bodyid[g])
            if b == 0 or int(model.geom_group[g]) == COLLISION_GROUP:
                continue  # the world's geoms (the ground) are drawn by the tab; collision geoms double visuals
            mesh = geom_mesh(model, g)
            if mesh is None:
                continue
            if b not in frames:
                frames[b] = scene.add_frame(f"{root}/b{b}", show_axes=False)
                self.bodies.append((b, frames[b]))
                self.nodes.append(frames[b])
            rgba = np.asarray(model.geom_rgba[g], float)
            color = tuple(int(round(255 * c)) for c in rgba[:3]) if tint is None else tint
            self.nodes.append(scene.add_mesh_simple(
                f"{root}/b{b}/g{g}", np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32),
                color=color, opacity=None if rgba[3] >= 0.999 else float(rgba[3]), flat_shading=False,
                cast_shadow=False, receive_shadow=False,
                position=tuple(float(c) for c in model.geom_pos[g]),
                wxyz=tuple(float(c) for c in model.geom_quat[g])))

    def pose(self, qpos: Any) -> None:
        """Pose every body from a plant qpos (``mj_kinematics``); call it inside the frame's ``atomic()``."""
        import mujoco

        self.data.qpos[:] = np.asarray(qpos, float)
        mujoco.mj_kinematics(self.model, self.data)
        xpos, xquat = self.data.xpos, self.data.xquat
        for b, node in self.bodies:
            node.position = xpos[b].copy()
            node.wxyz = xquat[b].copy()

    def body_position(self, name: str) -> np.ndarray:
        """World position [m] of a body at the last pose."""
        return np.array(self.data.xpos[self.model.body(name).id])

    def remove(self) -> None:
        """Take the biped out of the scene."""
        for n in reversed(self.nodes):
            try:
                n.remove()
            except Exception:  # already gone with its parent
                pass
        self.nodes.clear()
        self.bodies.clear()
