"""Swing geometry of a fixed-base leg: stretched length, start/end poses tilted ±30°, swing length L, apex h.

The leg swings in the plane perpendicular to the hip-pitch axis. With the axis point ``o`` and unit
direction ``a``, a foot position ``p`` has the in-plane radius ``r = |(p - o) - ((p - o)·a) a|`` (the
distance to the axis). The stretched length ``l`` is the largest radius over the knee range (other
joints at zero); the swing radius is ``ρ = length_factor · l``. With ``e_down`` the world -z projected
into that plane and ``e_fwd`` the in-plane forward direction, the start and end points are

    p_start = c + ρ (cos θ e_down - sin θ e_fwd),    p_end = c + ρ (cos θ e_down + sin θ e_fwd),

``c = o + ((p_stretched - o)·a) a`` and θ the tilt (30°). So L = 2 ρ sin θ (= ρ for θ = 30°, i.e.
L = 0.98 l) and the apex height, the rise caused by the tilt, is h = ρ (1 - cos θ).

Start-pose rule (``FastParams.start_foot``), the same for every leg: ``leg_tilt`` keeps every joint
but the hip pitch and the knee at its neutral value (the foot tilts with the leg); ``flat`` then turns
the foot back to its neutral orientation with the other joints, and a leg whose joint ranges cannot do
that is an error naming the joint and the angle it would need.

Legs with closed loops (Cassie): "neutral" is the file's reference pose (loops closed); every pose
here keeps the loops closed by moving the passive joints (:func:`~decart_kin.fast.loops.close_loops`),
and a knee value whose loops cannot close within the joint ranges is outside the usable knee range.
A leg with free springs (``springs=compliant``) starts and ends at rest: the static equilibrium under
gravity with the foot on its point (:func:`~decart_kin.fast.equilibrium.static_equilibrium`), so the
springs carry their load at t = 0 instead of sagging and ringing (under ``flat`` the foot then turns by
the springs' sag, a few mrad).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ._leg import joint_axis_world
from ._leg_spec import LegSpec
from ._params import FastParams, StartFoot
from .equilibrium import static_equilibrium
from .loops import close_loops, loop_terms, passive_v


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
        q_start, q_end: joint configurations (nq,) with the foot at p_start / p_end, posed by the
            start-pose rule (``flat``: the foot also at its neutral orientation).
        knee_stretched_rad: knee value of the stretched leg.
        R_foot_ref: (3, 3) the foot orientation at the neutral pose (the orientation task's reference).
        foot_flat: the start/end poses hold the foot at R_foot_ref (the ``flat`` rule).
        start_foot: the start-pose rule applied (``leg_tilt`` or ``flat``).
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
    start_foot: str = "leg_tilt"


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


@functools.lru_cache(maxsize=64)
def _geometry_cached(leg: LegSpec, length_factor: float, tilt_deg: float, start_foot: StartFoot) -> SwingGeometry:
    return swing_geometry(leg, FastParams(length_factor=length_factor, tilt_deg=tilt_deg, start_foot=start_foot))


def geometry_for(leg: LegSpec, params: FastParams) -> SwingGeometry:
    """The swing geometry of ``leg`` under ``params`` (cached per leg object and geometry parameters)."""
    return _geometry_cached(leg, params.length_factor, params.tilt_deg, params.start_foot)


def _at_rest(leg: LegSpec, q: np.ndarray, target: np.ndarray, where: str) -> np.ndarray:
    """The static equilibrium of a leg with free springs near ``q``, the foot at ``target``."""
    q_eq = static_equilibrium(leg, q, target)
    if q_eq is None:
        raise InvalidInput(f"the springs of {leg.name} find no static equilibrium under gravity at the {where} "
                           f"pose; choices: springs=rigid")
    return q_eq


def swing_geometry(leg: LegSpec, params: FastParams | None = None) -> SwingGeometry:
    """Compute the swing of ``leg`` (see the module docstring); raises InvalidInput when it cannot be posed."""
    import pinocchio as pin

    params = params or FastParams()
    m = leg.model
    data = m.createData()
    q0 = leg.neutral_q
    loops = bool(leg.loops)
    if loops:
        e0, _, _ = loop_terms(leg, data, q0)
        if float(np.abs(e0).max()) > 1e-6:
            closed = close_loops(leg, data, q0)
            if closed is None:
                raise InvalidInput(f"the loops of {leg.name} cannot close at its reference pose "
                                   f"(open by {float(np.abs(e0).max()) * 1000:.2f} mm)")
            q0 = closed
    o, a = joint_axis_world(leg, q0, leg.hip_pitch_id)
    kq = m.joints[leg.knee_id].idx_q
    hq = m.joints[leg.hip_pitch_id].idx_q
    lo, hi = float(m.lowerPositionLimit[kq]), float(m.upperPositionLimit[kq])
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo > 4 * math.pi:
        lo, hi = -math.pi, math.pi
    if hi <= lo:
        raise InvalidInput(f"knee joint {leg.knee_joint!r} has an empty range [{lo:g}, {hi:g}] rad")

    closed_at: dict[float, np.ndarray] = {}  # knee value -> closed configuration (loop legs)

    def in_range(q: np.ndarray) -> bool:
        return bool(np.all(q[rev_q] >= m.lowerPositionLimit[rev_q] - 1e-9)
                    and np.all(q[rev_q] <= m.upperPositionLimit[rev_q] + 1e-9))

    rev_q = np.array([m.joints[j].idx_q for j in range(1, m.njoints) if m.joints[j].nq == 1 and m.joints[j].nv == 1
                      and m.joints[j].idx_q >= 0], dtype=int)

    def config(k: float) -> np.ndarray | None:
        """q0 with the knee at k (loops closed from the nearest closed pose; None when they cannot)."""
        q = q0.copy()
        if loops:
            if closed_at:
                q = closed_at[min(closed_at, key=lambda x: abs(x - k))].copy()
            q[kq] = k
            closed = close_loops(leg, data, q)
            if closed is None or not in_range(closed):
                return None
            closed_at[k] = closed
            return closed
        q[kq] = k
        return q

    def radius(k: float) -> float:
        q = config(k)
        if q is None:
            return -math.inf
        r = _foot(leg, data, q) - o
        return float(np.linalg.norm(r - (r @ a) * a))

    ks = np.linspace(lo, hi, 201)
    if loops:  # continuation outward from the reference knee, so each closure starts next to a closed pose
        i0 = int(np.argmin(np.abs(ks - q0[kq])))
        rs = np.full(len(ks), -math.inf)
        for i in list(range(i0, len(ks))) + list(range(i0 - 1, -1, -1)):
            if i == i0 - 1:
                closed_at.clear()
            rs[i] = radius(float(ks[i]))
        ok = np.isfinite(rs)
        if not ok.any():
            raise InvalidInput(f"the loops of {leg.name} cannot close anywhere in the range of the knee "
                               f"{leg.knee_joint!r} [{lo:g}, {hi:g}] rad")
        lo, hi = float(ks[ok].min()), float(ks[ok].max())
    else:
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

    def flatten(q: np.ndarray, target: np.ndarray, where: str) -> np.ndarray:
        """Turn the foot back to R_flat keeping the foot point on target (6D Gauss-Newton, loops closed).

        Raises InvalidInput naming the joint and the angle when the result leaves a joint range, or
        saying how far the foot stays from flat when the leg's joints cannot turn it.
        """
        q = q.copy()
        fid = leg.foot_frame_id
        for _ in range(40):
            pin.framesForwardKinematics(m, data, q)
            M = data.oMf[fid]
            err = np.concatenate([target - M.translation, pin.log3(R_flat @ M.rotation.T)])
            J = pin.computeFrameJacobian(m, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
            if loops:
                e, Jc, _ = loop_terms(leg, data, q)
                err = np.concatenate([err, -e])
                J = np.vstack([J, Jc])
            if np.linalg.norm(err) < 1e-12:
                break
            q = pin.integrate(m, q, np.linalg.lstsq(J, err, rcond=None)[0])
        pin.framesForwardKinematics(m, data, q)
        M = data.oMf[fid]
        ang = float(np.linalg.norm(pin.log3(R_flat @ M.rotation.T)))
        if np.linalg.norm(target - M.translation) > 1e-9 or ang > 1e-7:
            raise InvalidInput(
                f"start_foot=flat: the joints of {leg.name} cannot turn the foot frame {leg.foot_frame!r} flat "
                f"at the {where} pose (it stays {math.degrees(ang):.2f} deg from its neutral orientation); "
                f"choices: start_foot=leg_tilt")
        lo_q, hi_q = m.lowerPositionLimit, m.upperPositionLimit
        for j in range(1, m.njoints):
            jm = m.joints[j]
            if jm.nq != 1 or jm.idx_q < 0:
                continue
            iq = jm.idx_q
            if not lo_q[iq] - 1e-9 <= q[iq] <= hi_q[iq] + 1e-9:
                raise InvalidInput(
                    f"start_foot=flat: turning the foot flat at the {where} pose needs {m.names[j]} = "
                    f"{q[iq]:.4f} rad ({math.degrees(q[iq]):.1f} deg), outside its range "
                    f"[{lo_q[iq]:.4f}, {hi_q[iq]:.4f}] rad; choices: start_foot=leg_tilt")
        return q

    def pose(target: np.ndarray) -> np.ndarray:
        qb = config(k_bent)
        if qb is None:
            raise InvalidInput(f"the loops of {leg.name} cannot close with the knee at {k_bent:.4f} rad")
        q = qb.copy()
        u = _foot(leg, data, q) - c
        u -= (u @ a) * a
        w = target - c
        ang = math.atan2(float(a @ np.cross(u, w)), float(u @ w))
        q[hq] = ang
        # Gauss-Newton polish on (hip pitch, knee), the passive joints keeping the loops closed
        fid = leg.foot_frame_id
        iv = [m.joints[leg.hip_pitch_id].idx_v, m.joints[leg.knee_id].idx_v]
        if loops:
            iv += [int(i) for i in passive_v(leg)]
        for _ in range(20 if not loops else 40):
            err = target - _foot(leg, data, q)
            J = pin.computeFrameJacobian(m, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3][:, iv]
            if loops:
                e, Jc, _ = loop_terms(leg, data, q)
                err = np.concatenate([err, -e])
                J = np.vstack([J, Jc[:, iv]])
            if np.linalg.norm(err) < 1e-12:
                break
            dq = np.linalg.lstsq(J, err, rcond=None)[0]
            if loops:
                dv = np.zeros(m.nv)
                dv[iv] = dq
                q = pin.integrate(m, q, dv)
            else:
                q[hq] += dq[0]
                q[kq] += dq[1]
        err = float(np.linalg.norm(target - _foot(leg, data, q)))
        if loops:
            err = max(err, float(np.abs(loop_terms(leg, data, q)[0]).max()))
        if err > 1e-7:
            raise InvalidInput(f"cannot place the foot at {target.round(4).tolist()} (residual {err:.3g} m)")
        check = (leg.hip_pitch_id, leg.knee_id) if not loops else [
            j for j in range(1, m.njoints) if m.joints[j].nq == 1 and m.joints[j].idx_q >= 0]
        bad = [(m.names[j], float(q[m.joints[j].idx_q])) for j in check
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
    flat = params.start_foot == "flat"
    if flat:
        q_start, q_end = flatten(q_start, p_start, "start"), flatten(q_end, p_end, "end")
    if leg.stiffness:  # free springs: start and end at rest under gravity, the foot on its point
        q_start, q_end = (_at_rest(leg, q, p, where) for q, p, where in
                          ((q_start, p_start, "start"), (q_end, p_end, "end")))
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
        start_foot=params.start_foot,
    )
