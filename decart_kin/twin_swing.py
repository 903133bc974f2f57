"""A scenario for teaching: the same foot swing on DecARt and DecARt-S, as joint trajectories of both legs."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .conventions import ACTUATED_JOINTS
from .design import Design
from .errors import InvalidInput
from .fast import CubicSwing
from .kinematics import inverse_kinematics
from .serial import serial_geometry, serial_ik


@dataclass(frozen=True)
class TwinSwing:
    """DecARt and DecARt-S following the same sole trajectory.

    Attributes:
        t_s: (n,) sample times [s], 0 to ``duration_s``.
        sole_m: (n, 3) the sole path both legs follow [m] (foot flat).
        q_decart: (n, 6) DecARt joints [rad], ``ACTUATED_JOINTS`` order (closed-form IK).
        q_serial: (n, 6) DecARt-S joints [rad], ``SERIAL_ACTUATED_JOINTS`` order (:func:`serial_ik`).
        qd_decart, qd_serial: (n, 6) joint speeds [rad/s] (central differences of q over t).
        peak_speed_decart_radps, peak_speed_serial_radps: joint name -> largest |speed| [rad/s].
        joints_decart, joints_serial: the joint names of each leg.
    """

    t_s: np.ndarray
    sole_m: np.ndarray
    q_decart: np.ndarray
    q_serial: np.ndarray
    qd_decart: np.ndarray
    qd_serial: np.ndarray
    peak_speed_decart_radps: dict[str, float]
    peak_speed_serial_radps: dict[str, float]
    joints_decart: tuple[str, ...]
    joints_serial: tuple[str, ...]


def twin_swing(design: Design, duration_s: float = 1.0, samples: int = 61, tilt_deg: float = 30.0,
               length_factor: float = 0.98) -> TwinSwing:
    """The FAST swing (DECART.md §6) of the ankle, foot flat, as joint trajectories of DecARt and DecARt-S.

    The ankle moves on the OCS2-style cubic swing (:class:`decart_kin.fast.CubicSwing`) from the leg
    tilted ``tilt_deg`` [deg] back to ``tilt_deg`` forward at ``length_factor`` of the stretched
    hip-to-ankle distance, apex at mid-swing from the tilt; the sole stays flat below the ankle. Both legs
    reach the same sole targets (DecARt by :func:`decart_kin.kinematics.inverse_kinematics`, DecARt-S by
    :func:`serial_ik`), sampled at ``samples`` times over ``duration_s`` [s].

    Raises:
        InvalidInput: a parameter outside its range (named, with the range).
        UnreachableTarget: a design whose legs cannot follow this swing (from either IK).
    """
    problems = []
    for name, v, lo, hi in (("duration_s", duration_s, 1e-3, 100.0), ("tilt_deg", tilt_deg, 0.0, 60.0),
                            ("length_factor", length_factor, 0.1, 1.0)):
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not (lo < v <= hi):
            problems.append(f"{name}={v!r}: valid range ({lo:g}, {hi:g}]")
    if not isinstance(samples, int) or isinstance(samples, bool) or not 3 <= samples <= 2000:
        problems.append(f"samples={samples!r}: an integer in [3, 2000]")
    if problems:
        raise InvalidInput("twin_swing: " + "; ".join(problems))
    g = serial_geometry(design)
    rho = length_factor * min(design.ankle_reach_m[1], g.ankle_reach_m[1])
    a = math.radians(tilt_deg)
    start = np.array([-rho * math.sin(a), 0.0, -rho * math.cos(a)])
    end = np.array([rho * math.sin(a), 0.0, -rho * math.cos(a)])
    swing = CubicSwing(start, end, np.array([0.0, 0.0, 1.0]), rho * (1.0 - math.cos(a)), float(duration_s))
    t = np.linspace(0.0, float(duration_s), samples)
    ankle, _, _ = swing.evaluate(t)
    sole = ankle + g.sole_m  # foot flat: the sole offset is not rotated
    q_d = np.array(inverse_kinematics(design, ankle - np.array([0.0, 0.0, design.l4])).q)
    q_s = np.array(serial_ik(design, sole))
    qd_d = np.gradient(q_d, t, axis=0)
    qd_s = np.gradient(q_s, t, axis=0)
    return TwinSwing(
        t_s=t, sole_m=sole, q_decart=q_d, q_serial=q_s, qd_decart=qd_d, qd_serial=qd_s,
        peak_speed_decart_radps={n: float(v) for n, v in zip(ACTUATED_JOINTS, np.abs(qd_d).max(0), strict=True)},
        peak_speed_serial_radps={n: float(v) for n, v in zip(g.joints, np.abs(qd_s).max(0), strict=True)},
        joints_decart=tuple(ACTUATED_JOINTS), joints_serial=g.joints,
    )
