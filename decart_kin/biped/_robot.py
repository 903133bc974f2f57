"""The controller's view of a walking robot (:class:`WalkingRobot`) and the DecARt / DecARt-S biped as one.

The controller works on a Pinocchio model with a free-flyer root and the *independent* joints
only (DecARt's knees are ``<mimic>`` joints of ``leg_length``; the rods are not in it). The
plant is MuJoCo with every closed chain. The maps between the two are methods here, each one
tested against an independent computation (``tests/test_biped.py``):

* :meth:`WalkingRobot.state`: MuJoCo ``qpos``/``qvel`` -> Pinocchio ``q``/``v``. MuJoCo's free
  joint stores the position, the quaternion (w, x, y, z), the linear velocity of the body origin
  in the *world* frame and the angular velocity in the *body* frame; Pinocchio's free flyer
  stores the position, the quaternion (x, y, z, w), and both velocities in the body frame:
  ``v_lin = Rᵀ v_world``. Leg joints are picked by name.
* :meth:`WalkingRobot.motor_map`: joint torques -> motor torques, ``τ_m = A(q) τ``. For
  DecARt the ankle motors drive the ankle through the rods: with ``ṁ = J_a (roll̇, pitcḣ) + J_k
  leg_lengtḣ`` (:func:`decart_kin.rods.rod_jacobian`), virtual power gives ``τ_(roll, pitch) =
  J_aᵀ τ_m`` and ``τ_leg_length = τ_leg_length_motor + J_kᵀ τ_m``, so ``τ_m = J_a⁻ᵀ τ_(roll,
  pitch)`` and ``τ_leg_length_motor = τ_leg_length - J_kᵀ τ_m`` (as FAST's ``ankle_limits=rods``);
  every other motor drives its joint 1:1. DecARt-S: the identity.
* :meth:`WalkingRobot.ctrl`: joint torques -> the plant's ``ctrl`` (one motor torque per
  actuator), ``A(q) τ`` in actuator order. MuJoCo clamps it to each actuator's control range
  (= the motor's effort).
* :meth:`WalkingRobot.plant_qpos`: controller ``q`` -> a plant ``qpos`` with every loop closed
  (the closed forms of :func:`decart_kin.mjcf.sim.assembled_qpos`, leg by leg).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from ..conventions import ACTUATED_JOINTS, MOTORS, SERIAL_ACTUATED_JOINTS
from ..design import Design, dumps, loads
from ..errors import DecartError, InvalidDesign, InvalidInput
from ..mjcf import LOOPS
from ..mjcf.sim import assembled_qpos
from ..rods import LinkageCore, linkage_core, working_range
from ..rods._geometry import SIGNS
from ._build import (
    ROOT_JOINT,
    SIDES,
    SOLE,
    Variant,
    biped_spec,
    biped_urdf_bytes,
    check_variant,
    foot_corners,
)
from ._options import BipedOptions


def mj_free_to_pin(qpos7: np.ndarray, qvel6: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A MuJoCo free joint's (qpos (7,), qvel (6,)) as Pinocchio free-flyer (q (7,), v (6,)) (module docstring)."""
    w, x, y, z = (float(c) for c in qpos7[3:7])
    flat = np.empty(9)
    mujoco.mju_quat2Mat(flat, np.array([w, x, y, z]))
    R = flat.reshape(3, 3)
    q = np.array([*qpos7[:3], x, y, z, w], dtype=float)
    v = np.concatenate([R.T @ np.asarray(qvel6[:3], dtype=float), np.asarray(qvel6[3:6], dtype=float)])
    return q, v


def pin_free_to_mj(q7: np.ndarray, v6: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`mj_free_to_pin`: Pinocchio free-flyer (q, v) -> MuJoCo free joint (qpos, qvel)."""
    x, y, z, w = (float(c) for c in q7[3:7])
    quat = np.array([w, x, y, z])
    quat /= np.linalg.norm(quat)
    flat = np.empty(9)
    mujoco.mju_quat2Mat(flat, quat)
    R = flat.reshape(3, 3)
    qpos = np.concatenate([np.asarray(q7[:3], dtype=float), quat])
    qvel = np.concatenate([R @ np.asarray(v6[:3], dtype=float), np.asarray(v6[3:6], dtype=float)])
    return qpos, qvel


#: d(motor a, motor b) / d(leg_length) at fixed ankle joints: every rod pair turns 1:1 and the lever sits on the
#: knee link, so ``motor = lever angle on the shin - leg_length - reference`` (:mod:`decart_kin.rods`).
MOTOR_PER_KNEE = -1.0


def ankle_jacobian(core: LinkageCore, roll: float, pitch: float) -> np.ndarray:
    """(2, 2) d(motor a, motor b) / d(ankle roll, ankle pitch) at one pose, in plain floats (the control-rate path).

    The same closed form as :meth:`decart_kin.rods.LinkageCore.pushrod_jacobian` (lever angle of each
    pushrod loop, then the loop's implicit derivative), written for one pose: the batch numpy version costs
    about 0.5 ms a call, which a 500 Hz controller cannot spend. ``tests/test_biped.py`` holds the two
    equal, and both against finite differences of the plant's loops.
    """
    return np.array(_ankle_jacobian(core, float(roll), float(pitch))).reshape(2, 2)


def _ankle_jacobian(core: LinkageCore, roll: float, pitch: float) -> list[float]:
    """:func:`ankle_jacobian` as a flat list [J00, J01, J10, J11] of plain floats."""
    g = core.g
    r, rho, l2 = g.lever_radius, core.rho, core.l2
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    J: list[float] = []
    for s in SIGNS:
        fx, fy, fz, y = g.foot_x, s * g.foot_lateral_offset, g.foot_z, s * g.lateral_offset
        px, pz = fx * cp + fz * sp, -fx * sp + fz * cp
        qx, qz = -fx * sp + fz * cp, -fx * cp - fz * sp
        F = (px, fy * cr - pz * sr, fy * sr + pz * cr - l2)
        dFr = (0.0, -fy * sr - pz * cr, fy * cr - pz * sr)
        dFp = (qx, -qz * sr, qz * cr)
        Dx, Dy, Dz = F[0], F[1] - y, F[2]
        c = (Dx * Dx + Dy * Dy + Dz * Dz + r * r - rho * rho) / (2.0 * r)
        R = math.hypot(Dx, Dz)
        alpha = -math.atan2(Dz, Dx) - math.acos(max(-1.0, min(1.0, c / R if R > 0 else 1.0)))
        ca, sa = math.cos(alpha), math.sin(alpha)
        d = (F[0] - r * ca, F[1] - y, F[2] + r * sa)
        den = d[0] * (-r * sa) + d[2] * (-r * ca)
        J.append((d[0] * dFr[0] + d[1] * dFr[1] + d[2] * dFr[2]) / den)
        J.append((d[0] * dFp[0] + d[1] * dFp[1] + d[2] * dFp[2]) / den)
    return J


@dataclass(frozen=True)
class _Index:
    """Addresses in one compiled plant, looked up once per model."""

    model: mujoco.MjModel
    root_q: int
    root_v: int
    qadr: np.ndarray
    vadr: np.ndarray
    actuators: np.ndarray
    loop_s1: np.ndarray
    loop_s2: np.ndarray


@dataclass(eq=False)
class WalkingRobot:
    """One robot as the walking controller sees it (DecARt, DecARt-S and G1 alike; SI units).

    Attributes:
        name: the robot's name.
        pin_model: Pinocchio model, free-flyer root, independent joints only (q = 7 + n).
        joint_names: the n actuated joints in Pinocchio's q order after the 7 base coordinates.
        left_foot_frame: Pinocchio frame of the left sole.
        right_foot_frame: Pinocchio frame of the right sole.
        foot_contacts: (4, 3) contact points in the sole frame [m].
        foot_half_size: (length_x / 2, width_y / 2) of the foot [m], about the middle of the contact points,
            which need not be the sole frame's origin (DecARt: 0.03 m ahead of it; ``foot_contacts`` are exact).
        friction: sliding friction coefficient of the soles in the plant.
        q_standing: controller q (7 + n) of a standing pose, soles flat on z = 0.
        motor_names: the plant's actuators, in ctrl order.
        motor_effort: (n_motors,) motor torque limits [N·m].
        motor_velocity: (n_motors,) motor speed limits [rad/s].
        spec_factory: () -> a fresh MjSpec of the plant without a floor.
        plant_joints: plant joint name of each entry of ``joint_names`` (the same names for these robots).
    """

    name: str
    pin_model: Any
    joint_names: tuple[str, ...]
    left_foot_frame: str
    right_foot_frame: str
    foot_contacts: np.ndarray
    foot_half_size: tuple[float, float]
    friction: float
    q_standing: np.ndarray
    motor_names: tuple[str, ...]
    motor_effort: np.ndarray
    motor_velocity: np.ndarray
    spec_factory: Callable[[], mujoco.MjSpec]
    plant_joints: tuple[str, ...] = ()
    loops: tuple[str, ...] = ()
    _index: _Index | None = field(default=None, repr=False)

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without the per-model address cache (it refers to one process's compiled model)."""
        state = dict(self.__dict__)
        state["_index"] = None
        return state

    def spec(self) -> mujoco.MjSpec:
        """A fresh ``MjSpec`` of the plant, without a floor (the simulation adds its terrain)."""
        return self.spec_factory()

    @property
    def nq(self) -> int:
        """Size of the controller's q (7 + number of joints)."""
        return int(self.pin_model.nq)

    @property
    def nv(self) -> int:
        """Size of the controller's v (6 + number of joints)."""
        return int(self.pin_model.nv)

    def index(self, model: mujoco.MjModel) -> _Index:
        """Addresses of this robot's joints, actuators and loop sites in ``model`` (cached for the last model)."""
        if self._index is not None and self._index.model is model:
            return self._index
        try:
            root = model.joint(ROOT_JOINT).id
            joints = [model.joint(n).id for n in (self.plant_joints or self.joint_names)]
            acts = np.array([model.actuator(n).id for n in self.motor_names])
            s1 = np.array([model.site(f"{p}{loop}:1").id for p, _ in SIDES for loop in self.loops], dtype=int)
            s2 = np.array([model.site(f"{p}{loop}:2").id for p, _ in SIDES for loop in self.loops], dtype=int)
        except KeyError as e:
            raise DecartError(f"{self.name}: the MuJoCo model is not this robot's plant ({e})") from None
        if model.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE:
            raise DecartError(f"{self.name}: the plant's '{ROOT_JOINT}' joint is not a free joint")
        self._index = _Index(
            model,
            int(model.jnt_qposadr[root]),
            int(model.jnt_dofadr[root]),
            np.asarray(model.jnt_qposadr[joints], dtype=int),
            np.asarray(model.jnt_dofadr[joints], dtype=int),
            acts,
            s1,
            s2,
        )
        return self._index

    def state(self, mj_model: mujoco.MjModel, mj_data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """The plant's state as the controller's (q (nq,), v (nv,)) in Pinocchio's convention (module docstring)."""
        ix = self.index(mj_model)
        qb, vb = mj_free_to_pin(mj_data.qpos[ix.root_q : ix.root_q + 7], mj_data.qvel[ix.root_v : ix.root_v + 6])
        return np.concatenate([qb, mj_data.qpos[ix.qadr]]), np.concatenate([vb, mj_data.qvel[ix.vadr]])

    def motor_map(self, q: np.ndarray) -> np.ndarray:
        """A (n_motors, n_joints): motor torques = A @ joint torques at controller q (identity here)."""
        return np.eye(len(self.motor_names), len(self.joint_names))

    def ctrl(self, mj_model: mujoco.MjModel, mj_data: mujoco.MjData, tau_joints: np.ndarray) -> np.ndarray:
        """The plant's ctrl (one motor torque per actuator, actuator order) for joint torques ``tau_joints`` [N·m]."""
        tau = np.asarray(tau_joints, dtype=float)
        if tau.shape != (len(self.joint_names),) or not np.all(np.isfinite(tau)):
            raise InvalidInput(f"tau_joints: expected {len(self.joint_names)} finite joint torques, got {tau.shape}")
        ix = self.index(mj_model)
        q, _ = self.state(mj_model, mj_data)
        u = np.zeros(mj_model.nu)
        u[ix.actuators] = self.motor_map(q) @ tau
        return u

    def loop_residual(self, mj_model: mujoco.MjModel, mj_data: mujoco.MjData) -> float:
        """The largest distance of the two sites of any loop-closing ``connect`` [m] (0 without loops).

        Positions must be current (after ``mj_forward``/``mj_step``).
        """
        ix = self.index(mj_model)
        if ix.loop_s1.size == 0:
            return 0.0
        diff = mj_data.site_xpos[ix.loop_s1] - mj_data.site_xpos[ix.loop_s2]
        return float(np.sqrt((diff * diff).sum(axis=1).max()))

    def plant_qpos(self, mj_model: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
        """A plant qpos for controller ``q`` (passive joints at their model defaults here)."""
        ix = self.index(mj_model)
        qpos = np.array(mj_model.qpos0, dtype=float)
        base, _ = pin_free_to_mj(q[:7], np.zeros(6))
        qpos[ix.root_q : ix.root_q + 7] = base
        qpos[ix.qadr] = q[7:]
        return qpos


@functools.lru_cache(maxsize=16)
def _design_of(text: str) -> Design:
    return loads(text, source="biped design")


@dataclass(frozen=True)
class BipedFactory:
    """() -> a fresh MjSpec of the biped of a design without a floor; picklable (the design as its TOML text)."""

    design_toml: str
    variant: Variant
    options: BipedOptions

    def __call__(self) -> mujoco.MjSpec:
        """The plant's MjSpec (:func:`~decart_kin.biped._build.biped_spec` with ``floor=False``)."""
        return biped_spec(_design_of(self.design_toml), self.variant, self.options, floor=False)


def _rebuild(design_toml: str, variant: Variant, options: BipedOptions) -> DecartRobot:
    return decart_robot(_design_of(design_toml), variant, options)


class _PrefixedModel:
    """A compiled plant seen through one leg's prefix (duck-typed for :func:`decart_kin.mjcf.sim.assembled_qpos`)."""

    def __init__(self, model: mujoco.MjModel, prefix: str, qpos0: np.ndarray) -> None:
        self.model, self.prefix, self.qpos0 = model, prefix, qpos0
        self.jnt_qposadr = model.jnt_qposadr

    def joint(self, name: str) -> Any:
        return self.model.joint(self.prefix + name)


@dataclass(eq=False)
class DecartRobot(WalkingRobot):
    """The DecARt (rods through the knee) or DecARt-S biped of a design (:func:`decart_robot`)."""

    design: Design | None = None
    variant: Variant = "decart"
    options: BipedOptions = field(default_factory=BipedOptions)
    _ranges: list[tuple[float, float]] | None = field(default=None, repr=False)
    _last_map: tuple[bytes, np.ndarray] | None = field(default=None, repr=False)
    _core: LinkageCore | None = field(default=None, repr=False)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickled as (design TOML, variant, options) and rebuilt by :func:`decart_robot` on the other side."""
        return (_rebuild, (dumps(self._design()), self.variant, self.options))

    def _design(self) -> Design:
        if self.design is None:  # pragma: no cover - set by decart_robot
            raise DecartError("DecartRobot without a design")
        return self.design

    def _pose(self, q: np.ndarray) -> list[list[float]]:
        if self._ranges is None:
            wr = working_range(self._design())
            self._ranges = [wr["leg_length"], wr["ankle_roll"], wr["ankle_pitch"]]
        values = q[10:13].tolist(), q[16:19].tolist()
        return [[min(max(v, lo), hi) for v, (lo, hi) in zip(leg, self._ranges, strict=True)] for leg in values]

    def rod_pose(self, q: np.ndarray) -> np.ndarray:
        """(2, 3) (leg_length, ankle_roll, ankle_pitch) of each leg at controller q, clamped into the rods' range.

        A controller state may overshoot a range by a little; the rods are then evaluated at the
        nearest pose they serve (as FAST's ``ankle_limits=rods`` does).
        """
        return np.array(self._pose(np.asarray(q, dtype=float)))

    def motor_map(self, q: np.ndarray) -> np.ndarray:
        """A (12, 12): motor torques = A @ joint torques; DecARt's ankle motors through the rods (module docstring).

        The last result is kept for the same q (a control step asks for it from the QP and from ``ctrl``).
        """
        if self.variant != "decart":
            return np.eye(12)
        q = np.asarray(q, dtype=float)
        key = q.tobytes()
        if self._last_map is not None and self._last_map[0] == key:
            return self._last_map[1].copy()
        pose = self._pose(q)
        if self._core is None:
            self._core = linkage_core(self._design())
        core = self._core
        A = np.eye(12)
        for s in range(2):
            o = 6 * s
            a, b, c, d = _ankle_jacobian(core, pose[s][1], pose[s][2])
            det = a * d - b * c
            # J_a^-T in closed form: rows motor a, b; columns roll, pitch
            A[o + 4, o + 4], A[o + 4, o + 5] = d / det, -c / det
            A[o + 5, o + 4], A[o + 5, o + 5] = -b / det, a / det
            # leg-length motor row: -(J_k J_a^-T), J_k = (-1, -1)
            A[o + 3, o + 4] = -MOTOR_PER_KNEE * (A[o + 4, o + 4] + A[o + 5, o + 4])
            A[o + 3, o + 5] = -MOTOR_PER_KNEE * (A[o + 4, o + 5] + A[o + 5, o + 5])
        self._last_map = (key, A)
        return A.copy()

    def plant_qpos(self, mj_model: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
        """A plant qpos for controller ``q`` with every loop closed (DecARt; DecARt-S has no loops).

        Raises:
            InvalidInput / UnreachableTarget: an ankle or leg-length angle outside the range the rods serve.
        """
        qpos = super().plant_qpos(mj_model, q)
        if self.variant != "decart":
            return qpos
        for s, (prefix, _) in enumerate(SIDES):
            legq = np.asarray(q[7 + 6 * s : 13 + 6 * s], dtype=float)
            qpos = assembled_qpos(_PrefixedModel(mj_model, prefix, qpos), self._design(), legq)  # type: ignore[arg-type]
        return qpos


def _standing_leg(design: Design, variant: Variant, leg_length: float) -> np.ndarray:
    """Six joint angles of a leg standing, sole flat, right below the hip, at DecARt's height for ``leg_length``.

    DecARt: leg_pitch 0 (the telescopic leg keeps the sole under the hip), ankle_pitch = leg_length
    (foot flat: ankle_pitch = foot_pitch - leg_pitch + leg_length). DecARt-S: the knee and leg pitch
    that put the sole at the same height below the hip, found by Newton on Pinocchio FK.
    """
    if variant == "decart":
        return np.array([0.0, 0.0, 0.0, leg_length, 0.0, leg_length])
    import pinocchio as pin

    from ..models import serial_pinocchio_model

    model = serial_pinocchio_model(design)
    data = model.createData()
    fid = model.getFrameId(SOLE)
    h = design.leg_length(leg_length) + design.l4
    q = np.array([0.0, 0.0, -0.3, 0.6, 0.0, -0.3])
    for _ in range(50):
        q[5] = -(q[2] + q[3])  # foot flat: the pitch joints sum to zero
        pin.framesForwardKinematics(model, data, q)
        p = data.oMf[fid].translation
        e = np.array([p[0], p[2] + h])
        if np.abs(e).max() < 1e-12:
            break
        J = np.empty((2, 2))
        for k, i in enumerate((2, 3)):
            dq = q.copy()
            dq[i] += 1e-7
            dq[5] = -(dq[2] + dq[3])
            pin.framesForwardKinematics(model, data, dq)
            pd = data.oMf[fid].translation
            J[:, k] = (np.array([pd[0], pd[2] + h]) - e) / 1e-7
        q[[2, 3]] -= np.linalg.solve(J, e)
    else:  # pragma: no cover - converges in a few steps for any valid design
        raise DecartError(f"DecARt-S standing pose: Newton did not converge (error {e})")
    return q


#: The standing pose's leg_length [rad]: hip 0.668 m above the sole with the default design, knee bent.
STANDING_LEG_LENGTH = -0.6


def decart_robot(design: Design, variant: Variant = "decart", options: BipedOptions | None = None) -> DecartRobot:
    """The biped of ``design`` (DecARt, or DecARt-S with ``variant="serial"``) as a :class:`WalkingRobot`."""
    import pinocchio as pin

    options = options or BipedOptions()
    variant = check_variant(variant)
    if variant == "decart" and design.rods is None:
        raise InvalidDesign(["rods: the DecARt biped needs the [rods] section (the ankle linkage)"])
    urdf = biped_urdf_bytes(design, variant, options).decode("utf-8")
    model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer(), mimic=True)
    leg_joints = ACTUATED_JOINTS if variant == "decart" else SERIAL_ACTUATED_JOINTS
    joints = tuple(f"{p}{j}" for p, _ in SIDES for j in leg_joints)
    order = [model.joints[model.getJointId(j)].idx_q for j in joints]
    if order != list(range(7, 7 + len(joints))) or model.nq != 7 + len(joints):  # pragma: no cover - a guard
        raise DecartError(f"unexpected Pinocchio q order {list(model.names)}")
    g = design.geometry
    leg = _standing_leg(design, variant, STANDING_LEG_LENGTH)
    height = design.leg_length(STANDING_LEG_LENGTH) + design.l4  # hip points above the soles [m]
    q_standing = np.concatenate([[0.0, 0.0, height, 0.0, 0.0, 0.0, 1.0], leg, leg])
    motors = tuple(f"{p}{m}" for p, _ in SIDES for m in MOTORS)
    eff = np.array([design.motors[m].effort for _ in SIDES for m in MOTORS])
    vel = np.array([design.motors[m].velocity for _ in SIDES for m in MOTORS])
    name = f"{design.name}_biped" if variant == "decart" else f"{design.name}_serial_biped"
    return DecartRobot(
        name=name,
        pin_model=model,
        joint_names=joints,
        left_foot_frame=f"left_{SOLE}",
        right_foot_frame=f"right_{SOLE}",
        foot_contacts=foot_corners(design),
        foot_half_size=(g.foot_length / 2, g.foot_width / 2),
        friction=options.friction,
        q_standing=q_standing,
        motor_names=motors,
        motor_effort=eff,
        motor_velocity=vel,
        spec_factory=BipedFactory(dumps(design), variant, options),
        plant_joints=joints,
        loops=LOOPS if variant == "decart" else (),
        design=design,
        variant=variant,
        options=options,
    )
