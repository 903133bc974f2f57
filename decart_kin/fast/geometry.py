"""Swing geometry of a fixed-base leg: stretched length, start/end poses tilted ±30°, swing length L, apex h.

The leg swings in the plane perpendicular to the hip-pitch axis. With the axis point ``o`` and unit
direction ``a``, a foot position ``p`` has the in-plane radius ``r = |(p - o) - ((p - o)·a) a|`` (the
distance to the axis). The stretched length ``l`` is the largest radius over the knee range (other
joints at zero); the swing radius is ``ρ = length_factor · l``. With ``e_down`` the world -z projected
into that plane and ``e_fwd`` the in-plane forward direction, the start and end points are

    p_start = c + ρ (cos θ e_down - sin θ e_fwd),    p_end = c + ρ (cos θ e_down + sin θ e_fwd),

``c = o + ((p_stretched - o)·a) a`` and θ the tilt (30°). So L = 2 ρ sin θ (= ρ for θ = 30°, i.e.
L = 0.98 l) and the apex height, the rise caused by the tilt, is h = ρ (1 - cos θ).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from .leg import LegSpec, joint_axis_world
from .params import FastParams


@dataclass(frozen=True)
class SwingGeometry:
    """The swing of one leg (world frame, SI units).

    Attributes:
        stretched_length_m: l, largest distance from the hip-pitch axis to the foot point over the knee range.
        swing_radius_m: ρ = length_factor · l.
        swing_length_m: L = |p_end - p_start|.
        apex_m: h, rise of the foot caused by the tilt (apex height above start/end).
        p_start, p_end: foot start and destination (3,) [m].
        up: unit vector (3,) of the apex direction (-e_down).
        axis_point, axis: hip-pitch axis point and unit direction (3,).
        q_start, q_end: joint configurations (nq,) with the foot at p_start / p_end; when the leg can
            (an ankle), the foot is also turned back to its neutral orientation (flat).
        knee_stretched_rad: knee value of the stretched leg.
        R_foot_ref: (3, 3) the foot orientation at the neutral pose (the orientation task's reference).
        foot_flat: the start/end poses hold the foot at R_foot_ref (False: the leg has no ankle for it).
    """

    stretched_length_m: float
    swing_radius_m: float
    swing_length_m: float
    apex_m: float
    p_start: np.ndarray
    p_end: np.ndarray
    up: np.ndarray
    axis_point: np.ndarray
    axis: np.ndarray
    q_start: np.ndarray
    q_end: np.ndarray
    knee_stretched_rad: float
    R_foot_ref: np.ndarray | None = None
    foot_flat: bool = False


def _foot(leg: LegSpec, data, q: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    pin.framesForwardKinematics(leg.model, data, q)
    return np.array(data.oMf[leg.foot_frame_id].translation)


def _golden_max(f, lo: float, hi: float, iters: int = 60) -> float:
    g = (math.sqrt(5) - 1) / 2
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iters):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return (a + b) / 2


def swing_geometry(leg: LegSpec, params: FastParams | None = None) -> SwingGeometry:
    """Compute the swing of ``leg`` (see the module docstring); raises InvalidInput when it cannot be posed."""
    import pinocchio as pin

    params = params or FastParams()
    m = leg.model
    data = m.createData()
    q0 = pin.neutral(m)
    o, a = joint_axis_world(leg, q0, leg.hip_pitch_id)
    kq = m.joints[leg.knee_id].idx_q
    hq = m.joints[leg.hip_pitch_id].idx_q
    lo, hi = float(m.lowerPositionLimit[kq]), float(m.upperPositionLimit[kq])
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo > 4 * math.pi:
        lo, hi = -math.pi, math.pi
    if hi <= lo:
        raise InvalidInput(f"knee joint {leg.knee_joint!r} has an empty range [{lo:g}, {hi:g}] rad")

    def radius(k: float) -> float:
        q = q0.copy()
        q[kq] = k
        r = _foot(leg, data, q) - o
        return float(np.linalg.norm(r - (r @ a) * a))

    ks = np.linspace(lo, hi, 201)
    rs = np.array([radius(k) for k in ks])
    i = int(np.argmax(rs))
    k_str = _golden_max(radius, ks[max(i - 1, 0)], ks[min(i + 1, len(ks) - 1)])
    k_str = min(max(k_str, lo), hi)
    if radius(ks[i]) > radius(k_str):
        k_str = float(ks[i])
    l_str = radius(k_str)
    if l_str < 1e-4:
        raise InvalidInput(f"the foot frame {leg.foot_frame!r} lies on the hip-pitch axis ({l_str:.3g} m away)")
    rho = params.length_factor * l_str
    # bend toward the side of the knee range with more room
    far = lo if (k_str - lo) > (hi - k_str) else hi
    if radius(far) > rho:
        raise InvalidInput(
            f"the knee {leg.knee_joint!r} cannot shorten the leg to {rho:.4f} m "
            f"(range [{lo:g}, {hi:g}] rad reaches {radius(far):.4f} m at best)"
        )
    ka, kb = k_str, far
    for _ in range(80):  # bisection: radius(ka) > rho >= radius(kb)
        km = 0.5 * (ka + kb)
        if radius(km) > rho:
            ka = km
        else:
            kb = km
    k_bent = 0.5 * (ka + kb)

    qs = q0.copy()
    qs[kq] = k_str
    p_str = _foot(leg, data, qs)
    c = o + ((p_str - o) @ a) * a
    down = np.array([0.0, 0.0, -1.0])
    e_down = down - (down @ a) * a
    if np.linalg.norm(e_down) < 1e-6:
        raise InvalidInput(f"hip-pitch joint {leg.hip_pitch_joint!r} has a vertical axis {a.round(4).tolist()}")
    e_down /= np.linalg.norm(e_down)
    e_fwd = np.cross(a, e_down)
    if e_fwd[0] < 0:
        e_fwd = -e_fwd
    th = math.radians(params.tilt_deg)
    p_start = c + rho * (math.cos(th) * e_down - math.sin(th) * e_fwd)
    p_end = c + rho * (math.cos(th) * e_down + math.sin(th) * e_fwd)

    pin.framesForwardKinematics(m, data, q0)
    R_flat = np.array(data.oMf[leg.foot_frame_id].rotation)

    def flatten(q: np.ndarray, target: np.ndarray) -> np.ndarray | None:
        """Turn the foot back to R_flat keeping the foot point on target (6D Gauss-Newton), or None."""
        q = q.copy()
        fid = leg.foot_frame_id
        for _ in range(30):
            pin.framesForwardKinematics(m, data, q)
            M = data.oMf[fid]
            err = np.concatenate([target - M.translation, pin.log3(R_flat @ M.rotation.T)])
            if np.linalg.norm(err) < 1e-12:
                break
            J = pin.computeFrameJacobian(m, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
            q = pin.integrate(m, q, np.linalg.lstsq(J, err, rcond=None)[0])
        pin.framesForwardKinematics(m, data, q)
        M = data.oMf[fid]
        if np.linalg.norm(target - M.translation) > 1e-9 or np.linalg.norm(pin.log3(R_flat @ M.rotation.T)) > 1e-7:
            return None
        if np.any(q < m.lowerPositionLimit - 1e-9) or np.any(q > m.upperPositionLimit + 1e-9):
            return None
        return q

    def pose(target: np.ndarray) -> np.ndarray:
        q = q0.copy()
        q[kq] = k_bent
        u = _foot(leg, data, q) - c
        u -= (u @ a) * a
        w = target - c
        ang = math.atan2(float(a @ np.cross(u, w)), float(u @ w))
        q[hq] = ang
        # Gauss-Newton polish on (hip pitch, knee)
        fid = leg.foot_frame_id
        iv = [m.joints[leg.hip_pitch_id].idx_v, m.joints[leg.knee_id].idx_v]
        for _ in range(20):
            err = target - _foot(leg, data, q)
            if np.linalg.norm(err) < 1e-12:
                break
            J = pin.computeFrameJacobian(m, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3][:, iv]
            dq = np.linalg.lstsq(J, err, rcond=None)[0]
            q[hq] += dq[0]
            q[kq] += dq[1]
        err = float(np.linalg.norm(target - _foot(leg, data, q)))
        if err > 1e-7:
            raise InvalidInput(f"cannot place the foot at {target.round(4).tolist()} (residual {err:.3g} m)")
        bad = [(m.names[j], float(q[m.joints[j].idx_q])) for j in (leg.hip_pitch_id, leg.knee_id)
               if not m.lowerPositionLimit[m.joints[j].idx_q] - 1e-9 <= q[m.joints[j].idx_q]
               <= m.upperPositionLimit[m.joints[j].idx_q] + 1e-9]
        if bad:
            j, v = bad[0]
            iq = m.joints[m.getJointId(j)].idx_q
            raise InvalidInput(
                f"the swing needs {j} = {v:.4f} rad, outside its range "
                f"[{m.lowerPositionLimit[iq]:g}, {m.upperPositionLimit[iq]:g}] rad"
            )
        return q

    q_start = pose(p_start)
    q_end = pose(p_end)
    fs, fe = flatten(q_start, p_start), flatten(q_end, p_end)
    flat = fs is not None and fe is not None
    if flat:
        q_start, q_end = fs, fe
    for arr in (p_start, p_end, q_start, q_end):
        arr.setflags(write=False)
    return SwingGeometry(
        stretched_length_m=l_str,
        swing_radius_m=rho,
        swing_length_m=float(np.linalg.norm(p_end - p_start)),
        apex_m=rho * (1.0 - math.cos(th)),
        p_start=p_start,
        p_end=p_end,
        up=-e_down,
        axis_point=o,
        axis=a,
        q_start=q_start,
        q_end=q_end,
        knee_stretched_rad=float(k_str),
        R_foot_ref=R_flat,
        foot_flat=flat,
    )
