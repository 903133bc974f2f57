"""Working with the exported DecARt MJCF in MuJoCo: assembled poses and loop residuals.

* :func:`assembled_qpos` turns the six actuated joint angles into a full ``qpos`` of
  the closed-chain model (every passive joint of the knee and of the rods), from the
  closed forms: the 4-bar and the gear pair (``knee_upper = knee_lower = -leg_length``,
  ``four_bar = leg_length``) and the rod solver (:func:`decart_kin.rods.solve_rods`:
  motor angles, rod directions, pushrod end points).
* :func:`loop_residuals` measures how far each ``connect`` is from closed (the distance
  of its two sites) and the gear equality's error.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from ..conventions import ACTUATED_JOINTS
from ..design import Design
from ..errors import InvalidInput
from ..rods import MOTOR_NAMES, ROD_NAMES, solve_rods
from ._linkage import GEAR_RATIO, LOOPS


@dataclass(frozen=True)
class Residuals:
    """Loop-closure errors of one MuJoCo state.

    Attributes:
        loops: connect name -> distance of its two sites [m] (:data:`decart_kin.mjcf.LOOPS`).
        gear: |knee_lower - GEAR_RATIO * knee_upper| [rad].
    """

    loops: Mapping[str, float]
    gear: float

    @property
    def worst_m(self) -> float:
        """The largest connect residual [m]."""
        return max(self.loops.values())


def qpos_index(model: mujoco.MjModel, joint: str) -> int:
    """Address in ``qpos`` of a hinge joint named ``joint``."""
    return int(model.jnt_qposadr[model.joint(joint).id])


class LoopProbe:
    """Reads the loop residuals of one model fast (site and joint addresses looked up once)."""

    def __init__(self, model: mujoco.MjModel) -> None:
        """Look up the two sites of every connect in :data:`LOOPS` and the two knee joints of ``model``."""
        self.s1 = np.array([model.site(f"{name}:1").id for name in LOOPS])
        self.s2 = np.array([model.site(f"{name}:2").id for name in LOOPS])
        self.lower, self.upper = qpos_index(model, "knee_lower"), qpos_index(model, "knee_upper")

    def distances(self, data: mujoco.MjData) -> np.ndarray:
        """(len(LOOPS),) distance [m] of each connect's two sites (positions must be current)."""
        return np.linalg.norm(data.site_xpos[self.s1] - data.site_xpos[self.s2], axis=1)

    def gear(self, data: mujoco.MjData) -> float:
        """|knee_lower - GEAR_RATIO * knee_upper| [rad]."""
        return float(abs(data.qpos[self.lower] - GEAR_RATIO * data.qpos[self.upper]))

    def __call__(self, data: mujoco.MjData) -> Residuals:
        """The :class:`Residuals` of ``data``."""
        dist = self.distances(data)
        return Residuals(loops=dict(zip(LOOPS, (float(v) for v in dist), strict=True)), gear=self.gear(data))


def loop_residuals(model: mujoco.MjModel, data: mujoco.MjData) -> Residuals:
    """The loop residuals of ``data`` (positions must be current: call ``mj_forward``/``mj_step`` first)."""
    return LoopProbe(model)(data)


def _angle_xz(v: np.ndarray) -> float:
    """Direction angle about +y of v's x-z part (u(a) = (cos a, 0, -sin a))."""
    return math.atan2(-v[2], v[0])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _axis_angle(axis: np.ndarray, a: float) -> np.ndarray:
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def _universal(d0: np.ndarray, n: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """(theta1 about y, theta2 about n) with Ry(theta1) Rn(theta2) d0 along ``target`` (all unit, lever frame)."""
    y = np.array([0.0, 1.0, 0.0])
    a, b = float(y @ d0), float(y @ np.cross(n, d0))
    r = math.hypot(a, b)
    phi = math.atan2(b, a)
    c = max(-1.0, min(1.0, float(target @ y) / r))
    cands = [phi + math.acos(c), phi - math.acos(c)]
    t2 = min((math.remainder(t, 2 * math.pi) for t in cands), key=abs)
    w = _axis_angle(n, t2) @ d0
    t1 = math.remainder(_angle_xz(target) - _angle_xz(w), 2 * math.pi)
    return t1, t2


def assembled_qpos(model: mujoco.MjModel, design: Design, q: Sequence[float] | Mapping[str, float]) -> np.ndarray:
    """A ``qpos`` of the DecARt MJCF with every loop closed, for the six actuated joint angles ``q`` [rad].

    ``q`` is a sequence in :data:`decart_kin.conventions.ACTUATED_JOINTS` order or a
    mapping joint -> angle (missing joints 0). The ankle angles must lie in the range the
    rods serve (:func:`decart_kin.rods.working_range`).
    """
    if isinstance(q, Mapping):
        bad = [k for k in q if k not in ACTUATED_JOINTS]
        if bad:
            raise InvalidInput(f"q: unknown joints {bad}; expected some of {', '.join(ACTUATED_JOINTS)}")
        values = {j: float(q.get(j, 0.0)) for j in ACTUATED_JOINTS}
    else:
        if len(q) != len(ACTUATED_JOINTS):
            raise InvalidInput(
                f"q: expected {len(ACTUATED_JOINTS)} angles ({', '.join(ACTUATED_JOINTS)}), got {len(q)}"
            )
        values = dict(zip(ACTUATED_JOINTS, (float(v) for v in q), strict=True))
    qpos = np.array(model.qpos0, dtype=float)

    def put(joint: str, v: float) -> None:
        qpos[qpos_index(model, joint)] = v

    j3 = values["leg_length"]
    for j, v in values.items():
        put(j, v)
    put("knee_upper", -j3)
    put("knee_lower", GEAR_RATIO * -j3)
    put("four_bar", j3)
    st = solve_rods(design, j3, values["ankle_roll"], values["ankle_pitch"])
    st0 = solve_rods(design, 0.0, 0.0, 0.0)
    ends, ends0 = np.asarray(st.endpoints), np.asarray(st0.endpoints)
    for c, ch in enumerate("ab"):
        m = float(st.motor_angles[c])
        put(MOTOR_NAMES[c], m)
        put(f"ankle_idler_{ch}", m)
        put(f"ankle_lever_{ch}", m)
        for k in range(4):
            rod = ROD_NAMES[5 * c + k]
            # thigh rods stay parallel to the thigh (turned by leg_length), knee rods keep their direction
            put(f"{rod}_hinge", (j3 if k < 2 else 0.0) - m)
        rod = ROD_NAMES[5 * c + 4]
        d0 = ends0[5 * c + 4, 1] - ends0[5 * c + 4, 0]
        d = _ry(m).T @ (ends[5 * c + 4, 1] - ends[5 * c + 4, 0])  # in the lever's frame
        y = np.array([0.0, 1.0, 0.0])
        n = np.cross(y, d0)
        t1, t2 = _universal(d0 / np.linalg.norm(d0), n / np.linalg.norm(n), d / np.linalg.norm(d))
        put(f"{rod}_u1", t1)
        put(f"{rod}_u2", t2)
    return qpos
