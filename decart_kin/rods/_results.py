"""Typed results of the rod linkage solvers, and the names and order of the rods they describe."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Final, Literal

import numpy as np

from ..errors import InvalidInput

#: Rods in the order of every (..., N_RODS) array.
ROD_NAMES: Final[tuple[str, ...]] = (
    "thigh_front_a",
    "thigh_rear_a",
    "knee_front_a",
    "knee_rear_a",
    "pushrod_a",
    "thigh_front_b",
    "thigh_rear_b",
    "knee_front_b",
    "knee_rear_b",
    "pushrod_b",
)
#: The two sets of rods: a front/rear pair shares its channel's load.
RodSet = Literal["front", "rear"]
#: The three stages of a channel.
RodStage = Literal["thigh", "knee", "pushrod"]
#: The two stages made of a front/rear pair.
PairStage = Literal["thigh", "knee"]
#: Set of each rod (the pushrods run in front of the shin to the front of the foot).
ROD_SETS: Final[tuple[RodSet, ...]] = ("front", "rear", "front", "rear", "front") * 2
#: Stage of each rod: "thigh" and "knee" (front/rear pairs) and "pushrod".
ROD_STAGES: Final[tuple[RodStage, ...]] = ("thigh", "thigh", "knee", "knee", "pushrod") * 2
MOTOR_NAMES: Final[tuple[str, str]] = ("ankle_motor_a", "ankle_motor_b")
N_RODS: Final = len(ROD_NAMES)
#: Both sets within this of a dead centre at once is rejected (the issue's claim) [rad].
DEAD_CENTRE_LIMIT_RAD: Final = math.radians(5.0)
#: A pushrod must keep at least this transmission margin over the working range [rad].
PUSHROD_MIN_MARGIN_RAD: Final = math.radians(10.0)
#: Loop-closure tolerance [m] of solutions that are returned.
RESIDUAL_TOL_M: Final = 1e-9


@dataclass(frozen=True)
class RodState:
    """The linkage at a batch of poses (shape ``(...)``); see :mod:`decart_kin.rods` for frames.

    Attributes:
        leg_length_angle: (...,) leg-length joint [rad].
        ankle_roll: (...,) ankle roll joint [rad].
        ankle_pitch: (...,) ankle pitch joint [rad].
        motor_angles: (..., 2) ``ankle_motor_a``, ``ankle_motor_b`` crank angles [rad] (0 at the reference pose).
        lever_angles: (..., 2) pushrod lever angle on the shin, per channel [rad] (about +y, 0 = shin x).
        endpoints: (..., 10, 2, 3) end points of each rod [m], hip_link frame (``ROD_NAMES`` order).
        transmission_angle: (..., 10) angle between a rod and the crank arm that drives it [rad], in [0, pi].
        dead_centre_margin: (..., 10) distance of that angle from 0 or pi [rad] (for a pushrod: the
            smaller of its lever end and foot end).
        foot_transmission_angle: (..., 2) pushrod a/b angle with the foot arm (ankle to ball joint) [rad].
        load_share: (..., 10) share of its group's load: torque share within a front/rear pair, force
            share |f| / (|f_a| + |f_b|) for the two pushrods (for ``ankle_torque``).
        active: (..., 10) True for the rod of a pair with the larger share, and always for a pushrod.
        axial_force: (..., 10) rod tension [N] (negative: compression) for ``ankle_torque``.
        ankle_torque: (..., 2) (roll, pitch) torque [N·m] the rods deliver to the foot, used for the loads.
        motor_torque: (..., 2) motor torques [N·m] that deliver ``ankle_torque``.
        residual: (...,) largest loop-closure error over all rods [m] (rod length from the end points
            minus its nominal length).
        pivots: name -> (..., 3) points [m], hip_link frame: motors, idlers, levers and the leg's joints.
    """

    leg_length_angle: np.ndarray
    ankle_roll: np.ndarray
    ankle_pitch: np.ndarray
    motor_angles: np.ndarray
    lever_angles: np.ndarray
    endpoints: np.ndarray
    transmission_angle: np.ndarray
    dead_centre_margin: np.ndarray
    foot_transmission_angle: np.ndarray
    load_share: np.ndarray
    active: np.ndarray
    axial_force: np.ndarray
    ankle_torque: np.ndarray
    motor_torque: np.ndarray
    residual: np.ndarray
    pivots: dict[str, np.ndarray]

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape of the poses."""
        return tuple(self.leg_length_angle.shape)

    def active_set(self, stage: PairStage = "thigh") -> np.ndarray:
        """(..., 2) ``"front"``/``"rear"``: the active set of a stage's pair, per channel (a, b)."""
        i = ROD_STAGES.index(stage)
        front = np.stack([self.active[..., i], self.active[..., i + 5]], axis=-1)
        return np.where(front, "front", "rear")

    def to_dict(self, index: tuple[int, ...] | int = ()) -> dict[str, Any]:
        """The JSON structure of one pose (``decart rods --json``, the app's ``/api/rods``).

        ``motor_angles`` is a dict motor name -> angle [rad]; ``endpoints`` are two points
        [m] in the hip_link frame. ``index`` picks a pose of a batch.
        """
        idx = (index,) if isinstance(index, int) else tuple(index)
        if len(idx) != len(self.shape):
            raise InvalidInput(f"index: {index!r} must pick one pose of a batch of shape {self.shape}")

        def t(a: Any) -> np.ndarray:
            return np.asarray(a)[idx] if idx else np.asarray(a)

        try:
            t(self.leg_length_angle)
        except IndexError:
            raise InvalidInput(f"index: {index!r} is out of range for a batch of shape {self.shape}") from None
        rods = []
        for k, name in enumerate(ROD_NAMES):
            rods.append(
                {
                    "name": name,
                    "set": ROD_SETS[k],
                    "stage": ROD_STAGES[k],
                    "channel": name[-1],
                    "active": bool(t(self.active)[k]),
                    "load_share": float(t(self.load_share)[k]),
                    "transmission_angle_rad": float(t(self.transmission_angle)[k]),
                    "dead_centre_margin_rad": float(t(self.dead_centre_margin)[k]),
                    "axial_force_n": float(t(self.axial_force)[k]),
                    "endpoints": t(self.endpoints)[k].tolist(),
                }
            )
        act = t(self.active)
        return {
            "leg_length_angle": float(t(self.leg_length_angle)),
            "ankle_roll": float(t(self.ankle_roll)),
            "ankle_pitch": float(t(self.ankle_pitch)),
            "motor_angles": {m: float(v) for m, v in zip(MOTOR_NAMES, t(self.motor_angles), strict=True)},
            "frame": "hip_link",
            "units": {"length": "m", "angle": "rad", "force": "N", "torque": "N·m"},
            "rods": rods,
            "active_set": {
                stage: {
                    ch: ("front" if act[ROD_STAGES.index(stage) + off] else "rear") for ch, off in (("a", 0), ("b", 5))
                }
                for stage in ("thigh", "knee")
            },
            "ankle_torque_nm": {"roll": float(t(self.ankle_torque)[0]), "pitch": float(t(self.ankle_torque)[1])},
            "motor_torque_nm": {m: float(v) for m, v in zip(MOTOR_NAMES, t(self.motor_torque), strict=True)},
            "pivots": {k: t(v).tolist() for k, v in self.pivots.items()},
            "residual": float(t(self.residual)),
        }


@dataclass(frozen=True)
class RodForward:
    """Ankle angles from motor angles (:func:`~decart_kin.rods.forward_rods`).

    Attributes:
        ankle_roll: (...,) [rad].
        ankle_pitch: (...,) [rad].
        residual: (...,) largest pushrod loop-closure error at the solution [m].
        iterations: Newton iterations the batch needed.
    """

    ankle_roll: np.ndarray
    ankle_pitch: np.ndarray
    residual: np.ndarray
    iterations: int


@dataclass(frozen=True)
class RodJacobian:
    """Motor-ankle Jacobian and the ankle torque the motor limits allow (:func:`~decart_kin.rods.rod_jacobian`).

    Attributes:
        motor_per_ankle: (..., 2, 2) d(motor a, motor b) / d(ankle roll, ankle pitch) [rad/rad]
            at a fixed knee; rows motors, columns (roll, pitch).
        motor_per_knee: (..., 2) d(motor a, motor b) / d(leg_length) at fixed ankle joints [rad/rad].
        ankle_per_motor: (..., 2, 2) its inverse: d(roll, pitch) / d(motor a, motor b).
        max_roll_torque: (...,) largest pure roll torque [N·m] with both motors within their effort.
        max_pitch_torque: (...,) largest pure pitch torque [N·m] with both motors within their effort.
    """

    motor_per_ankle: np.ndarray
    motor_per_knee: np.ndarray
    ankle_per_motor: np.ndarray
    max_roll_torque: np.ndarray
    max_pitch_torque: np.ndarray
