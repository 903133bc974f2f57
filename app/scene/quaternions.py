"""Unit quaternions (viser's wxyz order) of the pose path, in plain floats: one joint turn, one matrix.

A pose update orients a dozen scene nodes; viser's ``SO3`` (batched jax-like numpy) costs
~30-50 us per call for one rotation, these a few.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

Quat = tuple[float, float, float, float]


def turned_wxyz(origin: Quat, axis: tuple[float, float, float], angle: float) -> Quat:
    """``origin ⊗ exp(axis · angle)`` (wxyz) for a unit ``axis``: one joint frame, in plain floats.

    The same rotation as ``vtf.SO3(origin) @ vtf.SO3.exp(axis * angle)``, at a tenth of its
    cost for one joint (a pose update turns every moving joint of both legs).
    """
    h = 0.5 * angle
    c, s = math.cos(h), math.sin(h)
    bx, by, bz = s * axis[0], s * axis[1], s * axis[2]
    aw, ax, ay, az = origin
    return (
        aw * c - ax * bx - ay * by - az * bz,
        aw * bx + ax * c + ay * bz - az * by,
        aw * by - ax * bz + ay * c + az * bx,
        aw * bz + ax * by - ay * bx + az * c,
    )


def wxyz_from_matrix(R: np.ndarray) -> Quat:
    """The unit quaternion (wxyz) of a rotation matrix ``R`` (3, 3) (Pinocchio's Eigen conversion).

    ``R`` must be a rotation (orthonormal, det +1); the quaternion's sign is Eigen's.
    """
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    return (float(w), float(x), float(y), float(z))


__all__ = ["Quat", "turned_wxyz", "wxyz_from_matrix"]
