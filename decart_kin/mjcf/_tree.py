"""A URDF kinematic tree (a ``yourdfpy.Robot``) as MuJoCo bodies, joints and geoms in an ``mujoco.MjSpec``.

Every link becomes a body with the link's own inertial (mass, centre of mass and the
full inertia matrix, rotated into the body frame), so the model's masses are the
URDF's by construction. Every revolute joint becomes a hinge with the URDF's axis
and range; a fixed joint becomes a body without a joint (the frame links
``hip_pitch_axis``, ``ankle``, ``sole``, which also get a site of the same name).
Visuals become geoms of group 1 and collisions geoms of group 3; none of them adds
mass (``inertiafromgeom = false``) and only the foot's collision geom takes part in
contacts (contype/conaffinity 1; the leg cannot touch itself, a floor added by a
user can touch the foot).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
import trimesh.transformations as tra
import yourdfpy

from ..errors import DecartError

#: Geom groups: what MuJoCo's viewer shows by default (visuals) and the collision shapes.
VISUAL_GROUP = 1
COLLISION_GROUP = 3
#: The only link whose collision geom takes part in contacts.
CONTACT_LINK = "foot"
#: Sites that mark frames every loader needs (the URDF's fixed frame links).
FRAME_SITES = ("hip_pitch_axis", "ankle", "sole")


@dataclass
class Tree:
    """The bodies of a converted URDF: name -> spec body, and each body's world pose at q = 0.

    Attributes:
        bodies: link name -> ``mujoco.MjsBody``.
        world: link name -> (4, 4) pose of the body frame in the world at every joint = 0 [m].
        joints: joint name -> ``mujoco.MjsJoint`` (revolute joints only).
    """

    bodies: dict[str, mujoco.MjsBody] = field(default_factory=dict)
    world: dict[str, np.ndarray] = field(default_factory=dict)
    joints: dict[str, mujoco.MjsJoint] = field(default_factory=dict)


def pos_quat(T: np.ndarray) -> tuple[list[float], list[float]]:
    """(position [m], quaternion w x y z) of a (4, 4) homogeneous transform."""
    q = tra.quaternion_from_matrix(T)
    if q[0] < 0:
        q = -q
    return [float(v) for v in T[:3, 3]], [float(v) for v in q]


def _set_inertial(body: mujoco.MjsBody, inertial: yourdfpy.Inertial | None) -> None:
    body.explicitinertial = True
    if inertial is None or inertial.mass <= 0.0:
        body.mass = 0.0
        body.inertia = [0.0, 0.0, 0.0]
        return
    T = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, dtype=float)
    R = T[:3, :3]
    inertia = R @ np.asarray(inertial.inertia, dtype=float) @ R.T  # about the COM, body axes
    body.mass = float(inertial.mass)
    body.ipos = [float(v) for v in T[:3, 3]]
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]


def _geom_shape(geom: mujoco.MjsGeom, g: yourdfpy.Geometry) -> None:
    if g.box is not None:
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [float(v) / 2 for v in g.box.size]
    elif g.cylinder is not None:
        geom.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        geom.size = [float(g.cylinder.radius), float(g.cylinder.length) / 2, 0.0]
    elif g.sphere is not None:
        geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
        geom.size = [float(g.sphere.radius), 0.0, 0.0]
    else:
        raise DecartError("MJCF export: only box, cylinder and sphere shapes are supported (no meshes)")


def _add_geoms(body: mujoco.MjsBody, link: yourdfpy.Link, colors: dict[str, np.ndarray]) -> None:
    for v in link.visuals:
        geom = body.add_geom(name=f"{link.name}/{v.name or 'visual'}")
        _geom_shape(geom, v.geometry)
        geom.pos, geom.quat = pos_quat(np.eye(4) if v.origin is None else v.origin)
        geom.group = VISUAL_GROUP
        geom.contype, geom.conaffinity = 0, 0
        geom.mass = 0.0
        rgba = None
        if v.material is not None:
            rgba = v.material.color.rgba if v.material.color is not None else colors.get(v.material.name)
        if rgba is not None:
            geom.rgba = [float(c) for c in rgba]
    for c in link.collisions:
        geom = body.add_geom(name=f"{link.name}/{c.name or 'collision'}_collision")
        _geom_shape(geom, c.geometry)
        geom.pos, geom.quat = pos_quat(np.eye(4) if c.origin is None else c.origin)
        geom.group = COLLISION_GROUP
        touch = 1 if link.name == CONTACT_LINK else 0
        geom.contype, geom.conaffinity = touch, touch
        geom.mass = 0.0
        geom.rgba = [0.5, 0.5, 0.5, 0.3]


def add_tree(spec: mujoco.MjSpec, robot: yourdfpy.Robot) -> Tree:
    """Add the links and joints of ``robot`` under the world body of ``spec`` (the root link fixed to the world).

    Mimic joints become plain hinges: closing them is the caller's business (a URDF
    ``<mimic>`` has no MJCF element; see :mod:`decart_kin.mjcf._linkage`).
    """
    links = {link.name: link for link in robot.links}
    children: dict[str, list[yourdfpy.Joint]] = {}
    child_links = set()
    for j in robot.joints:
        children.setdefault(j.parent, []).append(j)
        child_links.add(j.child)
    roots = [name for name in links if name not in child_links]
    if len(roots) != 1:
        raise DecartError(f"MJCF export: the URDF must have exactly one root link, found {roots}")
    colors = {m.name: m.color.rgba for m in (robot.materials or []) if m.color is not None and m.name is not None}
    tree = Tree()

    def add(
        parent: mujoco.MjsBody, name: str, origin: np.ndarray, world: np.ndarray, joint: yourdfpy.Joint | None
    ) -> None:
        link = links[name]
        body = parent.add_body(name=name)
        body.pos, body.quat = pos_quat(origin)
        _set_inertial(body, link.inertial)
        if joint is not None and joint.type in ("revolute", "continuous"):
            jnt = body.add_joint(name=joint.name, type=mujoco.mjtJoint.mjJNT_HINGE)
            jnt.axis = [float(v) for v in joint.axis]
            if joint.type == "revolute" and joint.limit is not None:
                jnt.range = [float(joint.limit.lower), float(joint.limit.upper)]
                jnt.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            tree.joints[joint.name] = jnt
        elif joint is not None and joint.type != "fixed":
            raise DecartError(f"MJCF export: joint {joint.name!r} of type {joint.type!r} is not supported")
        if name in FRAME_SITES:
            body.add_site(name=name, size=[0.005, 0.0, 0.0], group=VISUAL_GROUP)
        _add_geoms(body, link, colors)
        tree.bodies[name], tree.world[name] = body, world
        for j in children.get(name, []):
            T = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
            add(body, j.child, T, world @ T, j)

    add(spec.worldbody, roots[0], np.eye(4), np.eye(4), None)
    return tree
