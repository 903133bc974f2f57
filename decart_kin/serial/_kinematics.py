"""Closed-form inverse and forward kinematics of DecARt-S, the serial twin (batch-first numpy).

Same conventions as :mod:`decart_kin.kinematics`: the sole target ``position_m``
(..., 3) [m] in ``hip_mount`` (origin on the hip-pitch axis), its orientation
``rpy_rad`` (..., 3) = (roll, pitch, yaw) [rad] with ``R = Rz(yaw) Rx(roll)
Ry(pitch)``; joint arrays (..., 6) in
:data:`~decart_kin.conventions.SERIAL_ACTUATED_JOINTS` order [rad].

**Where the numbers come from.** The segment lengths, the knee's sign and every
joint range are read from the serial URDF itself
(:func:`decart_kin.models.serial_urdf`), not re-derived from the design,
so the IK is the model's whatever ``to_serial`` does. :func:`serial_geometry`
reads them: ``upper`` = the ``knee`` joint's origin in the merged ``thigh``
(``hip_link`` + ``thigh``, on the leg-pitch axis: l1 + l2 = 0.35 m in the default
design), ``lower`` = the ``ankle_roll`` joint's origin in the merged ``shin``
(``knee_link`` + ``shin``: l3 + l2 = 0.37 m), ``sole`` = the ``sole`` frame in
the foot (0.05 m below the ankle). The knee axis is the URDF's (+y): a positive
``knee`` swings the shin's lower end backward (-x), the knee ahead of the
hip-ankle line, as in DecARt; the knee range is the URDF's ``[0, q_max]``, so the
root with the knee bent forward is the one inside it. The closed form needs the
structure ``to_serial`` produces: a spherical hip (yaw, roll, pitch axes meeting at
the origin), knee and ankle offsets in the leg's sagittal (x-z) plane, identity
joint rotations; :func:`serial_geometry` checks these and raises
:class:`~decart_kin.errors.DecartError` naming what differs.

**Method** (exact; FK confirms to ~1e-15 m). The ankle target is the sole
target minus the rotated sole offset; its distance d from the hip fixes the knee
(law of cosines, ``d² = K + 2ρ cos(knee - φ)``). The thigh frame must then carry
the hip-to-ankle vector of the bent leg onto the target, which fixes it up to a
turn γ about the hip-ankle line; γ is chosen (``A cos γ + B sin γ = C``, two
roots) so that the ankle's roll axis (the shin's x axis) is perpendicular to the
foot's pitch axis, as a roll-then-pitch ankle requires; of the two roots the one
with |ankle_roll| < 90° is taken. Hip yaw, roll, pitch and the two ankle angles
then follow by atan2.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._ik_targets import as_batch, distance_error, first_unreachable, joint_range_error, orientation_error, targets
from ..conventions import SERIAL_ACTUATED_JOINTS
from ..design import Design
from ..errors import DecartError, InvalidInput, UnreachableTarget
from ..kinematics import FKResult, IKResult, OnUnreachable
from ..models import serial_urdf
from ..rotations import cross, mat_vec, rodrigues, rot_x, rot_y, rot_z, rotation_rpy, rpy_from_rotation
from ._ik_scalar import solve_one

_LIMIT_TOL = 1e-12  #: [rad] slack on joint limits for rounding
_REACH_TOL = 1e-12  #: slack on the cosine arguments (stretched knee, exact targets)


@dataclass(frozen=True)
class SerialGeometry:
    """DecARt-S's kinematic constants, read from its URDF.

    Attributes:
        upper_m: (3,) knee axis point in the thigh frame (hip-pitch axis origin) [m].
        lower_m: (3,) ankle (roll/pitch axes) in the shin frame at the knee axis [m].
        sole_m: (3,) sole point in the foot frame [m].
        lower_limits, upper_limits: (6,) joint ranges [rad], SERIAL_ACTUATED_JOINTS order.
        joints: the joint names, in that order.
    """

    upper_m: np.ndarray
    lower_m: np.ndarray
    sole_m: np.ndarray
    lower_limits: np.ndarray
    upper_limits: np.ndarray
    joints: tuple[str, ...]

    @property
    def knee_terms(self) -> tuple[float, float, float]:
        """(K, ρ, φ) of ``d(knee)² = K + 2ρ cos(knee - φ)`` [m², m², rad]: hip-to-ankle distance vs knee angle."""
        u, v = self.upper_m, self.lower_m
        A = float(u[0] * v[0] + u[2] * v[2])
        B = float(u[0] * v[2] - u[2] * v[0])
        K = float(u @ u + v @ v)
        return K, math.hypot(A, B), math.atan2(B, A)

    @property
    def ankle_reach_m(self) -> tuple[float, float]:
        """(shortest, longest) hip-pitch-axis-to-ankle distance [m] over the knee range."""
        K, rho, phi = self.knee_terms
        lo, hi = float(self.lower_limits[3]), float(self.upper_limits[3])

        def r(q: float) -> float:
            return math.sqrt(max(0.0, K + 2 * rho * math.cos(q - phi)))

        far = min(max(phi, lo), hi)  # the knee angle closest to the stretched one in the range
        return min(r(lo), r(hi)), r(far)


def _is_identity(R: np.ndarray) -> bool:
    return bool(np.allclose(R, np.eye(3), atol=1e-12))


@functools.lru_cache(maxsize=32)
def serial_geometry(design: Design) -> SerialGeometry:
    """The constants of ``design``'s DecARt-S, read from its URDF (:func:`decart_kin.models.serial_urdf`, cached).

    Raises:
        DecartError: the serial URDF does not have the structure the closed form needs (named).
    """
    jm = serial_urdf(design).joint_map
    problems: list[str] = []
    axes = {"hip_yaw": (0, 0, 1), "hip_roll": (1, 0, 0), "leg_pitch": (0, 1, 0), "knee": (0, 1, 0),
            "ankle_roll": (1, 0, 0), "ankle_pitch": (0, 1, 0)}
    chain = {"hip_yaw": "hip_mount", "hip_roll": "hip_yaw_link", "leg_pitch": "hip_roll_link", "knee": "thigh",
             "ankle_roll": "shin", "ankle_pitch": "ankle_link"}
    for name in SERIAL_ACTUATED_JOINTS:
        j = jm.get(name)
        if j is None:
            problems.append(f"joint {name} is missing")
            continue
        T = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
        axis = np.asarray(j.axis if j.axis is not None else (1, 0, 0), float)
        if not np.allclose(axis / np.linalg.norm(axis), axes[name], atol=1e-12):
            problems.append(f"joint {name}: axis {axis.tolist()}, the closed form needs {list(axes[name])}")
        if not _is_identity(T[:3, :3]):
            problems.append(f"joint {name}: its origin is rotated; the closed form needs rpy = 0")
        if j.parent != chain[name]:
            problems.append(f"joint {name}: parent {j.parent}, expected {chain[name]}")
        if name in ("hip_yaw", "hip_roll", "leg_pitch", "ankle_pitch") and not np.allclose(T[:3, 3], 0, atol=1e-12):
            problems.append(f"joint {name}: origin {T[:3, 3].tolist()} m, the closed form needs it at 0 "
                            "(a spherical hip, ankle axes that meet)")
        if name in ("knee", "ankle_roll") and abs(T[1, 3]) > 1e-12:
            problems.append(f"joint {name}: origin y = {T[1, 3]} m, the closed form needs the sagittal plane (y = 0)")
        if j.limit is None or j.limit.lower is None or j.limit.upper is None:
            problems.append(f"joint {name}: no position limits")
    sole = jm.get("sole_joint")
    if sole is None or sole.parent != "foot":
        problems.append("the sole frame (fixed joint sole_joint on foot) is missing")
    if problems:
        raise DecartError("DecARt-S closed-form IK: the serial URDF differs from the expected structure:\n"
                          + "\n".join(f"  - {p}" for p in problems))
    return SerialGeometry(
        upper_m=np.asarray(jm["knee"].origin, float)[:3, 3].copy(),
        lower_m=np.asarray(jm["ankle_roll"].origin, float)[:3, 3].copy(),
        sole_m=np.asarray(sole.origin, float)[:3, 3].copy(),
        lower_limits=np.array([float(jm[n].limit.lower) for n in SERIAL_ACTUATED_JOINTS]),
        upper_limits=np.array([float(jm[n].limit.upper) for n in SERIAL_ACTUATED_JOINTS]),
        joints=tuple(SERIAL_ACTUATED_JOINTS),
    )


# ---------------------------------------------------------------------------
# forward kinematics


def serial_fk(design: Design, q) -> FKResult:
    """Sole and ankle pose of DecARt-S joint vectors ``q`` (..., 6) [rad] (analytic, from the serial URDF)."""
    g = serial_geometry(design)
    q = as_batch("q", q, 6)
    thigh = rot_z(q[..., 0]) @ rot_x(q[..., 1]) @ rot_y(q[..., 2])
    shin = thigh @ rot_y(q[..., 3])
    ankle = mat_vec(thigh, np.broadcast_to(g.upper_m, q.shape[:-1] + (3,))) + mat_vec(
        shin, np.broadcast_to(g.lower_m, q.shape[:-1] + (3,))
    )
    R = shin @ rot_x(q[..., 4]) @ rot_y(q[..., 5])
    sole = ankle + mat_vec(R, np.broadcast_to(g.sole_m, q.shape[:-1] + (3,)))
    return FKResult(position_m=sole, rotation=R, rpy_rad=rpy_from_rotation(R), ankle_m=ankle)


# ---------------------------------------------------------------------------
# inverse kinematics


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-15, n, 1.0)


def _solve(g: SerialGeometry, p: np.ndarray, rpy: np.ndarray):
    """Exact IK on a batch: (q (..., 6) unclipped, reach_ok (...,), ankle distance (...,) [m], why (...,) int).

    ``why``: 0 ok, 1 distance out of the reach of the knee's range, 2 the ankle cannot give the orientation.
    """
    R = rotation_rpy(rpy)
    ankle = p - mat_vec(R, np.broadcast_to(g.sole_m, p.shape))
    d = np.linalg.norm(ankle, axis=-1)
    K, rho, phi = g.knee_terms
    c = (d * d - K) / (2.0 * rho)
    reach = (c <= 1.0 + _REACH_TOL) & (c >= -1.0 - _REACH_TOL) & (d > 1e-9)
    acos = np.arccos(np.clip(c, -1.0, 1.0))
    lo_k, hi_k = g.lower_limits[3], g.upper_limits[3]
    k1 = np.remainder(phi + acos + math.pi, 2 * math.pi) - math.pi
    k2 = np.remainder(phi - acos + math.pi, 2 * math.pi) - math.pi
    in1 = (k1 >= lo_k - _LIMIT_TOL) & (k1 <= hi_k + _LIMIT_TOL)
    knee = np.where(in1, k1, k2)  # the root inside the knee range (the knee bent forward)
    reach &= (knee >= lo_k - _LIMIT_TOL) & (knee <= hi_k + _LIMIT_TOL)  # else the knee range cannot give d
    shape = p.shape[:-1]
    # the bent leg's hip-to-ankle vector w, in the thigh frame (sagittal plane, y = 0)
    Ryk = rot_y(knee)
    w = np.broadcast_to(g.upper_m, shape + (3,)) + mat_vec(Ryk, np.broadcast_to(g.lower_m, shape + (3,)))
    w_hat = _unit(w)
    a_hat = _unit(ankle)
    ey = np.broadcast_to(np.array([0.0, 1.0, 0.0]), shape + (3,))
    ex = np.broadcast_to(np.array([1.0, 0.0, 0.0]), shape + (3,))
    Bw = np.stack([w_hat, ey, cross(w_hat, ey)], -1)  # columns: a right-handed frame holding w_hat
    helper = np.where((np.abs(a_hat[..., 1]) < 0.9)[..., None], ey, ex)
    pa = _unit(helper - np.sum(helper * a_hat, -1, keepdims=True) * a_hat)
    Ba = np.stack([a_hat, pa, cross(a_hat, pa)], -1)
    F0 = Ba @ np.swapaxes(Bw, -1, -2)  # one thigh frame taking w_hat onto a_hat; the others: turned about a_hat
    x = mat_vec(F0 @ Ryk, ex)  # the shin's x axis (the ankle roll axis) at gamma = 0
    ty = R[..., :, 1]
    ax, at = np.sum(a_hat * x, -1), np.sum(a_hat * ty, -1)
    A = np.sum(x * ty, -1) - ax * at
    B = np.sum(cross(a_hat, x) * ty, -1)
    Cc = -ax * at  # A cos(gamma) + B sin(gamma) = Cc: the roll axis _|_ the foot's pitch axis
    r = np.hypot(A, B)
    small = r < 1e-13
    cd = np.where(small, 1.0, Cc / np.where(small, 1.0, r))
    orient = np.where(small, np.abs(Cc) < 1e-12, (cd <= 1.0 + _REACH_TOL) & (cd >= -1.0 - _REACH_TOL))
    cd = np.clip(cd, -1.0, 1.0)
    sd = np.sqrt(1.0 - cd * cd)
    cf, sf = np.where(small, 1.0, A / np.where(small, 1.0, r)), np.where(small, 0.0, B / np.where(small, 1.0, r))
    frames, scores = [], []
    for sign in (1.0, -1.0):  # gamma = atan2(B, A) -+ acos(cd)
        cg, sg = cf * cd + sign * sf * sd, sf * cd - sign * cf * sd
        frames.append(rodrigues(a_hat, cg, sg) @ F0)
        scores.append(np.sum(frames[-1][..., :, 1] * ty, -1))  # cos(ankle_roll) up to the shin turn
    # keep |ankle_roll| < 90 deg: the second candidate only where it scores strictly higher
    F = np.where((scores[1] > scores[0])[..., None, None], frames[1], frames[0])
    Y = F[..., :, 1]
    j1 = np.arcsin(np.clip(Y[..., 2], -1.0, 1.0))
    j0 = np.arctan2(-Y[..., 0], Y[..., 1])
    H = rot_z(j0) @ rot_x(j1)
    P = np.swapaxes(H, -1, -2) @ F  # = Ry(leg_pitch)
    j2 = np.arctan2(P[..., 0, 2], P[..., 0, 0])
    S = F @ Ryk
    M = np.swapaxes(S, -1, -2) @ R  # = Rx(ankle_roll) Ry(ankle_pitch)
    j4 = np.arctan2(M[..., 2, 1], M[..., 1, 1])
    j5 = np.arctan2(M[..., 0, 2], M[..., 0, 0])
    q = np.stack([j0, j1, j2, knee, j4, j5], -1)
    why = np.where(~reach, 1, np.where(~orient, 2, 0))
    return q, reach & orient, d, why


def _in_limits(g: SerialGeometry, q: np.ndarray) -> np.ndarray:
    return np.all((q >= g.lower_limits - _LIMIT_TOL) & (q <= g.upper_limits + _LIMIT_TOL), axis=-1)


def serial_inverse_kinematics(
    design: Design,
    position_m: ArrayLike,
    rpy_rad: ArrayLike | None = None,
    *,
    on_unreachable: OnUnreachable = "raise",
    clip: bool = True,
) -> IKResult:
    """DecARt-S joint angles for sole targets, as :func:`decart_kin.kinematics.inverse_kinematics` does for DecARt.

    Targets ``position_m`` (..., 3) [m], ``rpy_rad`` (..., 3) [rad] (default: a flat foot facing
    forward); joints in :data:`~decart_kin.conventions.SERIAL_ACTUATED_JOINTS` order. With
    ``on_unreachable="raise"`` (default) the first unreachable target raises; with ``"mask"`` the
    result's ``reachable`` flags them (their ``q`` clipped to the joint ranges unless ``clip=False``).
    The form is always ``"exact"``.

    Raises:
        UnreachableTarget: naming the first unreachable target and why: the hip-to-ankle distance it
            needs and the range the serial leg reaches, the ankle orientation it cannot give, or the
            joint it needs outside its range.
        InvalidInput: wrong shapes or an unknown ``on_unreachable``.
    """
    if on_unreachable not in ("raise", "mask"):
        raise InvalidInput(f"on_unreachable: {on_unreachable!r} is not one of raise, mask")
    g = serial_geometry(design)
    p, rpy = targets(position_m, rpy_rad)
    q, ok, d, why = _solve(g, p, rpy)
    good = ok & _in_limits(g, q)
    if on_unreachable == "raise" and not np.all(good):
        raise _error(g, p, rpy, q, d, why, good)
    out = np.clip(q, g.lower_limits, g.upper_limits) if clip else q
    out.setflags(write=False)
    return IKResult(q=out, reachable=good, form="exact")


def serial_ik_reachable(
    design: Design, position_m: ArrayLike, rpy_rad: ArrayLike | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(q (..., 6) clipped to the joint ranges [rad], reachable (...,)) for sole targets; never raises for reach.

    Non-reachable targets get a clipped, finite ``q`` (no NaN); use :func:`serial_ik` for the error message.
    """
    res = serial_inverse_kinematics(design, position_m, rpy_rad, on_unreachable="mask")
    return np.array(res.q), res.reachable


def serial_ik(design: Design, position_m: ArrayLike, rpy_rad: ArrayLike | None = None) -> np.ndarray:
    """DecARt-S joint angles (..., 6) [rad] that put the sole at ``position_m`` (..., 3) [m], ``rpy_rad`` (..., 3).

    ``rpy_rad`` defaults to a flat foot facing forward. Joints in
    :data:`~decart_kin.conventions.SERIAL_ACTUATED_JOINTS` order. The array form of
    :func:`serial_inverse_kinematics` (read-only).

    Raises:
        UnreachableTarget: naming the first unreachable target and why.
        InvalidInput: wrong shapes.
    """
    return serial_inverse_kinematics(design, position_m, rpy_rad).q


def serial_ik_one(design: Design, position_m: ArrayLike, rpy_rad: ArrayLike | None = None) -> np.ndarray:
    """:func:`serial_ik` for one target, in plain floats: ~0.09 ms instead of ~0.3 ms (the explorer's pose path).

    The same method (:mod:`decart_kin.serial._ik_scalar`); the angles agree with :func:`serial_ik`'s to
    1e-12 rad (not bit for bit: numpy's matrix products round differently), and an unreachable
    target raises the same error.

    Raises:
        UnreachableTarget: as :func:`serial_ik`.
        InvalidInput: ``position_m`` not one (3,) target, or ``rpy_rad`` not (3,).
    """
    g = serial_geometry(design)
    p, rpy = targets(position_m, rpy_rad)
    if p.shape != (3,) or rpy.shape != (3,):
        raise InvalidInput(f"serial_ik_one takes one target: position_m (3,) and rpy_rad (3,), got shapes "
                           f"{np.shape(position_m)} and {np.shape(rpy_rad) if rpy_rad is not None else None}; "
                           "use serial_ik for batches")
    q, ok, d, why = solve_one(g, p, rpy, _REACH_TOL, _LIMIT_TOL)
    good = ok & _in_limits(g, q)
    if not good:
        raise _error(g, p, rpy, q, d, why, good)
    out = np.clip(q, g.lower_limits, g.upper_limits)
    out.setflags(write=False)
    return out


def _error(
    g: SerialGeometry,
    p: np.ndarray,
    rpy: np.ndarray,
    q: np.ndarray,
    d: np.ndarray,
    why: np.ndarray,
    good: np.ndarray,
) -> UnreachableTarget:
    idx, count, target = first_unreachable(p, rpy, good, label="DecARt-S target")
    w = int(why[idx])
    if w == 1:
        sole = float(np.linalg.norm(g.sole_m))
        return distance_error(target, float(d[idx]), g.ankle_reach_m, sole, "the serial leg", idx, count)
    if w == 2:
        return orientation_error(target, f"at a hip-to-ankle distance of {float(d[idx]):.4f} m", idx, count)
    qi = q[idx]
    for k, name in enumerate(g.joints):
        lo, hi = g.lower_limits[k], g.upper_limits[k]
        if not (lo - _LIMIT_TOL <= qi[k] <= hi + _LIMIT_TOL):
            return joint_range_error(target, name, qi[k], lo, hi, idx, count)
    return UnreachableTarget(f"{target} is out of reach", index=idx, count=count)  # pragma: no cover


def serial_joint_dict(q: ArrayLike) -> dict[str, float]:
    """DecARt-S joint name -> angle [rad] for one pose."""
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape != (6,):
        raise InvalidInput(f"q: expected 6 joint angles, got shape {np.shape(q)}")
    return {n: float(v) for n, v in zip(SERIAL_ACTUATED_JOINTS, q, strict=True)}
