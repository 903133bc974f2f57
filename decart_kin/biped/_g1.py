"""The Unitree G1 (29-dof rev 1.0 URDF) as a :class:`~decart_kin.biped._robot.WalkingRobot`, arms and waist held.

The same controller is run on a peer so that the figures are not a controller tuned to one leg
(walking issue, item 4). The G1's URDF lives in ``../shared/peers/g1`` and is read from there, never
copied into the repository; its mesh files are not shipped, so every mesh visual and collision is
stripped. What is left for contact is what the URDF itself gives the feet: four spheres of radius
5 mm at the corners of each ``*_ankle_roll_link`` (the sole plane 5 mm below their centres).

* The controller's model: Pinocchio on the full URDF with a free flyer, the waist and arm joints
  locked at 0 by ``pin.buildReducedModel`` (the arms hang down), so q = 7 + 12 leg joints in the
  URDF's order; frames ``left_sole``/``right_sole`` added on the sole plane below each ankle.
* The plant: MuJoCo's URDF import of the same file with the waist and arm joints made fixed
  (welded), a free joint ``root`` on the pelvis, one ``<motor>`` per leg joint (named like the
  joint, force range = the URDF's effort), only the foot spheres colliding (friction and
  contact priority as the DecARt biped's, :class:`~decart_kin.biped._options.BipedOptions`), and
  the DecARt plant's integrator and solver settings.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import mujoco
import numpy as np
from lxml import etree

from ..errors import DecartError, InvalidInput
from ..mjcf._build import SOLVER_ITERATIONS, SOLVER_TOLERANCE
from ..urdf import read_limited
from ._build import ROOT_JOINT
from ._options import BipedOptions
from ._robot import WalkingRobot

#: The twelve leg joints the controller drives, per leg in chain order.
G1_LEG_JOINTS: Final = tuple(
    f"{side}_{j}_joint"
    for side in ("left", "right")
    for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
)
G1_ROOT_LINK: Final = "pelvis"
G1_FOOT_LINKS: Final = ("left_ankle_roll_link", "right_ankle_roll_link")
SOLE_FRAMES: Final = ("left_sole", "right_sole")
#: Standing pose's knee angle [rad] (the other pitch joints are solved for a flat foot, CoM over the feet).
G1_STANDING_KNEE: Final = 0.6


def _parse(data: bytes, source: str) -> Any:
    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False, remove_comments=True, remove_pis=True
    )
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        raise InvalidInput(f"{source}: not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise InvalidInput(f"{source}: root element <{root.tag}>; expected <robot>")
    return root


def _strip(root: Any, weld: bool) -> bytes:
    """The URDF text without meshes or the ``<mujoco>`` extension; ``weld``: held joints become fixed."""
    for el in root.findall("mujoco"):
        root.remove(el)
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                if el.find("geometry/mesh") is not None:
                    link.remove(el)
    if weld:
        for j in root.findall("joint"):
            if j.get("type") in ("revolute", "continuous", "prismatic") and j.get("name") not in G1_LEG_JOINTS:
                j.set("type", "fixed")
    return etree.tostring(root)


def _foot_spheres(root: Any, link: str) -> np.ndarray:
    """(n, 4) (x, y, z, radius) of the sphere collisions of ``link`` in its frame."""
    el = root.find(f"link[@name='{link}']")
    out = []
    for c in [] if el is None else el.findall("collision"):
        s = c.find("geometry/sphere")
        if s is None:
            continue
        o = c.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        out.append([*xyz, float(s.get("radius"))])
    if len(out) != 4:
        raise DecartError(f"G1 URDF: {link} has {len(out)} contact spheres; expected 4")
    return np.array(out)


def _standing(model: Any, sole_ids: list[int], centre_x: float) -> np.ndarray:
    """A standing q: knee at :data:`G1_STANDING_KNEE`, hip pitch, ankle pitch and roll solved (Newton, FK).

    Residuals per leg: the sole frame's rotation (its x and y rotation vector, flat foot) and the
    whole-body CoM's x over the contact polygon's centre; then the base is lifted so the soles are at z = 0.
    """
    import pinocchio as pin

    data = model.createData()
    q = pin.neutral(model)
    idx = {n: model.joints[model.getJointId(n)].idx_q for n in G1_LEG_JOINTS}
    for side in ("left", "right"):
        q[idx[f"{side}_knee_joint"]] = G1_STANDING_KNEE
        q[idx[f"{side}_hip_pitch_joint"]] = -G1_STANDING_KNEE / 2
        q[idx[f"{side}_ankle_pitch_joint"]] = -G1_STANDING_KNEE / 2
    unknowns = [idx[f"{s}_{j}_joint"] for s in ("left", "right") for j in ("hip_pitch", "ankle_pitch", "ankle_roll")]

    def residual(qq: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(model, data, qq)
        com = pin.centerOfMass(model, data, qq)
        r = []
        for fid in sole_ids:
            w = pin.log3(data.oMf[fid].rotation)
            r += [w[0], w[1]]
        feet_x = np.mean([data.oMf[f].translation[0] for f in sole_ids])
        r += [com[0] - feet_x - centre_x]
        r.append(data.oMf[sole_ids[0]].translation[0] - data.oMf[sole_ids[1]].translation[0])
        return np.array(r)

    for _ in range(60):
        e = residual(q)
        if np.abs(e).max() < 1e-12:
            break
        J = np.empty((len(e), len(unknowns)))
        for k, i in enumerate(unknowns):
            dq = q.copy()
            dq[i] += 1e-7
            J[:, k] = (residual(dq) - e) / 1e-7
        q[unknowns] -= np.linalg.lstsq(J, e, rcond=None)[0]
    else:  # pragma: no cover - converges in a few steps
        raise DecartError(f"G1 standing pose: Newton did not converge (error {np.abs(e).max():.3g})")
    pin.framesForwardKinematics(model, data, q)
    q[2] -= min(data.oMf[f].translation[2] for f in sole_ids)
    return q


@dataclass(frozen=True)
class G1Factory:
    """() -> a fresh MjSpec of the G1 plant (module docstring); picklable.

    Attributes:
        urdf: the URDF text with meshes stripped and the held joints welded.
        options: friction and timestep.
        sole_sites: (site name, foot link, z of the sole plane in the link frame [m]) per foot.
        joints: the leg joints that get a ``<motor>``.
        effort: each joint's effort [N·m].
        source: the URDF's path, for messages.
    """

    urdf: str
    options: BipedOptions
    sole_sites: tuple[tuple[str, str, float], ...]
    joints: tuple[str, ...]
    effort: tuple[float, ...]
    source: str

    def __call__(self) -> mujoco.MjSpec:
        """The plant's MjSpec, without a floor."""
        options = self.options
        spec = mujoco.MjSpec.from_string(self.urdf)
        spec.modelname = "g1_walking"
        o = spec.option
        o.timestep = options.timestep_s
        o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        o.solver = mujoco.mjtSolver.mjSOL_NEWTON
        o.iterations, o.tolerance, o.ls_iterations = SOLVER_ITERATIONS, SOLVER_TOLERANCE, 50
        o.gravity = [0.0, 0.0, -9.81]
        pelvis = spec.body(G1_ROOT_LINK)
        if pelvis is None:
            raise DecartError(f"{self.source}: no '{G1_ROOT_LINK}' body after MuJoCo's URDF import")
        pelvis.add_freejoint(name=ROOT_JOINT)
        feet = {spec.body(link).name for link in G1_FOOT_LINKS}
        for g in spec.geoms:
            foot = g.parent.name in feet and g.type == mujoco.mjtGeom.mjGEOM_SPHERE
            g.contype = g.conaffinity = 1 if foot else 0
            if foot:
                g.condim, g.priority = 3, 1
                g.friction = [options.friction, 0.005, 0.0001]
        for frame, link, z in self.sole_sites:
            spec.body(link).add_site(name=frame, pos=[0.0, 0.0, z], size=[0.005, 0, 0])
        for j, e in zip(self.joints, self.effort, strict=True):
            act = spec.add_actuator(name=j, target=j)
            act.trntype = mujoco.mjtTrn.mjTRN_JOINT
            act.set_to_motor()
            act.ctrlrange = act.forcerange = [-e, e]
            act.ctrllimited = act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        return spec


def g1_robot(urdf_path: str | Path, options: BipedOptions | None = None) -> WalkingRobot:
    """The Unitree G1 of ``urdf_path`` (``g1_29dof_rev_1_0.urdf``) as a walking robot (module docstring).

    Raises:
        InvalidInput: the file cannot be read or is not a URDF.
        DecartError: it is not the G1 (a leg joint, the pelvis or the foot spheres missing).
    """
    import pinocchio as pin

    options = options or BipedOptions()
    path = Path(urdf_path)
    raw = read_limited(path, str(path))
    full = _strip(_parse(raw, str(path)), weld=False).decode()
    welded = _strip(_parse(raw, str(path)), weld=True).decode()
    spheres = [_foot_spheres(_parse(raw, str(path)), link) for link in G1_FOOT_LINKS]
    try:
        model_full = pin.buildModelFromXML(full, pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        raise InvalidInput(f"{path}: Pinocchio cannot read it: {exc}") from None
    names = list(model_full.names)
    missing = [j for j in G1_LEG_JOINTS if j not in names]
    if missing:
        raise DecartError(f"{path}: not the G1: leg joints {missing} missing")
    lock = [model_full.getJointId(n) for n in names[2:] if n not in G1_LEG_JOINTS]
    model = pin.buildReducedModel(model_full, lock, pin.neutral(model_full))
    joints = tuple(n for n in list(model.names)[2:])
    if sorted(joints) != sorted(G1_LEG_JOINTS) or [model.joints[model.getJointId(j)].idx_q for j in joints] != list(
        range(7, 19)
    ):  # pragma: no cover - a guard on Pinocchio's ordering
        raise DecartError(f"G1: unexpected joint order {joints}")
    sole_z = [float((s[:, 2] - s[:, 3]).min()) for s in spheres]
    sole_ids = []
    for frame, link, z in zip(SOLE_FRAMES, G1_FOOT_LINKS, sole_z, strict=True):
        parent = model.frames[model.getFrameId(link)]
        placement = parent.placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, z]))
        sole_ids.append(
            model.addFrame(
                pin.Frame(frame, parent.parentJoint, model.getFrameId(link), placement, pin.FrameType.OP_FRAME)
            )
        )
    contacts = spheres[0][:, :3].copy()
    contacts[:, 2] = 0.0  # sphere bottoms on the sole plane, in the sole frame
    centre = 0.5 * (contacts[:, 0].max() + contacts[:, 0].min())
    q_standing = _standing(model, sole_ids, centre)
    iv = [model.joints[model.getJointId(j)].idx_v for j in joints]
    effort = np.array([model.effortLimit[i] for i in iv])
    velocity = np.array([model.velocityLimit[i] for i in iv])
    sole_sites = list(zip(SOLE_FRAMES, G1_FOOT_LINKS, sole_z, strict=True))

    return WalkingRobot(
        name="g1",
        pin_model=model,
        joint_names=joints,
        left_foot_frame=SOLE_FRAMES[0],
        right_foot_frame=SOLE_FRAMES[1],
        foot_contacts=contacts,
        foot_half_size=(float(np.ptp(contacts[:, 0]) / 2), float(np.ptp(contacts[:, 1]) / 2)),
        friction=options.friction,
        q_standing=q_standing,
        motor_names=joints,
        motor_effort=effort,
        motor_velocity=velocity,
        spec_factory=G1Factory(welded, options, tuple(sole_sites), joints, tuple(float(e) for e in effort), str(path)),
        plant_joints=joints,
    )
