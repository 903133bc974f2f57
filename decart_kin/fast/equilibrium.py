"""Passive spring torques of a leg and its static equilibrium under gravity (``springs=compliant``).

A free spring joint (MJCF ``stiffness`` ``k``, ``springref`` ``q_rest``, ``damping`` ``c``) adds the
passive torque ``τ_spring = -k (q - q_rest) - c q̇`` to the equations of motion
``M a + h = τ + τ_spring + J_cᵀ λ`` (:mod:`~decart_kin.fast.constrained`).

**Static equilibrium** (the start and end poses of a leg with free springs): at ``q̇ = 0, a = 0`` the
passive joints (springs included) carry no motor torque, so they must satisfy

    S_p (g(q) - τ_spring(q) - J_cᵀ λ) = 0,    e_c(q) = 0,

with ``g`` the generalized gravity, ``S_p`` the passive rows and ``λ`` the loop forces; the actuated
joints hold whatever torque ``S_a (g - τ_spring - J_cᵀ λ)`` this asks. :func:`static_equilibrium`
solves it together with the foot on its target, moving the hip pitch, the knee and the passive joints
(Gauss-Newton on the stacked residual, finite-difference Jacobian in q, exact in λ; minimum-norm
least-squares steps, so redundant loop rows and a rod's free spin are harmless). Without it a swing
would start with the springs at rest while gravity loads them: they sag and ring from t = 0 (measured
on Cassie: 1.5 N·m unbalanced on the shin spring, 1.2 N·m on the heel spring, 1.6 N·m on the tarsus).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._leg_spec import LegSpec
from .loops import loop_terms, passive_v


def spring_index(leg: LegSpec) -> list[tuple[int, int, float, float, float]]:
    """(idx_q, idx_v, stiffness k, rest angle, damping c) of every free spring joint of ``leg``."""
    m = leg.model
    rest = dict(leg.spring_rest)
    damp = dict(leg.spring_damping)
    out = []
    for jn, k in leg.stiffness:
        jm = m.joints[m.getJointId(jn)]
        out.append((jm.idx_q, jm.idx_v, float(k), float(rest.get(jn, 0.0)), float(damp.get(jn, 0.0))))
    return out


def spring_torque(leg: LegSpec, q: np.ndarray, v: np.ndarray | None = None) -> np.ndarray:
    """τ_spring (nv,) [N·m] = -k (q - q_rest) - c q̇ on the free spring joints (zero elsewhere)."""
    tau = np.zeros(leg.model.nv)
    for iq, iv, k, rest, c in spring_index(leg):
        tau[iv] = -k * (q[iq] - rest) - (c * v[iv] if v is not None else 0.0)
    return tau


@dataclass(frozen=True)
class StaticState:
    """The statics of a leg at rest at ``q``: loop forces, motor torques, and what is left unbalanced.

    Attributes:
        lam: loop forces λ (3m,) [N] (least squares over the passive rows).
        tau: joint torques (nv,) [N·m] holding the pose: ``g - τ_spring - J_cᵀ λ`` (≈ 0 on passive joints).
        passive_residual_nm: largest |torque| the passive joints would need (0 at an equilibrium) [N·m].
        loop_residual_m: largest |e_c| component [m].
    """

    lam: np.ndarray
    tau: np.ndarray
    passive_residual_nm: float
    loop_residual_m: float


def static_state(leg: LegSpec, q: np.ndarray) -> StaticState:
    """The :class:`StaticState` of ``leg`` at rest at ``q`` (gravity, springs and loops)."""
    import pinocchio as pin

    m = leg.model
    d = m.createData()
    g = pin.computeGeneralizedGravity(m, d, q)
    e, Jc, _ = loop_terms(leg, d, q)
    rhs = g - spring_torque(leg, q)
    pas = passive_v(leg)
    if Jc.shape[0] and len(pas):
        lam = np.linalg.lstsq(Jc.T[pas], rhs[pas], rcond=None)[0]
    else:
        lam = np.zeros(Jc.shape[0])
    tau = rhs - Jc.T @ lam
    res = float(np.abs(tau[pas]).max()) if len(pas) else 0.0
    return StaticState(lam, tau, res, float(np.abs(e).max()) if e.size else 0.0)


def static_equilibrium(leg: LegSpec, q: np.ndarray, target: np.ndarray, tol: float = 1e-10,
                       iters: int = 40) -> np.ndarray | None:
    """``q`` moved (hip pitch, knee, passive joints) to the static equilibrium with the foot at ``target``.

    None when Gauss-Newton does not converge to ``tol`` (metres for the foot and loop rows, N·m for
    the passive torque rows). See the module docstring.
    """
    import pinocchio as pin

    m = leg.model
    d = m.createData()
    pas = passive_v(leg)
    iv = np.array([leg.hip_pitch_v, leg.knee_v] + [int(i) for i in pas], dtype=int)
    fid = leg.foot_frame_id

    def residual(qq: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pin.framesForwardKinematics(m, d, qq)
        p = np.array(d.oMf[fid].translation)
        g = pin.computeGeneralizedGravity(m, d, qq)
        e, Jc, _ = loop_terms(leg, d, qq)
        stat = (g - spring_torque(leg, qq) - Jc.T @ lam)[pas]
        return np.concatenate([p - target, e, stat]), Jc

    q = np.array(q, dtype=float)
    lam = static_state(leg, q).lam
    nl = len(lam)
    eps = 1e-7
    for _ in range(iters):
        R, Jc = residual(q, lam)
        if float(np.abs(R).max()) < tol:
            return q
        Jx = np.zeros((len(R), len(iv) + nl))
        for i, k in enumerate(iv):
            dv = np.zeros(m.nv)
            dv[k] = eps
            Jx[:, i] = (residual(pin.integrate(m, q, dv), lam)[0] - R) / eps
        if nl:
            Jx[len(R) - len(pas):, len(iv):] = -Jc.T[pas]
        dx = np.linalg.lstsq(Jx, -R, rcond=None)[0]
        step = float(np.linalg.norm(dx[:len(iv)]))
        scale = 0.5 / step if step > 0.5 else 1.0  # keep Gauss-Newton in its basin
        dv = np.zeros(m.nv)
        dv[iv] = scale * dx[:len(iv)]
        q = pin.integrate(m, q, dv)
        lam = lam + scale * dx[len(iv):]
    R, _ = residual(q, lam)
    return q if float(np.abs(R).max()) < tol else None
