"""Closed-form inverse and forward kinematics of DecARt-S, the serial twin (batch-first numpy).

Same conventions as :mod:`decart_kin.kinematics`: the sole target ``position_m``
(..., 3) [m] in ``hip_mount`` (origin on the hip-pitch axis), its orientation
``rpy_rad`` (..., 3) = (roll, pitch, yaw) [rad] with ``R = Rz(yaw) Rx(roll)
Ry(pitch)``; joint arrays (..., 6) in
:data:`~decart_kin.serial.SERIAL_ACTUATED_JOINTS` order [rad].

**Where the numbers come from.** The segment lengths, the knee's sign and every
joint range are read from the serial URDF itself
(:func:`decart_kin.serial.serial_urdf_bytes`), not re-derived from the design,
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

from .design import Design
from .errors import DecartError, InvalidInput, UnreachableTarget
from .kinematics import FKResult, _as_batch, first_unreachable, rotation_rpy, rpy_from_rotation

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
    """The constants of ``design``'s DecARt-S, from :func:`decart_kin.serial.serial_urdf_bytes` (cached).

    Raises:
        DecartError: the serial URDF does not have the structure the closed form needs (named).
    """
    from .serial import SERIAL_ACTUATED_JOINTS, parse_urdf, serial_urdf_bytes

    urdf = parse_urdf(serial_urdf_bytes(design), source=f"DecARt-S of design {design.name}")
    jm = urdf.joint_map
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


def _ry(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, i = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, o, s], -1), np.stack([o, i, o], -1), np.stack([-s, o, c], -1)], -2)


def _rx(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, i = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([i, o, o], -1), np.stack([o, c, -s], -1), np.stack([o, s, c], -1)], -2)


def _rz(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, i = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, o], -1), np.stack([s, c, o], -1), np.stack([o, o, i], -1)], -2)


def _mv(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", R, v)


def serial_fk(design: Design, q) -> FKResult:
    """Sole and ankle pose of DecARt-S joint vectors ``q`` (..., 6) [rad] (analytic, from the serial URDF)."""
    g = serial_geometry(design)
    q = _as_batch("q", q, 6)
    thigh = _rz(q[..., 0]) @ _rx(q[..., 1]) @ _ry(q[..., 2])
    shin = thigh @ _ry(q[..., 3])
    ankle = _mv(thigh, np.broadcast_to(g.upper_m, q.shape[:-1] + (3,))) + _mv(
        shin, np.broadcast_to(g.lower_m, q.shape[:-1] + (3,))
    )
    R = shin @ _rx(q[..., 4]) @ _ry(q[..., 5])
    sole = ankle + _mv(R, np.broadcast_to(g.sole_m, q.shape[:-1] + (3,)))
    return FKResult(position_m=sole, rotation=R, rpy_rad=rpy_from_rotation(R), ankle_m=ankle)


# ---------------------------------------------------------------------------
# inverse kinematics


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-15, n, 1.0)


def _rodrigues(axis: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation by the angle with cosine c and sine s about unit ``axis`` (..., 3)."""
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    C = 1.0 - c
    return np.stack([
        np.stack([c + x * x * C, x * y * C - z * s, x * z * C + y * s], -1),
        np.stack([y * x * C + z * s, c + y * y * C, y * z * C - x * s], -1),
        np.stack([z * x * C - y * s, z * y * C + x * s, c + z * z * C], -1),
    ], -2)


def _solve(g: SerialGeometry, p: np.ndarray, rpy: np.ndarray):
    """Exact IK on a batch: (q (..., 6) unclipped, reach_ok (...,), ankle distance (...,) [m], why (...,) int).

    ``why``: 0 ok, 1 distance out of the reach of the knee's range, 2 the ankle cannot give the orientation.
    """
    R = rotation_rpy(rpy)
    ankle = p - _mv(R, np.broadcast_to(g.sole_m, p.shape))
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
    Ryk = _ry(knee)
    w = np.broadcast_to(g.upper_m, shape + (3,)) + _mv(Ryk, np.broadcast_to(g.lower_m, shape + (3,)))
    w_hat = _unit(w)
    a_hat = _unit(ankle)
    ey = np.broadcast_to(np.array([0.0, 1.0, 0.0]), shape + (3,))
    ex = np.broadcast_to(np.array([1.0, 0.0, 0.0]), shape + (3,))
    Bw = np.stack([w_hat, ey, np.cross(w_hat, ey)], -1)  # columns: a right-handed frame holding w_hat
    helper = np.where((np.abs(a_hat[..., 1]) < 0.9)[..., None], ey, ex)
    pa = _unit(helper - np.sum(helper * a_hat, -1, keepdims=True) * a_hat)
    Ba = np.stack([a_hat, pa, np.cross(a_hat, pa)], -1)
    F0 = Ba @ np.swapaxes(Bw, -1, -2)  # one thigh frame taking w_hat onto a_hat; the others: turned about a_hat
    x = _mv(F0 @ Ryk, ex)  # the shin's x axis (the ankle roll axis) at gamma = 0
    ty = R[..., :, 1]
    ax, at = np.sum(a_hat * x, -1), np.sum(a_hat * ty, -1)
    A = np.sum(x * ty, -1) - ax * at
    B = np.sum(np.cross(a_hat, x) * ty, -1)
    Cc = -ax * at  # A cos(gamma) + B sin(gamma) = Cc: the roll axis _|_ the foot's pitch axis
    r = np.hypot(A, B)
    small = r < 1e-13
    cd = np.where(small, 1.0, Cc / np.where(small, 1.0, r))
    orient = np.where(small, np.abs(Cc) < 1e-12, (cd <= 1.0 + _REACH_TOL) & (cd >= -1.0 - _REACH_TOL))
    cd = np.clip(cd, -1.0, 1.0)
    sd = np.sqrt(1.0 - cd * cd)
    cf, sf = np.where(small, 1.0, A / np.where(small, 1.0, r)), np.where(small, 0.0, B / np.where(small, 1.0, r))
    best = None
    for sign in (1.0, -1.0):  # gamma = atan2(B, A) -+ acos(cd)
        cg, sg = cf * cd + sign * sf * sd, sf * cd - sign * cf * sd
        F = _rodrigues(a_hat, cg, sg) @ F0
        score = np.sum(F[..., :, 1] * ty, -1)  # cos(ankle_roll) up to the shin turn: keep |ankle_roll| < 90 deg
        if best is None:
            best = (F, score)
        else:
            pick = (score > best[1])[..., None, None]
            best = (np.where(pick, F, best[0]), np.maximum(score, best[1]))
    F = best[0]
    Y = F[..., :, 1]
    j1 = np.arcsin(np.clip(Y[..., 2], -1.0, 1.0))
    j0 = np.arctan2(-Y[..., 0], Y[..., 1])
    H = _rz(j0) @ _rx(j1)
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


def serial_ik_reachable(design: Design, position_m, rpy_rad=None) -> tuple[np.ndarray, np.ndarray]:
    """(q (..., 6) clipped to the joint ranges [rad], reachable (...,)) for sole targets; never raises for reach.

    Non-reachable targets get a clipped, finite ``q`` (no NaN); use :func:`serial_ik` for the error message.
    """
    g = serial_geometry(design)
    p = _as_batch("position_m", position_m, 3)
    rpy = np.zeros(p.shape) if rpy_rad is None else _as_batch("rpy_rad", rpy_rad, 3)
    if p.shape != rpy.shape:
        p, rpy = (np.ascontiguousarray(a) for a in np.broadcast_arrays(p, rpy))
    q, ok, _, _ = _solve(g, p, rpy)
    ok = ok & _in_limits(g, q)
    return np.clip(q, g.lower_limits, g.upper_limits), ok


def serial_ik(design: Design, position_m, rpy_rad=None) -> np.ndarray:
    """DecARt-S joint angles (..., 6) [rad] that put the sole at ``position_m`` (..., 3) [m], ``rpy_rad`` (..., 3).

    ``rpy_rad`` defaults to a flat foot facing forward. Joints in
    :data:`~decart_kin.serial.SERIAL_ACTUATED_JOINTS` order.

    Raises:
        UnreachableTarget: naming the first unreachable target and why: the hip-to-ankle distance it
            needs and the range the serial leg reaches, the ankle orientation it cannot give, or the
            joint it needs outside its range.
        InvalidInput: wrong shapes.
    """
    g = serial_geometry(design)
    p = _as_batch("position_m", position_m, 3)
    rpy = np.zeros(p.shape) if rpy_rad is None else _as_batch("rpy_rad", rpy_rad, 3)
    if p.shape != rpy.shape:
        p, rpy = (np.ascontiguousarray(a) for a in np.broadcast_arrays(p, rpy))
    q, ok, d, why = _solve(g, p, rpy)
    inl = _in_limits(g, q)
    good = ok & inl
    if not np.all(good):
        raise _error(g, p, rpy, q, d, why, good)
    out = np.clip(q, g.lower_limits, g.upper_limits)
    out.setflags(write=False)
    return out


def _error(g: SerialGeometry, p, rpy, q, d, why, good) -> UnreachableTarget:
    idx, count, target = first_unreachable(p, rpy, good, label="DecARt-S target")
    shortest, longest = g.ankle_reach_m
    w = int(why[idx])
    if w == 1:
        msg = (f"{target} is out of reach: it needs a hip-pitch-axis-to-ankle distance of {float(d[idx]):.4f} m, "
               f"the serial leg reaches {shortest:.4f} to {longest:.4f} m "
               f"(sole {float(np.linalg.norm(g.sole_m)):.3f} m below the ankle along the foot's -z)")
        return UnreachableTarget(msg, index=idx, count=count)
    if w == 2:
        return UnreachableTarget(
            f"{target} is out of reach: the two-axis ankle cannot give this foot orientation "
            f"at a hip-to-ankle distance of {float(d[idx]):.4f} m", index=idx, count=count)
    qi = q[idx]
    for k, name in enumerate(g.joints):
        lo, hi = g.lower_limits[k], g.upper_limits[k]
        if not (lo - _LIMIT_TOL <= qi[k] <= hi + _LIMIT_TOL):
            return UnreachableTarget(
                f"{target} is out of reach: it needs {name} = {qi[k]:.4f} rad, outside its range "
                f"[{lo:.4f}, {hi:.4f}] rad", index=idx, count=count)
    return UnreachableTarget(f"{target} is out of reach", index=idx, count=count)  # pragma: no cover


def serial_joint_dict(q) -> dict[str, float]:
    """DecARt-S joint name -> angle [rad] for one pose."""
    from .serial import SERIAL_ACTUATED_JOINTS

    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape != (6,):
        raise InvalidInput(f"q: expected 6 joint angles, got shape {np.shape(q)}")
    return {n: float(v) for n, v in zip(SERIAL_ACTUATED_JOINTS, q, strict=True)}


# ---------------------------------------------------------------------------
# the same foot swing on both legs (Teach)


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

    The ankle moves on the OCS2-style cubic swing (:class:`decart_kin.fast.swing.CubicSwing`) from the leg
    tilted ``tilt_deg`` [deg] back to ``tilt_deg`` forward at ``length_factor`` of the stretched
    hip-to-ankle distance, apex at mid-swing from the tilt; the sole stays flat below the ankle. Both legs
    reach the same sole targets (DecARt by :func:`decart_kin.kinematics.inverse_kinematics`, DecARt-S by
    :func:`serial_ik`), sampled at ``samples`` times over ``duration_s`` [s].

    Raises:
        InvalidInput: a parameter outside its range (named, with the range).
        UnreachableTarget: a design whose legs cannot follow this swing (from either IK).
    """
    from .conventions import ACTUATED_JOINTS
    from .fast.swing import CubicSwing
    from .kinematics import inverse_kinematics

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
