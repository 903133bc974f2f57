"""Design -> URDF of one DecARt leg (fixed base at the hip), built from yourdfpy objects.

The chain and its signs are those of :mod:`decart_kin.conventions`. Every link
is a uniform solid (box, cylinder or sphere) whose inertia follows from its
mass and shape; the same shapes are drawn. The generated file embeds the design
it was made from as a TOML comment (``decart-design``), so a design can be
reloaded from an exported URDF with :func:`design_from_urdf`
(the comment's writer and reader: :mod:`decart_kin.design`). A second comment
(``ankle-limits``) says what the ankle joints' limits are: the ankle motors'
figures 1:1, and what the rods deliver at the joints (:mod:`decart_kin.ankle_limits`).
The frame links (``hip_mount``, ``hip_pitch_axis``, ``ankle``, ``sole``) carry an
explicit zero inertial, so every loader (Pinocchio, yourdfpy, MuJoCo, PyBullet) sees
the design's mass: PyBullet gives a link without ``<inertial>`` 1 kg.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import trimesh.transformations as tra
import yourdfpy
from lxml import etree

from .. import conventions as C
from ..ankle_limits import ankle_limits_note
from ..design import Design, design_comment_text, design_from_comment
from ..xml_numbers import round_urdf_numbers

_COLORS = {
    "housing": (0.22, 0.24, 0.28, 1.0),
    "motor": (0.10, 0.10, 0.12, 1.0),
    "thigh": (0.90, 0.45, 0.10, 1.0),
    "knee": (0.65, 0.68, 0.72, 1.0),
    "bar": (0.85, 0.75, 0.20, 1.0),
    "shin": (0.20, 0.50, 0.85, 1.0),
    "foot": (0.30, 0.30, 0.32, 1.0),
}


def _T(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = tra.euler_matrix(rpy[0], rpy[1], rpy[2], axes="sxyz")
    T[:3, 3] = xyz
    return T


_ALONG_X = (0.0, math.pi / 2, 0.0)  # a cylinder's z axis turned onto x
_ALONG_Y = (math.pi / 2, 0.0, 0.0)  # ... onto y (up to sign)


def _material(kind: str) -> yourdfpy.Material:
    return yourdfpy.Material(name=kind, color=yourdfpy.Color(rgba=np.array(_COLORS[kind])))


def _box_inertia(m: float, size) -> np.ndarray:
    a, b, c = size
    return np.diag([m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12])


def _cyl_inertia_z(m: float, r: float, h: float) -> np.ndarray:
    i = m * (3 * r * r + h * h) / 12
    return np.diag([i, i, m * r * r / 2])


def _rotate_inertia(I: np.ndarray, rpy) -> np.ndarray:
    R = tra.euler_matrix(rpy[0], rpy[1], rpy[2], axes="sxyz")[:3, :3]
    return R @ I @ R.T


def _inertial(mass: float, com, inertia: np.ndarray) -> yourdfpy.Inertial:
    return yourdfpy.Inertial(origin=_T(com), mass=float(mass), inertia=np.asarray(inertia, dtype=float))


def _massless() -> yourdfpy.Inertial:
    """An explicit zero inertial for a frame link: without one, PyBullet gives a link 1 kg and 1 kg·m²."""
    return yourdfpy.Inertial(origin=np.eye(4), mass=0.0, inertia=np.zeros((3, 3)))


def _visual(name: str, kind: str, origin: np.ndarray, geometry: yourdfpy.Geometry) -> yourdfpy.Visual:
    return yourdfpy.Visual(name=name, origin=origin, geometry=geometry, material=_material(kind))


def _collision(name: str, origin: np.ndarray, geometry: yourdfpy.Geometry) -> yourdfpy.Collision:
    return yourdfpy.Collision(name=name, origin=origin, geometry=geometry)


def _box(size) -> yourdfpy.Geometry:
    return yourdfpy.Geometry(box=yourdfpy.Box(size=np.array(size, dtype=float)))


def _cyl(r: float, h: float) -> yourdfpy.Geometry:
    return yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=float(r), length=float(h)))


def _sphere(r: float) -> yourdfpy.Geometry:
    return yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=float(r)))


def _segment_link(name: str, kind: str, mass: float, r: float, length: float, up: bool = False) -> yourdfpy.Link:
    """A uniform cylinder from the link origin along -z (``up``: along +z).

    Its visual is named ``<link>_body``: viewers (viser) name scene nodes after visuals, and a
    visual named like its link would replace the link's frame.
    """
    com = (0.0, 0.0, length / 2 if up else -length / 2)
    o = _T(com)
    g = _cyl(r, length)
    return yourdfpy.Link(
        name=name,
        inertial=_inertial(mass, com, _cyl_inertia_z(mass, r, length)),
        visuals=[_visual(f"{name}_body", kind, o, g)],
        collisions=[_collision(f"{name}_body", o, g)],
    )


def build_robot(design: Design) -> yourdfpy.Robot:
    """The yourdfpy ``Robot`` of one DecARt leg."""
    g, m = design.geometry, design.link_masses  # motor masses added where the motors sit
    l1, l2, l3, l4, r = g.hip_link_length, g.thigh_length, g.knee_link_length, g.ankle_height, g.link_radius
    d = g.parallel_bar_offset
    links: list[yourdfpy.Link] = []

    # hip_mount: the fixed base, a pelvis stub above the hip.
    o = _T((0.0, 0.0, 0.09))
    links.append(
        yourdfpy.Link(
            name=C.BASE_LINK,
            inertial=_massless(),
            visuals=[_visual("pelvis_stub", "housing", o, _box((0.10, 0.10, 0.04)))],
        )
    )
    # hip_yaw_link: the yaw motor, a cylinder about z above the hip point.
    o = _T((0.0, 0.0, 0.045))
    links.append(
        yourdfpy.Link(
            name="hip_yaw_link",
            inertial=_inertial(
                m.hip_yaw_link_mass, (0.0, 0.0, 0.045), _cyl_inertia_z(m.hip_yaw_link_mass, 0.045, 0.05)
            ),
            visuals=[_visual("hip_yaw_motor", "motor", o, _cyl(0.045, 0.05))],
            collisions=[_collision("hip_yaw_motor", o, _cyl(0.045, 0.05))],
        )
    )
    # hip_roll_link: the roll motor along x and the leg-pitch motor along y, both on the hip point.
    o_roll, o_pitch = _T((-0.03, 0.0, 0.0), _ALONG_X), _T((0.0, 0.055, 0.0), _ALONG_Y)
    m_roll = m.hip_roll_link_mass
    I_roll = 0.5 * _rotate_inertia(_cyl_inertia_z(1.0, 0.045, 0.06), _ALONG_X) + 0.5 * _rotate_inertia(
        _cyl_inertia_z(1.0, 0.05, 0.05), _ALONG_Y
    )
    links.append(
        yourdfpy.Link(
            name="hip_roll_link",
            inertial=_inertial(m_roll, (0.0, 0.0, 0.0), m_roll * I_roll),
            visuals=[
                _visual("hip_roll_motor", "motor", o_roll, _cyl(0.045, 0.06)),
                _visual("leg_pitch_motor", "motor", o_pitch, _cyl(0.05, 0.05)),
            ],
            collisions=[_collision("hip_roll_motors", _T(), _sphere(0.06))],
        )
    )
    # hip_link: the housing from the leg-pitch axis to the leg-length axis, carrying
    # the leg-length motor (on its axis) and the two ankle motors.
    hz = l1 + 0.06
    o = _T((-d / 2, 0.0, -l1 / 2))
    size = (d + 0.06, 0.07, hz)
    links.append(
        yourdfpy.Link(
            name="hip_link",
            inertial=_inertial(m.hip_link_mass, (-d / 2, 0.0, -l1 / 2), _box_inertia(m.hip_link_mass, size)),
            visuals=[
                _visual("hip_link_housing", "housing", o, _box(size)),
                _visual("leg_length_motor", "motor", _T((0.0, -0.05, -l1), _ALONG_Y), _cyl(0.045, 0.04)),
            ],
            collisions=[_collision("hip_link_housing", o, _box(size))],
        )
    )
    links.append(_segment_link("thigh", "thigh", m.thigh_mass, r, l2))
    # knee_link: stays parallel to the leg axis; gears at both knee axes; the
    # parallel bar's pivot sits d behind the upper knee axis.
    size = (d + 2 * r, 0.05, l3)
    o = _T((-d / 2, 0.0, -l3 / 2))
    gear_r = max(min(l3 / 2, 0.04), r)
    links.append(
        yourdfpy.Link(
            name="knee_link",
            inertial=_inertial(m.knee_link_mass, (-d / 2, 0.0, -l3 / 2), _box_inertia(m.knee_link_mass, size)),
            visuals=[
                _visual("knee_plate", "knee", o, _box(size)),
                _visual("knee_gear_upper", "knee", _T((0.0, 0.035, 0.0), _ALONG_Y), _cyl(gear_r, 0.015)),
                _visual("knee_gear_lower", "knee", _T((0.0, 0.035, -l3), _ALONG_Y), _cyl(gear_r, 0.015)),
            ],
            collisions=[_collision("knee_plate", o, _box(size))],
        )
    )
    # The 4-bar's parallel bar, pivoted on the knee link d behind the upper knee axis and
    # reaching up to its pivot on the hip link (a leaf of the tree: Pinocchio needs the
    # leader of a mimic joint among its ancestors).
    links.append(_segment_link("parallel_bar", "bar", m.parallel_bar_mass, r / 2, l2, up=True))
    links.append(_segment_link("shin", "shin", m.shin_mass, r, l2))
    links.append(
        yourdfpy.Link(
            name="ankle_link",
            inertial=_inertial(m.ankle_link_mass, (0.0, 0.0, 0.0), np.eye(3) * 0.4 * m.ankle_link_mass * 0.02**2),
            visuals=[_visual("ankle_cross", "knee", _T(), _sphere(0.02))],
        )
    )
    size = (g.foot_length, g.foot_width, max(l4, 0.01))
    com = (g.foot_forward_offset, 0.0, -l4 / 2)
    links.append(
        yourdfpy.Link(
            name="foot",
            inertial=_inertial(m.foot_mass, com, _box_inertia(m.foot_mass, size)),
            visuals=[_visual("foot_body", "foot", _T(com), _box(size))],
            collisions=[_collision("foot_body", _T(com), _box(size))],
        )
    )
    for frame in (C.HIP_PITCH_FRAME, C.ANKLE_FRAME, C.SOLE_FRAME):
        links.append(yourdfpy.Link(name=frame, inertial=_massless()))

    def rng(j: str) -> tuple[float, float]:
        return design.joints[j].lower, design.joints[j].upper

    def limit(j: str, lo: float, hi: float) -> yourdfpy.Limit:
        mot = design.motors[C.JOINT_MOTOR[j]]
        return yourdfpy.Limit(effort=mot.effort, velocity=mot.velocity, lower=lo, upper=hi)

    def revolute(name, parent, child, xyz, axis, lim_joint=None, mimic=None, lo_hi=None):
        lim_joint = lim_joint or name
        lo, hi = lo_hi or rng(lim_joint)
        return yourdfpy.Joint(
            name=name,
            type="revolute",
            parent=parent,
            child=child,
            origin=_T(xyz),
            axis=np.array(axis, dtype=float),
            limit=limit(lim_joint, lo, hi),
            mimic=mimic,
        )

    def mimic_range(name: str) -> tuple[float, float]:
        leader, k = C.MIMIC_JOINTS[name]
        a, b = (k * v for v in rng(leader))
        return (min(a, b), max(a, b))

    def mimic(name: str) -> yourdfpy.Mimic:
        leader, k = C.MIMIC_JOINTS[name]
        return yourdfpy.Mimic(joint=leader, multiplier=k, offset=0.0)

    X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
    joints = [
        revolute("hip_yaw", C.BASE_LINK, "hip_yaw_link", (0, 0, 0), Z),
        revolute("hip_roll", "hip_yaw_link", "hip_roll_link", (0, 0, 0), X),
        revolute("leg_pitch", "hip_roll_link", "hip_link", (0, 0, 0), Y),
        revolute("leg_length", "hip_link", "thigh", (0, 0, -l1), Y),
        revolute(
            "knee_upper",
            "thigh",
            "knee_link",
            (0, 0, -l2),
            Y,
            "leg_length",
            mimic("knee_upper"),
            mimic_range("knee_upper"),
        ),
        revolute(
            "knee_lower",
            "knee_link",
            "shin",
            (0, 0, -l3),
            Y,
            "leg_length",
            mimic("knee_lower"),
            mimic_range("knee_lower"),
        ),
        revolute(
            "four_bar",
            "knee_link",
            "parallel_bar",
            (-d, 0, 0),
            Y,
            "leg_length",
            mimic("four_bar"),
            mimic_range("four_bar"),
        ),
        revolute("ankle_roll", "shin", "ankle_link", (0, 0, -l2), X),
        revolute("ankle_pitch", "ankle_link", "foot", (0, 0, 0), Y),
    ]
    for name, parent, xyz in (
        (C.HIP_PITCH_FRAME, "hip_roll_link", (0, 0, 0)),
        (C.ANKLE_FRAME, "foot", (0, 0, 0)),
        (C.SOLE_FRAME, "foot", (0, 0, -l4)),
    ):
        joints.append(yourdfpy.Joint(name=f"{name}_joint", type="fixed", parent=parent, child=name, origin=_T(xyz)))

    materials = [_material(k) for k in _COLORS]
    return yourdfpy.Robot(name=C.ROBOT_NAME, links=links, joints=joints, materials=materials)


class _URDFWriter(yourdfpy.URDF):
    """yourdfpy 0.0.60 parses ``<mimic>`` but its ``_write_joint`` drops it; this writer adds it back.

    Only serialisation is changed, using yourdfpy's own ``_write_mimic``.
    """

    def _write_joint(self, xml_parent, joint):
        super()._write_joint(xml_parent, joint)
        element = xml_parent[-1]
        if joint.mimic is not None and element.find("mimic") is None:
            self._write_mimic(element, joint.mimic)


def build_urdf(design: Design) -> yourdfpy.URDF:
    """The leg as a ``yourdfpy.URDF`` (scene graph built, so it can be posed and drawn)."""
    return yourdfpy.URDF(robot=build_robot(design), build_scene_graph=True, load_meshes=False)


def urdf_bytes(urdf: yourdfpy.URDF | yourdfpy.Robot, design: Design | None = None) -> bytes:
    """Serialise a URDF (pretty XML, UTF-8); embeds ``design`` as a TOML comment when given."""
    robot = urdf if isinstance(urdf, yourdfpy.Robot) else urdf.robot
    writer = _URDFWriter(
        robot=robot, build_scene_graph=False, load_meshes=False, filename_handler=yourdfpy.filename_handler_null
    )
    tree = writer.write_xml()
    root = tree.getroot()
    round_urdf_numbers(root)  # the same text on every machine (decart_kin.xml_numbers)
    if design is not None:
        comment = etree.Comment(design_comment_text(design))
        comment.tail = "\n  "
        root.insert(0, comment)
        if design.rods is not None and any(j.name == "leg_length" for j in robot.joints):
            note = etree.Comment(ankle_limits_note(design))
            note.tail = "\n  "
            root.insert(1, note)
    etree.indent(tree, space="  ")
    return etree.tostring(tree, xml_declaration=True, pretty_print=True, encoding="utf-8")


def write_urdf(design: Design, path: str | Path) -> Path:
    """Generate and write the URDF of ``design``; returns the path."""
    p = Path(path)
    p.write_bytes(urdf_bytes(build_robot(design), design))
    return p


def design_from_urdf(data: bytes | str | Path) -> Design:
    """Reload the design recorded in a URDF written by :func:`urdf_bytes` (bytes, text or a path).

    Only the design comment is read; :func:`decart_kin.design.check.design_from_uploaded_urdf` also
    refuses a file whose body differs from the URDF of the design it records.
    """
    if isinstance(data, Path):
        data = data.read_bytes()
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogatepass")
    return design_from_comment(data, "urdf")
