"""DecARt-S's closed-form IK for one target, in plain floats: the batch method of :mod:`decart_kin.serial._kinematics`.

The explorer poses DecARt-S beside DecARt at every pose update, one target at a time; there
the batch code's ~80 numpy calls on 3-vectors cost ~0.3 ms, most of it call overhead. This
is the same method step by step (see the module docstring of
:mod:`decart_kin.serial._kinematics`) on tuples, ~10x cheaper. ``tests/test_serial_ik_one.py``
holds it to the batch code on 20,000 random targets (angles to 1e-12 rad, the same
reachability and reasons) and both to the forward kinematics.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from ..vec3 import Vec, cross, dot

Mat = tuple[Vec, Vec, Vec]  #: rows


class Geometry(Protocol):
    """What the solver reads of :class:`~decart_kin.serial.SerialGeometry`."""

    @property
    def upper_m(self) -> np.ndarray:
        """(3,) knee axis point in the thigh frame [m]."""
        ...

    @property
    def lower_m(self) -> np.ndarray:
        """(3,) ankle in the shin frame [m]."""
        ...

    @property
    def sole_m(self) -> np.ndarray:
        """(3,) sole point in the foot frame [m]."""
        ...

    @property
    def lower_limits(self) -> np.ndarray:
        """(6,) lower joint limits [rad]."""
        ...

    @property
    def upper_limits(self) -> np.ndarray:
        """(6,) upper joint limits [rad]."""
        ...

    @property
    def knee_terms(self) -> tuple[float, float, float]:
        """(K, rho, phi) of the knee's law of cosines."""
        ...


def _vec(a: np.ndarray) -> Vec:
    return (float(a[0]), float(a[1]), float(a[2]))




def _unit(v: Vec) -> Vec:
    n = math.sqrt(dot(v, v))
    n = n if n > 1e-15 else 1.0
    return (v[0] / n, v[1] / n, v[2] / n)


def _mv(M: Mat, v: Vec) -> Vec:
    return (dot(M[0], v), dot(M[1], v), dot(M[2], v))


def _t(M: Mat) -> Mat:
    return ((M[0][0], M[1][0], M[2][0]), (M[0][1], M[1][1], M[2][1]), (M[0][2], M[1][2], M[2][2]))


def _mm(A: Mat, B: Mat) -> Mat:
    Bt = _t(B)
    return ((dot(A[0], Bt[0]), dot(A[0], Bt[1]), dot(A[0], Bt[2])),
            (dot(A[1], Bt[0]), dot(A[1], Bt[1]), dot(A[1], Bt[2])),
            (dot(A[2], Bt[0]), dot(A[2], Bt[1]), dot(A[2], Bt[2])))


def _columns(c0: Vec, c1: Vec, c2: Vec) -> Mat:
    return ((c0[0], c1[0], c2[0]), (c0[1], c1[1], c2[1]), (c0[2], c1[2], c2[2]))


def _rot_y(a: float) -> Mat:
    c, s = math.cos(a), math.sin(a)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


def _rodrigues(axis: Vec, c: float, s: float) -> Mat:
    x, y, z = axis
    C = 1.0 - c
    return ((c + x * x * C, x * y * C - z * s, x * z * C + y * s),
            (y * x * C + z * s, c + y * y * C, y * z * C - x * s),
            (z * x * C - y * s, z * y * C + x * s, c + z * z * C))


def _rpy(roll: float, pitch: float, yaw: float) -> Mat:
    """Rz(yaw) Rx(roll) Ry(pitch), as :func:`decart_kin.rotations.rotation_rpy`."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), \
        math.sin(yaw)

    def rz(a: float, b: float, c: float) -> Vec:
        return (cy * a - sy * b, sy * a + cy * b, c)

    return _columns(rz(cp, sr * sp, -cr * sp), rz(0.0 * cr, cr, sr), rz(sp, -sr * cp, cr * cp))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def solve_one(
    g: Geometry, p: np.ndarray, rpy: np.ndarray, reach_tol: float, limit_tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One target ``p`` (3,) [m], ``rpy`` (3,) [rad]: (q (6,) unclipped, ok (), ankle distance () [m], why ()).

    The results of ``serial_kinematics._solve`` for a batch of one (``why``: 0 ok, 1 distance out of the
    knee's reach, 2 an orientation the ankle cannot give).
    """
    R = _rpy(float(rpy[0]), float(rpy[1]), float(rpy[2]))
    sole = _mv(R, _vec(g.sole_m))
    ankle = (float(p[0]) - sole[0], float(p[1]) - sole[1], float(p[2]) - sole[2])
    d = math.sqrt(dot(ankle, ankle))
    K, rho, phi = g.knee_terms
    c = (d * d - K) / (2.0 * rho)
    reach = -1.0 - reach_tol <= c <= 1.0 + reach_tol and d > 1e-9
    acos = math.acos(min(max(c, -1.0), 1.0))
    lo_k, hi_k = float(g.lower_limits[3]), float(g.upper_limits[3])
    k1, k2 = _wrap(phi + acos), _wrap(phi - acos)
    knee = k1 if lo_k - limit_tol <= k1 <= hi_k + limit_tol else k2  # the knee bent forward
    reach = reach and lo_k - limit_tol <= knee <= hi_k + limit_tol
    Ryk = _rot_y(knee)
    lower = _mv(Ryk, _vec(g.lower_m))
    upper = _vec(g.upper_m)
    w_hat = _unit((upper[0] + lower[0], upper[1] + lower[1], upper[2] + lower[2]))
    a_hat = _unit(ankle)
    ey, ex = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)
    Bw = _columns(w_hat, ey, cross(w_hat, ey))
    helper = ey if abs(a_hat[1]) < 0.9 else ex
    h = dot(helper, a_hat)
    pa = _unit((helper[0] - h * a_hat[0], helper[1] - h * a_hat[1], helper[2] - h * a_hat[2]))
    Ba = _columns(a_hat, pa, cross(a_hat, pa))
    F0 = _mm(Ba, _t(Bw))
    x = _mv(_mm(F0, Ryk), ex)
    ty = (R[0][1], R[1][1], R[2][1])
    ax, at = dot(a_hat, x), dot(a_hat, ty)
    A = dot(x, ty) - ax * at
    B = dot(cross(a_hat, x), ty)
    Cc = -ax * at
    r = math.hypot(A, B)
    small = r < 1e-13
    cd = 1.0 if small else Cc / r
    orient = abs(Cc) < 1e-12 if small else -1.0 - reach_tol <= cd <= 1.0 + reach_tol
    cd = min(max(cd, -1.0), 1.0)
    sd = math.sqrt(1.0 - cd * cd)
    cf, sf = (1.0, 0.0) if small else (A / r, B / r)
    def frame(sign: float) -> tuple[Mat, float]:  # gamma = atan2(B, A) -+ acos(cd), and its score
        cg, sg = cf * cd + sign * sf * sd, sf * cd - sign * cf * sd
        F = _mm(_rodrigues(a_hat, cg, sg), F0)
        return F, F[0][1] * ty[0] + F[1][1] * ty[1] + F[2][1] * ty[2]

    (F1, score1), (F2, score2) = frame(1.0), frame(-1.0)
    F = F2 if score2 > score1 else F1  # the second root only where it scores strictly higher
    Y = (F[0][1], F[1][1], F[2][1])
    j1 = math.asin(min(max(Y[2], -1.0), 1.0))
    j0 = math.atan2(-Y[0], Y[1])
    c0, s0, c1, s1 = math.cos(j0), math.sin(j0), math.cos(j1), math.sin(j1)
    H = ((c0, -s0 * c1, s0 * s1), (s0, c0 * c1, -c0 * s1), (0.0, s1, c1))  # Rz(j0) Rx(j1)
    P = _mm(_t(H), F)  # = Ry(leg_pitch)
    j2 = math.atan2(P[0][2], P[0][0])
    M = _mm(_t(_mm(F, Ryk)), R)  # = Rx(ankle_roll) Ry(ankle_pitch)
    j4 = math.atan2(M[2][1], M[1][1])
    j5 = math.atan2(M[0][2], M[0][0])
    q = np.array([j0, j1, j2, knee, j4, j5])
    why = 1 if not reach else (2 if not orient else 0)
    return q, np.array(reach and orient), np.array(d), np.array(why)


__all__ = ["solve_one"]
