"""The biped of a design: two DecARt (or DecARt-S) legs under a floating torso, as MJCF (the plant) and URDF.

**MuJoCo plant** (:func:`biped_spec`): a torso body with a free joint named ``root``, two arms
welded to it (lumped masses), and the leg of :func:`decart_kin.mjcf.build_spec` attached twice
with MjSpec's own ``attach_body`` under the prefixes ``left_`` and ``right_``: every body,
joint, site, equality and actuator of a leg is renamed with its prefix, so each leg keeps its
gear equality, its 4-bar ``connect`` and its ten rod loops (no mimic shortcut in the plant), and
its six ``<motor>`` actuators (``left_hip_yaw_motor`` ...) with force range = the design's
effort. The loop equalities' time constant is two plant steps (``solref = (2 dt, 1)``).

**Mirroring.** The hip yaw axes sit at y = ±hip_width/2. Every link of the leg has its centre
of mass on the leg's own x-z plane and an inertia that is symmetric about it, and the rod
linkage's two channels are mirror images of each other (channel a at y = +w, b at y = -w, same
cranks, phases and foot points). So the mirror image of the left leg about the robot's x-z plane
*is* the left leg translated to -hip_width/2, with two consequences that matter to a user:

* rods: on the mirror image, channel ``a`` would be the outboard one on both legs; here both
  legs carry channel ``a`` at +w of their own plane: outboard on the left leg, inboard on the
  right. The right leg's ``ankle_motor_a`` is the mirror of the left leg's ``ankle_motor_b``.
* joint signs: both legs keep the leg's axes (hip yaw about +z, hip roll and ankle roll about
  +x, the pitch joints about +y), so one joint value means the same turn about the same world
  axis on both legs. A mirror-symmetric pose therefore has equal pitch-type angles (leg_pitch,
  leg_length, ankle_pitch) and opposite yaw and roll angles (hip_yaw, hip_roll, ankle_roll).
  Only drawn shapes (the leg-pitch and leg-length motor cylinders, the knee gears) are not
  mirrored: they carry no mass.

**Feet**: the foot box takes no part in contacts; four spheres at its corners do (radius,
friction: :class:`~decart_kin.biped._options.BipedOptions`), contact priority 1 so their
friction wins over the ground's. ``floor=True`` adds a plane at z = 0.

**URDF** (:func:`biped_urdf_bytes`): the same torso, arms and two prefixed legs with their
``<mimic>`` knees, floating (Pinocchio adds the free flyer:
``pin.buildModelFromXML(text, pin.JointModelFreeFlyer(), mimic=True)``). The plant has the rod
linkage's bodies (0.08 kg a leg, :data:`ROD_LINKAGE_MASS_KG`) that the URDF leaves out.
"""

from __future__ import annotations

import copy
import functools
from typing import Final, Literal

import mujoco
import numpy as np
import yourdfpy

from ..design import Design
from ..errors import InvalidDesign, InvalidInput
from ..mjcf import build_spec
from ..mjcf._linkage import PIVOT_MASS_KG, ROD_BODIES, ROD_MASS_KG
from ..rods import MOTOR_NAMES
from ..urdf import build_robot, urdf_bytes
from ._options import BipedOptions

Variant = Literal["decart", "serial"]
VARIANTS: Final = ("decart", "serial")
#: Leg prefixes and the side (sign of y) of their hip.
SIDES: Final = (("left_", 1.0), ("right_", -1.0))
TORSO: Final = "torso"
ROOT_JOINT: Final = "root"
#: Mass of one leg's rod linkage in the plant (rods, cranks, idlers, levers) [kg]; not in the URDF.
ROD_LINKAGE_MASS_KG: Final = len(ROD_BODIES) * ROD_MASS_KG + 3 * len(MOTOR_NAMES) * PIVOT_MASS_KG
FOOT_LINK: Final = "foot"
SOLE: Final = "sole"
FLOOR: Final = "floor"
_ARM_RGBA = [0.55, 0.58, 0.62, 1.0]
_TORSO_SIZE = (0.16, 0.24, 0.36)  # drawn box [m]


def check_variant(variant: str) -> Variant:
    """``variant`` if it is 'decart' or 'serial', else InvalidInput naming it."""
    if variant not in VARIANTS:
        raise InvalidInput(f"variant: {variant!r}; expected 'decart' or 'serial'")
    return variant  # type: ignore[return-value]


def foot_corners(design: Design) -> np.ndarray:
    """(4, 3) corners of the foot's sole in the sole frame [m]: (front left, front right, rear left, rear right)."""
    g = design.geometry
    x0, hx, hy = g.foot_forward_offset, g.foot_length / 2, g.foot_width / 2
    return np.array([[x0 + hx, hy, 0.0], [x0 + hx, -hy, 0.0], [x0 - hx, hy, 0.0], [x0 - hx, -hy, 0.0]])


def standing_height_m(design: Design) -> float:
    """Height of the hip points above the soles with both legs stretched (the model's q = 0) [m]."""
    return design.l1 + design.l3 + design.l4 + 2 * design.l2


def arm_inertia(options: BipedOptions, side: float) -> tuple[list[float], list[float]]:
    """(CoM [m], full inertia [ixx, iyy, izz, ixy, ixz, iyz] [kg·m²]) of the arm on ``side`` (+1 left, -1 right).

    The right arm is the mirror image of the left about the x-z plane: y and the products with y flip sign.
    """
    x, y, z = options.arm_com_m
    ixx, iyy, izz, ixy, ixz, iyz = options.arm_inertia_kgm2
    return [x, side * y, z], [ixx, iyy, izz, side * ixy, ixz, side * iyz]


# -- MuJoCo ------------------------------------------------------------------


def _leg_spec(design: Design, variant: Variant, options: BipedOptions) -> mujoco.MjSpec:
    leg = build_spec(design, variant)
    leg.option.timestep = options.timestep_s
    return leg


def _copy_options(dst: mujoco.MjSpec, src: mujoco.MjSpec) -> None:
    for name in ("timestep", "integrator", "solver", "iterations", "tolerance", "ls_iterations", "gravity"):
        setattr(dst.option, name, getattr(src.option, name))
    c = dst.compiler
    c.degree, c.autolimits, c.saveinertial = False, True, True
    c.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE


def _add_torso(spec: mujoco.MjSpec, design: Design, options: BipedOptions) -> mujoco.MjsBody:
    torso = spec.worldbody.add_body(name=TORSO, pos=[0.0, 0.0, standing_height_m(design)])
    torso.add_freejoint(name=ROOT_JOINT)
    torso.explicitinertial = True
    torso.mass = options.torso_mass_kg
    torso.ipos = list(options.torso_com_m)
    torso.inertia = list(options.torso_inertia)
    g = torso.add_geom(name="torso/body", type=mujoco.mjtGeom.mjGEOM_BOX, group=1)
    g.size = [s / 2 for s in _TORSO_SIZE]
    g.pos = [0.0, 0.0, 0.12 + _TORSO_SIZE[2] / 2]
    g.contype, g.conaffinity, g.mass = 0, 0, 0.0
    g.rgba = [0.30, 0.32, 0.38, 1.0]
    for prefix, side in SIDES:
        com, inertia = arm_inertia(options, side)
        arm = torso.add_body(name=f"{prefix}arm", pos=com)
        arm.explicitinertial = True
        arm.mass = options.arm_mass_kg
        arm.ipos = [0.0, 0.0, 0.0]
        arm.fullinertia = inertia
        cap = arm.add_geom(name=f"{prefix}arm/body", type=mujoco.mjtGeom.mjGEOM_CAPSULE, group=1, size=[0.035, 0, 0])
        cap.fromto = [0.0, 0.0, 0.2, 0.0, 0.0, -0.15]
        cap.contype, cap.conaffinity, cap.mass = 0, 0, 0.0
        cap.rgba = _ARM_RGBA
    return torso


def _add_feet(spec: mujoco.MjSpec, design: Design, options: BipedOptions, prefix: str) -> None:
    foot = spec.body(f"{prefix}{FOOT_LINK}")
    for g in foot.geoms:
        if g.contype or g.conaffinity:
            g.contype, g.conaffinity = 0, 0  # the corner spheres take the contacts
    r = options.contact_radius_m
    for k, c in enumerate(foot_corners(design)):
        s = foot.add_geom(name=f"{prefix}foot_contact_{k}", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[r, 0, 0])
        s.pos = [float(c[0]), float(c[1]), -design.l4 + r]  # sole frame = foot frame shifted by -l4 in z
        s.contype, s.conaffinity, s.condim, s.priority = 1, 1, 3, 1
        s.friction = [options.friction, 0.005, 0.0001]
        s.mass, s.group = 0.0, 3
        s.rgba = [0.9, 0.2, 0.2, 1.0]


def biped_spec(
    design: Design, variant: Variant = "decart", options: BipedOptions | None = None, floor: bool = True
) -> mujoco.MjSpec:
    """The MuJoCo plant of the biped (module docstring): floating torso ``root``, legs ``left_``/``right_``.

    ``floor=False`` leaves the ground out (the simulation adds its own terrain).
    """
    options = options or BipedOptions()
    variant = check_variant(variant)
    if variant == "decart" and design.rods is None:
        raise InvalidDesign(["rods: the DecARt biped needs the [rods] section (the ankle linkage)"])
    spec = mujoco.MjSpec()
    legs = [_leg_spec(design, variant, options) for _ in SIDES]
    _copy_options(spec, legs[0])
    spec.modelname = f"{legs[0].modelname}_biped"
    spec.comment = legs[0].comment  # the design record (decart-design), as the leg's MJCF has it
    torso = _add_torso(spec, design, options)
    for (prefix, side), leg in zip(SIDES, legs, strict=True):
        frame = torso.add_frame(pos=[0.0, side * options.hip_width_m / 2, 0.0])
        frame.attach_body(leg.body("hip_mount"), prefix)
        _add_feet(spec, design, options, prefix)
    for eq in spec.equalities:
        eq.solref = [2 * options.timestep_s, 1.0]
    if floor:
        g = spec.worldbody.add_geom(name=FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[20.0, 20.0, 0.1])
        g.contype, g.conaffinity = 1, 1
        g.rgba = [0.8, 0.8, 0.8, 1.0]
    return spec


@functools.lru_cache(maxsize=8)
def biped_mjcf_bytes(design: Design, variant: Variant = "decart", options: BipedOptions | None = None) -> bytes:
    """The MJCF (``MjSpec.to_xml``) of :func:`biped_spec` with a floor; cached."""
    spec = biped_spec(design, variant, options)
    spec.compile()
    return spec.to_xml().encode("utf-8")


# -- URDF --------------------------------------------------------------------


def leg_robot(design: Design, variant: Variant) -> yourdfpy.Robot:
    """A fresh ``yourdfpy.Robot`` of one leg (DecARt with mimic knees, or DecARt-S); the caller may modify it."""
    if variant == "decart":
        return build_robot(design)
    from ..models import serial_urdf

    return copy.deepcopy(serial_urdf(design).robot)


def _prefixed(robot: yourdfpy.Robot, prefix: str) -> tuple[list[yourdfpy.Link], list[yourdfpy.Joint]]:
    links = copy.deepcopy(robot.links)
    joints = copy.deepcopy(robot.joints)
    for link in links:
        link.name = prefix + link.name
        for v in [*link.visuals, *link.collisions]:
            if v.name:
                v.name = prefix + v.name
    for j in joints:
        j.name, j.parent, j.child = prefix + j.name, prefix + j.parent, prefix + j.child
        if j.mimic is not None:
            j.mimic.joint = prefix + j.mimic.joint
    return links, joints


def _T(xyz: list[float] | tuple[float, ...]) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = xyz
    return T


def biped_robot(design: Design, variant: Variant = "decart", options: BipedOptions | None = None) -> yourdfpy.Robot:
    """The biped as a ``yourdfpy.Robot``: root link ``torso`` (floating), arms on fixed joints, two prefixed legs."""
    options = options or BipedOptions()
    variant = check_variant(variant)
    leg = leg_robot(design, variant)
    Ixx, Iyy, Izz = options.torso_inertia
    torso = yourdfpy.Link(
        name=TORSO,
        inertial=yourdfpy.Inertial(
            origin=_T(options.torso_com_m), mass=options.torso_mass_kg, inertia=np.diag([Ixx, Iyy, Izz])
        ),
        visuals=[
            yourdfpy.Visual(
                name="torso_body",
                origin=_T((0.0, 0.0, 0.12 + _TORSO_SIZE[2] / 2)),
                geometry=yourdfpy.Geometry(box=yourdfpy.Box(size=np.array(_TORSO_SIZE))),
                material=yourdfpy.Material(name="housing"),
            )
        ],
    )
    links, joints = [torso], []
    for prefix, side in SIDES:
        com, (ixx, iyy, izz, ixy, ixz, iyz) = arm_inertia(options, side)
        I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        links.append(
            yourdfpy.Link(
                name=f"{prefix}arm",
                inertial=yourdfpy.Inertial(origin=np.eye(4), mass=options.arm_mass_kg, inertia=I),
                visuals=[
                    yourdfpy.Visual(
                        name=f"{prefix}arm_body",
                        origin=_T((0.0, 0.0, 0.025)),
                        geometry=yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=0.035, length=0.35)),
                        material=yourdfpy.Material(name="knee"),
                    )
                ],
            )
        )
        joints.append(
            yourdfpy.Joint(name=f"{prefix}arm_joint", type="fixed", parent=TORSO, child=f"{prefix}arm", origin=_T(com))
        )
        leg_links, leg_joints = _prefixed(leg, prefix)
        links += leg_links
        joints.append(
            yourdfpy.Joint(
                name=f"{prefix}hip_mount_joint",
                type="fixed",
                parent=TORSO,
                child=f"{prefix}hip_mount",
                origin=_T((0.0, side * options.hip_width_m / 2, 0.0)),
            )
        )
        joints += leg_joints
    suffix = "_serial_biped" if variant == "serial" else "_biped"
    return yourdfpy.Robot(name=f"{design.name}{suffix}", links=links, joints=joints, materials=leg.materials)


@functools.lru_cache(maxsize=8)
def biped_urdf_bytes(design: Design, variant: Variant = "decart", options: BipedOptions | None = None) -> bytes:
    """The floating-base URDF of the biped (mimic knees for DecARt), with the design comment; cached."""
    return urdf_bytes(biped_robot(design, variant, options), design)
