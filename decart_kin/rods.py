"""The closed-chain ankle rod linkage: inverse, forward, Jacobian, loads (batch-first numpy).

Geometry (``docs/rods.md`` has the figure; parameters in :class:`~decart_kin.rods_geometry.RodGeometry`).
Each ankle motor drives one channel, channel ``a`` in the plane y = +w, ``b`` in y = -w:

1. **thigh rods** (hip link -> knee link): the motor's double crank (two arms, front and
   rear, about 90 degrees apart) and an equal idler on the knee link form two
   parallelograms with the thigh, because the knee link only translates relative to
   the hip link (DECART.md §2). The idler turns exactly with the motor.
2. **knee rods** (knee link): a second quartered pair couples that idler to a lever
   coaxial with the lower knee axis, which therefore also turns exactly with the motor.
3. **pushrod** (shin -> foot): one rod per channel from that lever down the shin to a
   ball joint on the foot, ahead of the ankle. The two pushrods at y = +/-w make a
   2-RSU parallel ankle: their sum pitches the foot, their difference rolls it.

Every front/rear pair is a parallelogram that closes at any angle; only the pushrod
loop has a shape: it closes in closed form (a circle meets a sphere: one equation
``a cos(alpha) + b sin(alpha) = c``) in the inverse direction; the forward direction
(two lever angles -> roll and pitch) is two coupled equations, solved by Newton.

Frames and units: every end point is in the **hip_link** frame (moves with the leg
pitch; origin on the leg-pitch axis; x forward, y left, z up) [m]. Angles [rad]. A
motor angle is the turn of its crank about +y from the reference pose (leg stretched,
ankle roll = pitch = 0), where both motor angles are 0. Since every pair turns 1:1,
``motor = lever angle on the shin - leg_length - lever angle at the reference``.

Static model for load shares: every rod is an axial spring of the same stiffness k.
A front/rear pair carries its channel's torque T in the stiffness-weighted
least-squares way: rod i with signed moment arm s_i takes force -s_i T / sum(s^2)
and the torque share s_i^2 / sum(s^2) (the minimum-strain-energy, i.e. k-weighted
pseudo-inverse, solution); the rod with the larger share is *active*. With arms
90 degrees apart, s_front^2 + s_rear^2 = r^2 at any pose, so the pair is as stiff in
every pose and the two rods are never at a dead centre together. The two pushrods
are statically determinate: their forces follow from the ankle torque alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from .design import Design
from .errors import InvalidDesign, InvalidInput, UnreachableTarget
from .rods_geometry import RodGeometry

#: Rods in the order of every (..., N_RODS) array.
ROD_NAMES: tuple[str, ...] = (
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
RodSet = Literal["front", "rear"]
#: Set of each rod (the pushrods run in front of the shin to the front of the foot).
ROD_SETS: tuple[str, ...] = ("front", "rear", "front", "rear", "front") * 2
#: Stage of each rod: "thigh" and "knee" (front/rear pairs) and "pushrod".
ROD_STAGES: tuple[str, ...] = ("thigh", "thigh", "knee", "knee", "pushrod") * 2
MOTOR_NAMES: tuple[str, str] = ("ankle_motor_a", "ankle_motor_b")
N_RODS = len(ROD_NAMES)
#: Both sets within this of a dead centre at once is rejected (the issue's claim) [rad].
DEAD_CENTRE_LIMIT_RAD = math.radians(5.0)
#: A pushrod must keep at least this transmission margin over the working range [rad].
PUSHROD_MIN_MARGIN_RAD = math.radians(10.0)
#: Loop-closure tolerance [m] of solutions that are returned.
RESIDUAL_TOL_M = 1e-9
_RANGE_TOL = 1e-12  # [rad] slack on ranges for rounding
_SIGNS = (1.0, -1.0)  # channel a: y > 0, channel b: y < 0


# ---------------------------------------------------------------------------
# typed results


@dataclass(frozen=True)
class RodState:
    """The linkage at a batch of poses (shape ``(...)``); see the module docstring for frames.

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
        return self.leg_length_angle.shape

    def active_set(self, stage: Literal["thigh", "knee"] = "thigh") -> np.ndarray:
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
        try:
            t = (lambda a: np.asarray(a)[idx]) if idx else (lambda a: np.asarray(a))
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
    """Ankle angles from motor angles (:func:`forward_rods`).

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
    """Motor-ankle Jacobian and the ankle torque the motor limits allow (:func:`rod_jacobian`).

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


# ---------------------------------------------------------------------------
# input handling


def _rods_of(design: Design) -> RodGeometry:
    if design.rods is None:
        raise InvalidDesign(["rods: this design has no [rods] section; see urdf/decart.toml for one"])
    return design.rods


def working_range(design: Design) -> dict[str, tuple[float, float]]:
    """Ranges [rad] the rods serve: the leg-length range, and the ankle ranges the rods declare cut to the joints'."""
    g = _rods_of(design)
    jr, jp, jk = design.joints["ankle_roll"], design.joints["ankle_pitch"], design.joints["leg_length"]
    return {
        "leg_length": (jk.lower, jk.upper),
        "ankle_roll": (max(jr.lower, -g.ankle_roll_limit), min(jr.upper, g.ankle_roll_limit)),
        "ankle_pitch": (max(jp.lower, g.ankle_pitch_lower), min(jp.upper, g.ankle_pitch_upper)),
    }


def _arrays(**named) -> list[np.ndarray]:
    out = []
    for name, v in named.items():
        a = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))
            at = f" at index {tuple(int(i) for i in bad[0])}" if a.ndim else ""
            v = a[tuple(bad[0])] if a.ndim else a
            raise InvalidInput(f"{name}: non-finite value {v!r}{at}; expected finite numbers [rad]")
        out.append(a)
    try:
        return list(np.broadcast_arrays(*out))
    except ValueError:
        shapes = ", ".join(f"{n} {np.shape(v)}" for n, v in named.items())
        raise InvalidInput(f"shapes do not broadcast: {shapes}") from None


def _check_range(name: str, a: np.ndarray, lo: float, hi: float, joint: tuple[float, float] | None = None) -> None:
    bad = (a < lo - _RANGE_TOL) | (a > hi + _RANGE_TOL)
    if not bad.any():
        return
    idx = tuple(int(i) for i in np.argwhere(bad)[0]) if a.ndim else ()
    v = float(a[idx])
    where = f" (batch index {idx}, {int(bad.sum())} out of range in all)" if idx else ""
    if joint is not None and joint[0] - _RANGE_TOL <= v <= joint[1] + _RANGE_TOL:
        raise UnreachableTarget(
            f"{name}: {v:.6g} rad is inside the joint range [{joint[0]:g}, {joint[1]:g}] rad but outside the "
            f"range the ankle rods serve, [{lo:.6g}, {hi:.6g}] rad{where}",
            index=idx,
            count=int(bad.sum()),
        )
    raise InvalidInput(f"{name}: {v:.6g} rad is out of range; valid range [{lo:.6g}, {hi:.6g}] rad{where}")


# ---------------------------------------------------------------------------
# the core geometry (plain numpy on broadcast arrays; no range checks)


def _u(a: np.ndarray) -> np.ndarray:
    """(..., 3) direction at angle a about +y: Ry(a) x = (cos a, 0, -sin a)."""
    return np.stack([np.cos(a), np.zeros_like(a), -np.sin(a)], axis=-1)


class _Core:
    """Fixed numbers of one design's linkage."""

    def __init__(self, design: Design):
        g = _rods_of(design)
        self.g = g
        self.l1, self.l2, self.l3 = design.l1, design.l2, design.l3
        self.rho = design.l2 + g.pushrod_length_over_shin
        self.o = np.array([g.motor_x, 0.0, g.motor_height])  # motor (and idler) offset from the leg-length (knee) axis
        k = np.array([-g.motor_x, 0.0, -(design.l3 + g.motor_height)])  # idler to lower knee axis, knee-link frame
        self.knee_rod_len = float(np.linalg.norm(k))
        self.kappa = math.atan2(-k[2], k[0])  # direction angle of the knee rods
        self.alpha0 = tuple(float(a) for a in self._lever_angle(np.zeros(()), np.zeros(()))[0])

    # -- pushrod loop, in the shin frame (origin on the lower knee axis, z up the shin) --
    def foot_points(self, roll, pitch):
        """(..., 2, 3) ball joints a, b in the shin frame, and their derivatives d/droll, d/dpitch."""
        g = self.g
        cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
        out, d_r, d_p = [], [], []
        for s in _SIGNS:
            fx, fy, fz = g.foot_x, s * g.foot_lateral_offset, g.foot_z
            # Ry(p) f = (fx cp + fz sp, fy, -fx sp + fz cp); then Rx(r)
            px, py, pz = fx * cp + fz * sp, fy + 0.0 * cp, -fx * sp + fz * cp
            qx, qz = -fx * sp + fz * cp, -fx * cp - fz * sp  # d/dp of px, pz
            out.append(np.stack([px, py * cr - pz * sr, py * sr + pz * cr - self.l2], axis=-1))
            d_r.append(np.stack([0.0 * px, -py * sr - pz * cr, py * cr - pz * sr], axis=-1))
            d_p.append(np.stack([qx, -qz * sr, qz * cr], axis=-1))
        return np.stack(out, axis=-2), np.stack(d_r, axis=-2), np.stack(d_p, axis=-2)

    def lever_tip(self, alpha):
        """(..., 2, 3) lever tips in the shin frame for lever angles alpha (..., 2)."""
        y = np.array([s * self.g.lateral_offset for s in _SIGNS])
        r = self.g.lever_radius
        return np.stack([r * np.cos(alpha), y + 0.0 * alpha, -r * np.sin(alpha)], axis=-1)

    def _lever_angle(self, roll, pitch):
        """Closed-form lever angles (..., 2) for the ankle pose, and the closure ratio |c|/R (..., 2) (> 1: open)."""
        F, _, _ = self.foot_points(roll, pitch)
        y = np.array([s * self.g.lateral_offset for s in _SIGNS])
        D = F - np.stack([np.zeros(2), y, np.zeros(2)], axis=-1)  # from the lever pivot
        r = self.g.lever_radius
        c = ((D * D).sum(-1) + r * r - self.rho**2) / (2.0 * r)
        R = np.hypot(D[..., 0], D[..., 2])
        ratio = np.abs(c) / np.where(R > 0, R, 1.0)
        beta = np.arctan2(D[..., 2], D[..., 0])
        # D_x cos(alpha) - D_z sin(alpha) = R cos(alpha + beta) = c; the lever on the foot point's side
        alpha = -beta - np.arccos(np.clip(c / np.where(R > 0, R, 1.0), -1.0, 1.0))
        alpha = np.arctan2(np.sin(alpha), np.cos(alpha))
        return alpha, ratio

    def pushrod_jacobian(self, roll, pitch, alpha):
        """d alpha / d(roll, pitch): (..., 2, 2), and the closure terms for statics."""
        F, dFr, dFp = self.foot_points(roll, pitch)
        T = self.lever_tip(alpha)
        d = F - T
        r = self.g.lever_radius
        dT = np.stack([-r * np.sin(alpha), 0.0 * alpha, -r * np.cos(alpha)], axis=-1)
        den = (d * dT).sum(-1)
        J = np.stack([(d * dFr).sum(-1) / den, (d * dFp).sum(-1) / den], axis=-1)
        return J, F, T, d, dFr, dFp, dT


def _wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def _det_inv(M):
    a, b, c, d = M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1]
    det = a * d - b * c
    det_s = np.where(np.abs(det) > 1e-300, det, 1e-300)
    inv = np.stack([np.stack([d, -b], -1), np.stack([-c, a], -1)], -2) / det_s[..., None, None]
    return inv, det


@dataclass(frozen=True)
class _Raw:
    alpha: np.ndarray  # (..., 2)
    ratio: np.ndarray  # (..., 2)
    motor: np.ndarray  # (..., 2)


def _inverse_raw(core: _Core, j3, roll, pitch) -> _Raw:
    alpha, ratio = core._lever_angle(roll, pitch)
    motor = _wrap(alpha - np.asarray(core.alpha0) - j3[..., None])
    return _Raw(alpha, ratio, motor)


def _pair_angles(core: _Core, j3, motor):
    """Per channel and pair rod: (..., 2, 4) signed angle from crank arm to rod direction [rad].

    Pair order thigh_front, thigh_rear, knee_front, knee_rear.
    """
    g = core.g
    t = j3 + 0.5 * math.pi  # thigh direction angle
    m = motor
    return np.stack(
        [
            _wrap(t[..., None] - (m + g.thigh_front_phase)),
            _wrap(t[..., None] - (m + g.thigh_rear_phase)),
            _wrap(core.kappa - (m + g.knee_front_phase)),
            _wrap(core.kappa - (m + g.knee_rear_phase)),
        ],
        axis=-1,
    )


def _margins(delta):
    mu = np.abs(delta)
    return mu, np.minimum(mu, math.pi - mu)


def _angle_between(u, v):
    cr = np.linalg.norm(np.cross(u, v), axis=-1)
    return np.arctan2(cr, (u * v).sum(-1))


# ---------------------------------------------------------------------------
# public API


def solve_rods(
    design: Design,
    leg_length_angle,
    ankle_roll,
    ankle_pitch,
    *,
    ankle_torque=(0.0, 1.0),
) -> RodState:
    """Inverse: joint state -> motor angles, every rod's end points, angles and loads, and the residual.

    Args:
        design: a design with a ``[rods]`` section.
        leg_length_angle: (...,) leg-length joint [rad], within ``leg_length`` [lower, upper].
        ankle_roll: (...,) ankle roll joint [rad], within the rods' working range.
        ankle_pitch: (...,) ankle pitch joint [rad], within the rods' working range.
        ankle_torque: (..., 2) (roll, pitch) torque [N·m] the rods deliver to the foot, for the loads
            (default: a unit pitch torque; load shares of the pairs do not depend on it).

    Raises:
        InvalidInput: a value outside its joint range (the message names it and the range), or non-finite.
        UnreachableTarget: an ankle angle inside its joint range but outside the range the rods serve.
    """
    core = _core(design)
    j3, roll, pitch = _arrays(leg_length_angle=leg_length_angle, ankle_roll=ankle_roll, ankle_pitch=ankle_pitch)
    _check_all(design, j3, roll, pitch)
    tau = np.asarray(ankle_torque, dtype=float)
    if tau.shape[-1:] != (2,) or not np.all(np.isfinite(tau)):
        raise InvalidInput(f"ankle_torque: expected finite (..., 2) (roll, pitch) [N·m], got shape {tau.shape}")
    tau = np.broadcast_to(tau, j3.shape + (2,))
    raw = _inverse_raw(core, j3, roll, pitch)
    if np.any(raw.ratio > 1.0 + 1e-12):  # pragma: no cover - excluded by the design validation
        raise UnreachableTarget("the pushrod loop does not close at this pose")
    return _state(core, j3, roll, pitch, raw, tau)


def _state(core: _Core, j3, roll, pitch, raw: _Raw, tau) -> RodState:
    g = core.g
    shape = j3.shape
    c3, s3 = np.cos(j3), np.sin(j3)
    zero = np.zeros(shape)
    L = np.stack([zero, zero, zero - core.l1], -1)
    K1 = L + core.l2 * np.stack([-s3, zero, -c3], -1)
    K2 = K1 - np.array([0.0, 0.0, core.l3])
    A = K2 + core.l2 * np.stack([s3, zero, -c3], -1)
    t_dir = _u(j3 + 0.5 * math.pi)
    k_dir = _u(np.full(shape, core.kappa))

    # pushrods: statics and the shin-frame loop
    Jp, F, T, d, dFr, dFp, dT = core.pushrod_jacobian(roll, pitch, raw.alpha)
    n = d / np.linalg.norm(d, axis=-1, keepdims=True)
    G = np.stack([(n * dFr).sum(-1), (n * dFp).sum(-1)], axis=-1)  # (..., 2 rods, 2 q): d length / d q
    Ginv, _ = _det_inv(G)
    push_force = -np.einsum("...ji,...j->...i", Ginv, tau)  # t = -G^-T tau (tension > 0)
    Jinv, _ = _det_inv(Jp)
    motor_torque = np.einsum("...ji,...j->...i", Jinv, tau)  # tau_m = J^-T tau
    lever_mu = _angle_between(T * np.array([1.0, 0.0, 1.0]), d)  # lever arm: pivot (0, y, 0) to tip
    foot_arm = F - np.array([0.0, 0.0, -core.l2])
    foot_mu = _angle_between(foot_arm, d)
    _, lever_margin = _margins(lever_mu)
    _, foot_margin = _margins(foot_mu)

    # shin frame -> hip_link frame: rotate by Ry(-j3) about y, origin at K2
    def shin_to_hip(p):
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        c, s = c3[..., None], s3[..., None]  # Ry(-j3): x' = c x - s z, z' = s x + c z
        return np.stack([c * x - s * z, y, s * x + c * z], -1) + K2[..., None, :]

    T_h, F_h = shin_to_hip(T), shin_to_hip(F)

    delta = _pair_angles(core, j3, raw.motor)  # (..., 2, 4)
    mu, margin = _margins(delta)
    s_arm = np.sin(delta) * np.array([g.thigh_crank_radius] * 2 + [g.knee_crank_radius] * 2)
    sq = s_arm * s_arm
    share_pairs = np.concatenate(
        [sq[..., 0:2] / sq[..., 0:2].sum(-1, keepdims=True), sq[..., 2:4] / sq[..., 2:4].sum(-1, keepdims=True)], -1
    )
    force_pairs = np.concatenate(
        [
            -s_arm[..., 0:2] * motor_torque[..., :, None] / sq[..., 0:2].sum(-1, keepdims=True),
            -s_arm[..., 2:4] * motor_torque[..., :, None] / sq[..., 2:4].sum(-1, keepdims=True),
        ],
        -1,
    )
    af = np.abs(push_force)
    push_share = af / np.where(af.sum(-1, keepdims=True) > 0, af.sum(-1, keepdims=True), 1.0)

    ends = np.empty(shape + (N_RODS, 2, 3))
    trans = np.empty(shape + (N_RODS,))
    marg = np.empty(shape + (N_RODS,))
    share = np.empty(shape + (N_RODS,))
    force = np.empty(shape + (N_RODS,))
    active = np.empty(shape + (N_RODS,), dtype=bool)
    residual = np.zeros(shape)
    pivots: dict[str, np.ndarray] = {
        "hip_pitch_axis": np.zeros(shape + (3,)),
        "leg_length_axis": L,
        "knee_upper_axis": K1,
        "knee_lower_axis": K2,
        "ankle": A,
    }
    phases = (g.thigh_front_phase, g.thigh_rear_phase, g.knee_front_phase, g.knee_rear_phase)
    radii = (g.thigh_crank_radius, g.thigh_crank_radius, g.knee_crank_radius, g.knee_crank_radius)
    for c, sgn in enumerate(_SIGNS):
        ch = "ab"[c]
        y = np.array([0.0, sgn * g.lateral_offset, 0.0])
        M = L + core.o + y
        Q = K1 + core.o + y
        Kl = K2 + y
        pivots[f"motor_{ch}"], pivots[f"idler_{ch}"], pivots[f"lever_{ch}"] = M, Q, Kl
        pivots[f"ball_{ch}"] = F_h[..., c, :]
        for k in range(4):
            arm = radii[k] * _u(raw.motor[..., c] + phases[k])
            p0, p1 = (M, Q) if k < 2 else (Q, Kl)
            e0, e1 = p0 + arm, p1 + arm
            i = 5 * c + k
            ends[..., i, 0, :], ends[..., i, 1, :] = e0, e1
            nominal = core.l2 if k < 2 else core.knee_rod_len
            residual = np.maximum(residual, np.abs(np.linalg.norm(e1 - e0, axis=-1) - nominal))
            trans[..., i], marg[..., i] = mu[..., c, k], margin[..., c, k]
            share[..., i], force[..., i] = share_pairs[..., c, k], force_pairs[..., c, k]
            active[..., i] = share_pairs[..., c, k] > share_pairs[..., c, k ^ 1] if k % 2 else (
                share_pairs[..., c, k] >= share_pairs[..., c, k ^ 1]
            )
        i = 5 * c + 4
        ends[..., i, 0, :], ends[..., i, 1, :] = T_h[..., c, :], F_h[..., c, :]
        residual = np.maximum(residual, np.abs(np.linalg.norm(F_h[..., c, :] - T_h[..., c, :], axis=-1) - core.rho))
        trans[..., i] = lever_mu[..., c]
        marg[..., i] = np.minimum(lever_margin[..., c], foot_margin[..., c])
        share[..., i], force[..., i], active[..., i] = push_share[..., c], push_force[..., c], True
    # the thigh and knee rods must also stay parallel to their links (the parallelogram condition)
    for c in range(2):
        for k in range(4):
            e = ends[..., 5 * c + k, 1, :] - ends[..., 5 * c + k, 0, :]
            ref = t_dir if k < 2 else k_dir
            nominal = core.l2 if k < 2 else core.knee_rod_len
            residual = np.maximum(residual, np.linalg.norm(e - nominal * ref, axis=-1))
    del dT, A
    return RodState(
        leg_length_angle=j3,
        ankle_roll=roll,
        ankle_pitch=pitch,
        motor_angles=raw.motor,
        lever_angles=raw.alpha,
        endpoints=ends,
        transmission_angle=trans,
        dead_centre_margin=marg,
        foot_transmission_angle=foot_mu,
        load_share=share,
        active=active,
        axial_force=force,
        ankle_torque=np.array(tau),
        motor_torque=motor_torque,
        residual=residual,
        pivots=pivots,
    )


def _check_all(design: Design, j3, roll, pitch) -> None:
    wr = working_range(design)
    jr, jp = design.joints["ankle_roll"], design.joints["ankle_pitch"]
    _check_range("leg_length_angle", j3, *wr["leg_length"])
    _check_range("ankle_roll", roll, *wr["ankle_roll"], joint=(jr.lower, jr.upper))
    _check_range("ankle_pitch", pitch, *wr["ankle_pitch"], joint=(jp.lower, jp.upper))


def inverse_motor_angles(design: Design, leg_length_angle, ankle_roll, ankle_pitch) -> np.ndarray:
    """Only the motor angles (..., 2) [rad] of :func:`solve_rods` (closed form, the fast path)."""
    core = _core(design)
    j3, roll, pitch = _arrays(leg_length_angle=leg_length_angle, ankle_roll=ankle_roll, ankle_pitch=ankle_pitch)
    _check_all(design, j3, roll, pitch)
    return _inverse_raw(core, j3, roll, pitch).motor


def forward_rods(
    design: Design, leg_length_angle, motor_a, motor_b, *, tol: float = 1e-14, max_iter: int = 30
) -> RodForward:
    """Forward: (leg-length joint, motor a, motor b) [rad] -> ankle roll and pitch [rad] (batch Newton).

    The thigh and knee pairs turn 1:1, so the lever angles follow in closed form; the two
    pushrod loops are coupled and are solved together by Newton from the planar (zero-roll)
    solution. Raises UnreachableTarget when motor angles have no ankle pose in the rods'
    working range (naming the first such pose), InvalidInput for a leg length out of range.
    """
    core = _core(design)
    j3, ma, mb = _arrays(leg_length_angle=leg_length_angle, motor_a=motor_a, motor_b=motor_b)
    _check_range("leg_length_angle", j3, *working_range(design)["leg_length"])
    alpha = np.stack([ma, mb], -1) + np.asarray(core.alpha0) + j3[..., None]
    alpha = _wrap(alpha)
    # start: zero roll, the pitch whose lever angles match best (one Newton step on the mean)
    roll = np.zeros(j3.shape)
    pitch = np.full(j3.shape, 0.5 * sum(working_range(design)["ankle_pitch"]))
    T = core.lever_tip(alpha)
    it = 0
    for _ in range(max_iter):
        it += 1
        F, dFr, dFp = core.foot_points(roll, pitch)
        d = F - T
        dist = np.linalg.norm(d, axis=-1)
        e = dist - core.rho  # (..., 2)
        n = d / dist[..., None]
        G = np.stack([(n * dFr).sum(-1), (n * dFp).sum(-1)], axis=-1)
        Ginv, det = _det_inv(G)
        step = -np.einsum("...ij,...j->...i", Ginv, e)
        size = np.abs(step).max(-1, keepdims=True)
        step = step * np.minimum(1.0, 0.3 / np.maximum(size, 1e-300))  # damped far from the solution
        roll, pitch = roll + step[..., 0], pitch + step[..., 1]
        if np.all(np.abs(e) <= tol) and np.all(size <= 1e-12):
            break
    F, _, _ = core.foot_points(roll, pitch)
    res = np.abs(np.linalg.norm(F - T, axis=-1) - core.rho).max(-1)
    # the solution must be the inverse's assembly mode and lie in the working range
    alpha_back, _ = core._lever_angle(roll, pitch)
    wr = working_range(design)
    bad = (
        ~np.isfinite(res)
        | (res > RESIDUAL_TOL_M)
        | (np.abs(_wrap(alpha_back - alpha)).max(-1) > 1e-7)
        | (roll < wr["ankle_roll"][0] - 1e-9)
        | (roll > wr["ankle_roll"][1] + 1e-9)
        | (pitch < wr["ankle_pitch"][0] - 1e-9)
        | (pitch > wr["ankle_pitch"][1] + 1e-9)
    )
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        a_, b_ = float(np.asarray(ma)[idx]), float(np.asarray(mb)[idx])
        where = f" (batch index {idx}, {int(bad.sum())} in all)" if idx else ""
        raise UnreachableTarget(
            f"motor angles ankle_motor_a = {a_:.6g}, ankle_motor_b = {b_:.6g} rad at leg_length = "
            f"{float(j3[idx]):.6g} rad give no ankle pose within the range the rods serve: ankle_roll "
            f"[{wr['ankle_roll'][0]:.4g}, {wr['ankle_roll'][1]:.4g}], ankle_pitch "
            f"[{wr['ankle_pitch'][0]:.4g}, {wr['ankle_pitch'][1]:.4g}] rad{where}",
            index=idx,
            count=int(bad.sum()),
        )
    return RodForward(ankle_roll=roll, ankle_pitch=pitch, residual=res, iterations=it)


def rod_jacobian(design: Design, leg_length_angle, ankle_roll, ankle_pitch) -> RodJacobian:
    """Motor-ankle Jacobian at joint states (...,) [rad], and the torque the motor limits allow [N·m]."""
    core = _core(design)
    j3, roll, pitch = _arrays(leg_length_angle=leg_length_angle, ankle_roll=ankle_roll, ankle_pitch=ankle_pitch)
    _check_all(design, j3, roll, pitch)
    alpha, _ = core._lever_angle(roll, pitch)
    J = core.pushrod_jacobian(roll, pitch, alpha)[0]
    Jinv, _ = _det_inv(J)
    eff = np.array([design.motors[m].effort for m in MOTOR_NAMES])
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


# ---------------------------------------------------------------------------
# validation (called by decart_kin.design.from_dict)

_CORES: dict[str, _Core] = {}


def _core(design: Design) -> _Core:
    key = design.digest()
    core = _CORES.get(key)
    if core is None:
        core = _Core(design)
        if len(_CORES) > 64:
            _CORES.clear()
        _CORES[key] = core
    return core


def check_rods(design: Design, n_knee: int = 61, n_pitch: int = 41, n_roll: int = 13) -> list[str]:
    """Every problem of the rod geometry over the knee range and the ankle range the rods serve.

    Checks, on a grid (knee x pitch x roll, ends included): the pushrod loops close; each
    pushrod keeps a transmission margin of at least ``PUSHROD_MIN_MARGIN_RAD`` at both ends; the
    front and rear sets are never both within ``DEAD_CENTRE_LIMIT_RAD`` of a dead centre. Each
    message names the loop and the pose (leg_length, ankle_roll, ankle_pitch).
    """
    problems: list[str] = []
    wr = working_range(design)
    if wr["ankle_roll"][0] > wr["ankle_roll"][1] or wr["ankle_pitch"][0] >= wr["ankle_pitch"][1]:
        return [
            f"rods.ankle_pitch_lower: the ranges the rods serve (pitch [{design.rods.ankle_pitch_lower:g}, "
            f"{design.rods.ankle_pitch_upper:g}], roll +/-{design.rods.ankle_roll_limit:g} rad) "
            "miss the ankle joint ranges"
        ]
    core = _Core(design)
    g = core.g
    # the pushrod loop lies in the shin: it does not depend on the knee
    roll, pitch = np.meshgrid(np.linspace(*wr["ankle_roll"], n_roll), np.linspace(*wr["ankle_pitch"], n_pitch))
    alpha, ratio = core._lever_angle(roll, pitch)
    for c, ch in enumerate("ab"):
        bad = ratio[..., c] > 1.0
        if bad.any():
            i = np.unravel_index(np.argmax(ratio[..., c]), bad.shape)
            problems.append(
                f"rods.pushrod_length_over_shin: pushrod loop {ch} does not close at ankle_roll = {roll[i]:.4f}, "
                f"ankle_pitch = {pitch[i]:.4f} rad (at every leg_length: the loop lies in the shin); "
                f"pushrod {core.rho:.4f} m, {int(bad.sum())} of {bad.size} grid poses open"
            )
    if problems:
        return problems
    zero = np.zeros(roll.shape)
    tau = np.broadcast_to([0.0, 1.0], roll.shape + (2,))
    st = _state(core, zero, roll, pitch, _inverse_raw(core, zero, roll, pitch), tau)
    for c, ch in enumerate("ab"):
        m = st.dead_centre_margin[..., 5 * c + 4]
        if (m < PUSHROD_MIN_MARGIN_RAD).any():
            i = np.unravel_index(np.argmin(m), m.shape)
            problems.append(
                f"rods.lever_radius: pushrod loop {ch} comes within {math.degrees(m[i]):.2f} deg of a dead centre "
                f"at ankle_roll = {roll[i]:.4f}, ankle_pitch = {pitch[i]:.4f} rad (any leg_length); it must keep "
                f"{math.degrees(PUSHROD_MIN_MARGIN_RAD):g} deg (move rods.foot_x/foot_z, rods.lever_radius or narrow "
                "rods.ankle_pitch_lower/upper, rods.ankle_roll_limit)"
            )
    # front and rear sets never both near a dead centre, over knee x ankle
    j3 = np.linspace(*wr["leg_length"], n_knee)
    motor = _wrap(alpha - np.asarray(core.alpha0))  # at the stretched knee; the knee subtracts j3
    motor = motor[None] - j3[:, None, None, None]
    delta = _pair_angles(core, np.broadcast_to(j3[:, None, None], motor.shape[:-1]), motor)
    _, margin = _margins(delta)  # (knee, pitch, roll, channel, 4)
    push = st.dead_centre_margin[..., [4, 9]]  # (pitch, roll, channel) -- front set
    front = np.minimum(margin[..., [0, 2]].min(-1).min(-1), push.min(-1)[None])
    rear = margin[..., [1, 3]].min(-1).min(-1)
    both = (front < DEAD_CENTRE_LIMIT_RAD) & (rear < DEAD_CENTRE_LIMIT_RAD)
    if both.any():
        k, i, j = np.unravel_index(np.argmin(np.maximum(front, rear)), both.shape)
        problems.append(
            f"rods.knee_front_phase: front and rear rods are both within "
            f"{math.degrees(DEAD_CENTRE_LIMIT_RAD):g} deg of a dead centre at leg_length = {j3[k]:.4f}, "
            f"ankle_roll = {roll[i, j]:.4f}, ankle_pitch = {pitch[i, j]:.4f} rad "
            f"(front {math.degrees(front[k, i, j]):.2f}, rear {math.degrees(rear[k, i, j]):.2f} deg; "
            f"{int(both.sum())} grid poses); change the thigh/knee phases"
        )
    del g
    return problems
