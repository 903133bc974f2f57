"""The inverse solvers of the linkage: joint state -> motor angles, rod state and the motor-ankle Jacobian."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput, UnreachableTarget
from ._geometry import LinkageCore, det_inv, inverse_lever
from ._inputs import angle_arrays, check_range
from ._linkage import HasLinkage, RodLinkage, linkage_of
from ._results import RodJacobian, RodState
from ._statics import rod_state
from ._validation import WorkingRange


def working_range(design: HasLinkage) -> WorkingRange:
    """Ranges [rad] the rods serve: the leg-length range, and the ankle ranges the rods declare cut to the joints'."""
    return linkage_of(design).working_range()


def linkage_core(design: HasLinkage) -> LinkageCore:
    """The precomputed geometry of a design's linkage (for benchmarks and independent checks)."""
    return linkage_of(design).core


def check_rods(design: HasLinkage, n_knee: int = 61, n_pitch: int = 41, n_roll: int = 13) -> list[str]:
    """Every problem of a design's rod linkage (:meth:`RodLinkage.check`); empty when sound."""
    return linkage_of(design).check(n_knee, n_pitch, n_roll)


def _checked(
    linkage: RodLinkage, leg_length_angle: ArrayLike, ankle_roll: ArrayLike, ankle_pitch: ArrayLike
) -> list[np.ndarray]:
    j3, roll, pitch = angle_arrays(leg_length_angle=leg_length_angle, ankle_roll=ankle_roll, ankle_pitch=ankle_pitch)
    wr = linkage.working_range()
    check_range("leg_length_angle", j3, *wr["leg_length"])
    check_range("ankle_roll", roll, *wr["ankle_roll"], joint=linkage.ankle_roll_range)
    check_range("ankle_pitch", pitch, *wr["ankle_pitch"], joint=linkage.ankle_pitch_range)
    return [j3, roll, pitch]


def inverse_motor_angles(
    design: HasLinkage, leg_length_angle: ArrayLike, ankle_roll: ArrayLike, ankle_pitch: ArrayLike
) -> np.ndarray:
    """Only the motor angles (..., 2) [rad] of :func:`solve_rods` (closed form, the fast path)."""
    linkage = linkage_of(design)
    j3, roll, pitch = _checked(linkage, leg_length_angle, ankle_roll, ankle_pitch)
    return inverse_lever(linkage.core, j3, roll, pitch).motor


def solve_rods(
    design: HasLinkage,
    leg_length_angle: ArrayLike,
    ankle_roll: ArrayLike,
    ankle_pitch: ArrayLike,
    *,
    ankle_torque: ArrayLike = (0.0, 1.0),
) -> RodState:
    """Inverse: joint state -> motor angles, every rod's end points, angles and loads, and the residual.

    Args:
        design: a design with a ``[rods]`` section (or a :class:`RodLinkage`).
        leg_length_angle: (...,) leg-length joint [rad], within ``leg_length`` [lower, upper].
        ankle_roll: (...,) ankle roll joint [rad], within the rods' working range.
        ankle_pitch: (...,) ankle pitch joint [rad], within the rods' working range.
        ankle_torque: (..., 2) (roll, pitch) torque [N·m] the rods deliver to the foot, for the loads
            (default: a unit pitch torque; load shares of the pairs do not depend on it).

    Raises:
        InvalidInput: a value outside its joint range (the message names it and the range), or non-finite.
        UnreachableTarget: an ankle angle inside its joint range but outside the range the rods serve.
    """
    linkage = linkage_of(design)
    j3, roll, pitch = _checked(linkage, leg_length_angle, ankle_roll, ankle_pitch)
    tau = np.asarray(ankle_torque, dtype=float)
    if tau.shape[-1:] != (2,) or not np.all(np.isfinite(tau)):
        raise InvalidInput(f"ankle_torque: expected finite (..., 2) (roll, pitch) [N·m], got shape {tau.shape}")
    tau = np.broadcast_to(tau, j3.shape + (2,))
    raw = inverse_lever(linkage.core, j3, roll, pitch)
    if np.any(raw.ratio > 1.0 + 1e-12):  # pragma: no cover - excluded by the design validation
        raise UnreachableTarget("the pushrod loop does not close at this pose")
    return rod_state(linkage.core, j3, roll, pitch, raw, tau)


def rod_jacobian(
    design: HasLinkage, leg_length_angle: ArrayLike, ankle_roll: ArrayLike, ankle_pitch: ArrayLike
) -> RodJacobian:
    """Motor-ankle Jacobian at joint states (...,) [rad], and the torque the motor limits allow [N·m]."""
    linkage = linkage_of(design)
    core = linkage.core
    j3, roll, pitch = _checked(linkage, leg_length_angle, ankle_roll, ankle_pitch)
    alpha, _ = core.lever_angle(roll, pitch)
    J = core.pushrod_jacobian(roll, pitch, alpha)[0]
    Jinv, _ = det_inv(J)
    eff = np.array(linkage.motor_effort)
    # pure torque tau e_k needs motor torques tau J^-T e_k: column k of J^-T = row k of J^-1
    with np.errstate(divide="ignore"):
        t_roll = np.min(eff / np.abs(Jinv[..., 0, :]), axis=-1)
        t_pitch = np.min(eff / np.abs(Jinv[..., 1, :]), axis=-1)
    return RodJacobian(
        motor_per_ankle=J,
        motor_per_knee=np.full(j3.shape + (2,), -1.0),
        ankle_per_motor=Jinv,
        max_roll_torque=t_roll,
        max_pitch_torque=t_pitch,
    )
