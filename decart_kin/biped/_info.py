"""Figures of a biped (:func:`biped_info`, what ``decart biped --info`` prints) and whether it can stand.

:func:`standing_problems` is the check a walking run makes before it starts: a design whose biped
cannot hold its own standing pose (the static motor torques beyond their limits, the pose out of
the joint ranges) is bad input, not a fall.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..design import Design
from ._build import ROD_LINKAGE_MASS_KG, Variant, biped_spec, check_variant
from ._options import BipedOptions
from ._robot import WalkingRobot, decart_robot


def static_torques(robot: WalkingRobot, q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(joint torques (n,) [N·m], vertical corner forces (8,) [N]) holding ``q`` (default: standing) still.

    The weight is shared by the eight sole corners with the least-norm vertical forces that balance
    the base (Pinocchio gravity and contact Jacobians); the joint torques are what is left.
    """
    import pinocchio as pin

    model = robot.pin_model
    data = model.createData()
    q = robot.q_standing if q is None else np.asarray(q, dtype=float)
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    rows = []
    for frame in (robot.left_foot_frame, robot.right_foot_frame):
        fid = model.getFrameId(frame)
        J6 = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        R = data.oMf[fid].rotation
        for c in robot.foot_contacts:
            Jp = J6[:3] - pin.skew(R @ c) @ J6[3:]
            rows.append(Jp[2])
    Jz = np.array(rows)
    f = np.linalg.lstsq(Jz[:, :6].T, g[:6], rcond=None)[0]
    return g[6:] - Jz[:, 6:].T @ f, f


def standing_problems(robot: WalkingRobot) -> list[str]:
    """Why ``robot`` cannot stand in its standing pose (empty when it can); each names the value and its limit."""
    problems: list[str] = []
    model = robot.pin_model
    q = robot.q_standing
    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    for name, v, a, b in zip(robot.joint_names, q[7:], lo, hi, strict=True):
        if not a - 1e-9 <= v <= b + 1e-9:
            problems.append(f"standing pose: {name} = {v:.4g} rad is outside its range [{a:.4g}, {b:.4g}] rad")
    tau, f = static_torques(robot)
    if np.any(f < 0):
        problems.append(f"standing pose: the centre of mass is not over the feet (corner force {f.min():.4g} N < 0)")
    motor = robot.motor_map(q) @ tau
    for name, t, e in zip(robot.motor_names, motor, robot.motor_effort, strict=True):
        if abs(t) > e:
            problems.append(f"standing: {name} needs {abs(t):.4g} N·m to hold the pose; its effort is {e:.4g} N·m")
    return problems


def biped_info(design: Design, variant: Variant = "decart", options: BipedOptions | None = None) -> dict[str, Any]:
    """The biped's figures (SI units): masses, torso, hips, feet, contact, plant sizes, standing pose and torques."""
    options = options or BipedOptions()
    variant = check_variant(variant)
    robot = decart_robot(design, variant, options)
    m = biped_spec(design, variant, options, floor=False).compile()
    tau, f = static_torques(robot)
    motor = robot.motor_map(robot.q_standing) @ tau
    com_x, com_y, com_z = options.arm_com_m
    return {
        "name": robot.name,
        "variant": variant,
        "total_mass_kg": round(float(m.body_mass.sum()), 6),
        "controller_model_mass_kg": round(float(sum(i.mass for i in robot.pin_model.inertias)), 6),
        "leg_mass_kg": round(design.leg_mass_kg + (ROD_LINKAGE_MASS_KG if variant == "decart" else 0.0), 6),
        "rod_linkage_mass_kg": ROD_LINKAGE_MASS_KG if variant == "decart" else 0.0,
        "torso_mass_kg": options.torso_mass_kg,
        "torso_com_m": list(options.torso_com_m),
        "torso_inertia_kgm2": [round(v, 6) for v in options.torso_inertia],
        "arm_mass_kg": options.arm_mass_kg,
        "arm_com_m": [com_x, com_y, com_z],
        "hip_width_m": options.hip_width_m,
        "foot_contacts_m": robot.foot_contacts.round(6).tolist(),
        "contact_radius_m": options.contact_radius_m,
        "friction": options.friction,
        "timestep_s": options.timestep_s,
        "plant": {"nq": int(m.nq), "nv": int(m.nv), "nu": int(m.nu), "equalities": int(m.neq)},
        "standing_q": {n: round(float(v), 6) for n, v in zip(robot.joint_names, robot.q_standing[7:], strict=True)},
        "standing_hip_height_m": round(float(robot.q_standing[2]), 6),
        "standing_motor_torque_nm": {n: round(float(t), 4) for n, t in zip(robot.motor_names, motor, strict=True)},
        "standing_problems": standing_problems(robot),
        "sources": "torso and arms: Unitree G1 29-dof rev 1.0 upper body, torso scaled to a 35 kg total "
        "(decart_kin/biped/options.py); hip width, friction: our choices",
    }


__all__ = ["biped_info", "standing_problems", "static_torques"]
