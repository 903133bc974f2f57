"""Rotation matrices of the leg's convention (batch-first numpy): elementary turns, roll-pitch-yaw and back.

Foot orientation is (roll, pitch, yaw) [rad] with ``R = Rz(yaw) Rx(roll) Ry(pitch)``
(:mod:`decart_kin.conventions`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def _turn(a: ArrayLike, i: int, j: int, k: int) -> np.ndarray:
    """(..., 3, 3) turns by ``a`` (...,) [rad] about axis ``k``, (i, j, k) a cyclic order of (x, y, z)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))  # filled in place: a tenth of nested np.stack's cost for one angle
    R[..., k, k] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rot_x(a: ArrayLike) -> np.ndarray:
    """(..., 3, 3) turns by ``a`` (...,) [rad] about +x."""
    return _turn(a, 1, 2, 0)


def rot_y(a: ArrayLike) -> np.ndarray:
    """(..., 3, 3) turns by ``a`` (...,) [rad] about +y."""
    return _turn(a, 2, 0, 1)


def rot_z(a: ArrayLike) -> np.ndarray:
    """(..., 3, 3) turns by ``a`` (...,) [rad] about +z."""
    return _turn(a, 0, 1, 2)


def rz_rx_ry_columns(yaw: ArrayLike, roll: ArrayLike, pitch: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Columns (x, y, z), each (..., 3), of Rz(yaw) Rx(roll) Ry(pitch), written out (no matrix products)."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    shape = np.broadcast_shapes(np.shape(cr), np.shape(cp), np.shape(cy)) + (3,)

    # Rx(r) Ry(p): col0 = (cp, sr sp, -cr sp), col1 = (0, cr, sr), col2 = (sp, -sr cp, cr cp); then Rz(yaw).
    def rz(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
        out = np.empty(shape)
        out[..., 0], out[..., 1], out[..., 2] = cy * a - sy * b, sy * a + cy * b, c
        return out

    return rz(cp, sr * sp, -cr * sp), rz(0.0 * cr, cr, sr), rz(sp, -sr * cp, cr * cp)


def rotation_rpy(rpy_rad: ArrayLike) -> np.ndarray:
    """(..., 3, 3) rotation of (roll, pitch, yaw) [rad]: Rz(yaw) Rx(roll) Ry(pitch)."""
    rpy = np.asarray(rpy_rad, dtype=float)
    x, y, z = rz_rx_ry_columns(rpy[..., 2], rpy[..., 0], rpy[..., 1])
    R = np.empty(x.shape + (3,))
    R[..., 0], R[..., 1], R[..., 2] = x, y, z
    return R


def rpy_from_rotation(R: ArrayLike) -> np.ndarray:
    """(..., 3) (roll, pitch, yaw) [rad] of rotation(s) R = Rz(yaw) Rx(roll) Ry(pitch)."""
    R = np.asarray(R, dtype=float)
    roll = np.arcsin(np.clip(R[..., 2, 1], -1.0, 1.0))
    yaw = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    pitch = np.arctan2(-R[..., 2, 0], R[..., 2, 2])
    return np.stack([roll, pitch, yaw], axis=-1)


def rodrigues(axis: np.ndarray, c: np.ndarray | float, s: np.ndarray | float) -> np.ndarray:
    """(..., 3, 3) rotation by the angle with cosine c and sine s about unit ``axis`` (..., 3)."""
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    C = 1.0 - c
    R = np.empty(np.broadcast_shapes(np.shape(x), np.shape(c), np.shape(s)) + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = c + x * x * C, x * y * C - z * s, x * z * C + y * s
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = y * x * C + z * s, c + y * y * C, y * z * C - x * s
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = z * x * C - y * s, z * y * C + x * s, c + z * z * C
    return R


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(..., 3) cross products u x v of broadcast (..., 3) vectors (np.cross's arithmetic at a fifth of its cost)."""
    ux, uy, uz, vx, vy, vz = u[..., 0], u[..., 1], u[..., 2], v[..., 0], v[..., 1], v[..., 2]
    out = np.empty(np.broadcast_shapes(u.shape, v.shape))
    out[..., 0], out[..., 1], out[..., 2] = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    return out


def mat_vec(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(..., 3) products of (..., 3, 3) matrices and (..., 3) vectors."""
    return np.einsum("...ij,...j->...i", R, v)
