"""The core geometry of one linkage: the closed-form pushrod loop, lever angles and pair angles (plain numpy).

Functions here take broadcast arrays and do no range checks (see :mod:`decart_kin.rods._inputs`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from ..rotations import cross
from ._dimensions import RodGeometry

#: Channel signs: channel a at y > 0, channel b at y < 0.
SIGNS: Final = (1.0, -1.0)


def unit_dir(a: np.ndarray) -> np.ndarray:
    """(..., 3) direction at angle a about +y: Ry(a) x = (cos a, 0, -sin a)."""
    a = np.asarray(a, dtype=float)
    out = np.zeros(a.shape + (3,))
    out[..., 0], out[..., 2] = np.cos(a), -np.sin(a)
    return out


def wrap_angle(a: Any) -> np.ndarray:
    """Angles wrapped into (-pi, pi] [rad]."""
    return np.arctan2(np.sin(a), np.cos(a))


def det_inv(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse (..., 2, 2) and determinant (...,) of a batch of 2x2 matrices (no division by zero)."""
    a, b, c, d = M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1]
    det = a * d - b * c
    det_s = np.where(np.abs(det) > 1e-300, det, 1e-300)
    inv = np.empty(np.shape(det) + (2, 2))
    inv[..., 0, 0], inv[..., 0, 1], inv[..., 1, 0], inv[..., 1, 1] = d, -b, -c, a
    inv /= det_s[..., None, None]
    return inv, det


def margins(delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(|delta|, distance of |delta| from 0 or pi) [rad]: transmission angle and dead-centre margin."""
    mu = np.abs(delta)
    return mu, np.minimum(mu, math.pi - mu)


def angle_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angle [rad] between vectors (..., 3), in [0, pi]."""
    c = cross(u, v)
    return np.arctan2(np.sqrt((c * c).sum(-1)), (u * v).sum(-1))


class LinkageCore:
    """Fixed numbers of one linkage (rod geometry and segment lengths l1, l2, l3 [m])."""

    def __init__(self, g: RodGeometry, l1: float, l2: float, l3: float):
        """Precompute the constant vectors and the reference lever angles of a linkage."""
        self.g = g
        self.l1, self.l2, self.l3 = l1, l2, l3
        self.rho = l2 + g.pushrod_length_over_shin
        self.o = np.array([g.motor_x, 0.0, g.motor_height])  # motor (and idler) offset from the leg-length (knee) axis
        k = np.array([-g.motor_x, 0.0, -(l3 + g.motor_height)])  # idler to lower knee axis, knee-link frame
        self.knee_rod_len = float(np.linalg.norm(k))
        self.kappa = math.atan2(-k[2], k[0])  # direction angle of the knee rods
        alpha0 = self.lever_angle(np.zeros(()), np.zeros(()))[0]
        self.alpha0: tuple[float, float] = (float(alpha0[0]), float(alpha0[1]))

    # -- pushrod loop, in the shin frame (origin on the lower knee axis, z up the shin) --
    def foot_points(self, roll: np.ndarray, pitch: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(..., 2, 3) ball joints a, b in the shin frame, and their derivatives d/droll, d/dpitch."""
        g = self.g
        cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
        shape = np.broadcast_shapes(np.shape(cr), np.shape(cp)) + (2, 3)
        out, d_r, d_p = np.empty(shape), np.empty(shape), np.empty(shape)
        for i, s in enumerate(SIGNS):
            fx, fy, fz = g.foot_x, s * g.foot_lateral_offset, g.foot_z
            # Ry(p) f = (fx cp + fz sp, fy, -fx sp + fz cp); then Rx(r)
            px, pz = fx * cp + fz * sp, -fx * sp + fz * cp
            qx, qz = -fx * sp + fz * cp, -fx * cp - fz * sp  # d/dp of px, pz
            out[..., i, 0], out[..., i, 1], out[..., i, 2] = px, fy * cr - pz * sr, fy * sr + pz * cr - self.l2
            d_r[..., i, 0], d_r[..., i, 1], d_r[..., i, 2] = 0.0, -fy * sr - pz * cr, fy * cr - pz * sr
            d_p[..., i, 0], d_p[..., i, 1], d_p[..., i, 2] = qx, -qz * sr, qz * cr
        return out, d_r, d_p

    def lever_tip(self, alpha: np.ndarray) -> np.ndarray:
        """(..., 2, 3) lever tips in the shin frame for lever angles alpha (..., 2)."""
        y = np.array([s * self.g.lateral_offset for s in SIGNS])
        r = self.g.lever_radius
        return np.stack([r * np.cos(alpha), y + 0.0 * alpha, -r * np.sin(alpha)], axis=-1)

    def lever_angle(self, roll: np.ndarray, pitch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closed-form lever angles (..., 2) for the ankle pose, and the closure ratio |c|/R (..., 2) (> 1: open)."""
        F, _, _ = self.foot_points(roll, pitch)
        y = np.array([s * self.g.lateral_offset for s in SIGNS])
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

    def pushrod_jacobian(self, roll: np.ndarray, pitch: np.ndarray, alpha: np.ndarray) -> tuple[np.ndarray, ...]:
        """D alpha / d(roll, pitch): (..., 2, 2), and the closure terms for statics (F, T, d, dFr, dFp, dT)."""
        F, dFr, dFp = self.foot_points(roll, pitch)
        T = self.lever_tip(alpha)
        d = F - T
        r = self.g.lever_radius
        dT = np.stack([-r * np.sin(alpha), 0.0 * alpha, -r * np.cos(alpha)], axis=-1)
        den = (d * dT).sum(-1)
        J = np.stack([(d * dFr).sum(-1) / den, (d * dFp).sum(-1) / den], axis=-1)
        return J, F, T, d, dFr, dFp, dT


@dataclass(frozen=True)
class LeverSolution:
    """The inverse solution of the pushrod loops at a batch of poses.

    Attributes:
        alpha: (..., 2) lever angles [rad].
        ratio: (..., 2) closure ratio (> 1: the loop is open).
        motor: (..., 2) motor angles [rad].
    """

    alpha: np.ndarray
    ratio: np.ndarray
    motor: np.ndarray


def inverse_lever(core: LinkageCore, j3: np.ndarray, roll: np.ndarray, pitch: np.ndarray) -> LeverSolution:
    """Closed-form lever and motor angles at joint states (...,) [rad]."""
    alpha, ratio = core.lever_angle(roll, pitch)
    motor = wrap_angle(alpha - np.asarray(core.alpha0) - j3[..., None])
    return LeverSolution(alpha, ratio, motor)


def pair_angles(core: LinkageCore, j3: np.ndarray, motor: np.ndarray) -> np.ndarray:
    """Per channel and pair rod: (..., 2, 4) signed angle from crank arm to rod direction [rad].

    Pair order thigh_front, thigh_rear, knee_front, knee_rear.
    """
    g = core.g
    t = j3 + 0.5 * math.pi  # thigh direction angle
    m = motor
    return np.stack(
        [
            wrap_angle(t[..., None] - (m + g.thigh_front_phase)),
            wrap_angle(t[..., None] - (m + g.thigh_rear_phase)),
            wrap_angle(core.kappa - (m + g.knee_front_phase)),
            wrap_angle(core.kappa - (m + g.knee_rear_phase)),
        ],
        axis=-1,
    )
