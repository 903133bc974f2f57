"""Closed kinematic loops of a leg: residual, Jacobian and drift of the loop constraints, and pose closure.

A loop constraint (:class:`~decart_kin.fast.LoopConstraint`, an MJCF ``<equality><connect>``) asks
the origins of two frames, one on each side of the loop, to coincide: the residual is
``e = p_a - p_b`` (3,) in the world. Its velocity is ``ė = J_c v`` with ``J_c = J_a - J_b`` (linear
LOCAL_WORLD_ALIGNED frame Jacobians) and its acceleration ``ë = J_c a + γ_c`` with ``γ_c`` the
difference of the two frames' *classical* accelerations at a = 0. Several loops stack their rows.

:func:`close_loops` moves the free coordinates (the passive joints) of a configuration so that every
residual vanishes (Gauss-Newton, minimum-norm steps).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InvalidInput
from ._leg_spec import LegSpec


def loop_terms(leg: LegSpec, data, q: np.ndarray, v: np.ndarray | None = None, kinematics: bool = True):
    """(e (3m,), J_c (3m, nv), γ_c (3m,)) of the leg's loops at (q, v); m = number of loops.

    With ``kinematics`` False, ``forwardKinematics(q, v, 0)`` and ``computeJointJacobians`` must already
    have been run on ``data`` (the controller does it once per step).
    """
    import pinocchio as pin

    m = leg.model
    k = len(leg.loops)
    nv = m.nv
    if k == 0:
        return np.zeros(0), np.zeros((0, nv)), np.zeros(0)
    if v is None:
        v = np.zeros(nv)
    if kinematics:
        pin.forwardKinematics(m, data, q, v, np.zeros(nv))
        pin.computeJointJacobians(m, data)
    e = np.empty(3 * k)
    J = np.empty((3 * k, nv))
    g = np.empty(3 * k)
    lwa = pin.LOCAL_WORLD_ALIGNED
    for i, c in enumerate(leg.loops):
        pa = pin.updateFramePlacement(m, data, c.frame_a).translation
        pb = pin.updateFramePlacement(m, data, c.frame_b).translation
        e[3 * i:3 * i + 3] = pa - pb
        J[3 * i:3 * i + 3] = (pin.getFrameJacobian(m, data, c.frame_a, lwa)[:3]
                              - pin.getFrameJacobian(m, data, c.frame_b, lwa)[:3])
        g[3 * i:3 * i + 3] = (pin.getFrameClassicalAcceleration(m, data, c.frame_a, lwa).linear
                              - pin.getFrameClassicalAcceleration(m, data, c.frame_b, lwa).linear)
    return e, J, g


def loop_residual(leg: LegSpec, data, q: np.ndarray) -> float:
    """Largest loop-closure distance |p_a - p_b| over the leg's loops at q [m] (0 without loops)."""
    import pinocchio as pin

    if not leg.loops:
        return 0.0
    pin.framesForwardKinematics(leg.model, data, q)
    return max(float(np.linalg.norm(data.oMf[c.frame_a].translation - data.oMf[c.frame_b].translation))
               for c in leg.loops)


def passive_v(leg: LegSpec) -> np.ndarray:
    """Velocity indices of the passive joints (the coordinates a loop closure may move)."""
    return np.array([i for i, a in enumerate(leg.actuated_v) if not a], dtype=int)


def close_loops(leg: LegSpec, data, q: np.ndarray, free_v: Sequence[int] | np.ndarray | None = None,
                tol_m: float = 1e-10, iters: int = 40) -> np.ndarray | None:
    """``q`` with its free coordinates moved so every loop closes, or None.

    Default free coordinates: the passive joints with the springs held at their angle (an unloaded
    spring does not move), then, if that fails, the springs too. Gauss-Newton on the stacked residual
    with minimum-norm least-squares steps (redundant rows and a rod's free spin are harmless). None
    when it does not converge to ``tol_m``.
    """
    if not leg.loops:
        return np.array(q, dtype=float)
    if free_v is None:
        springs = {n for n, _ in leg.stiffness}
        pas = passive_v(leg)
        names = leg.joint_names
        rigid = np.array([i for i in pas if names[i].split("[")[0] not in springs], dtype=int)
        out = _close(leg, data, q, rigid, tol_m, iters) if len(rigid) < len(pas) else None
        return out if out is not None else _close(leg, data, q, pas, tol_m, iters)
    return _close(leg, data, q, np.asarray(free_v, dtype=int), tol_m, iters)


def _close(leg: LegSpec, data, q: np.ndarray, idx: np.ndarray, tol_m: float, iters: int) -> np.ndarray | None:
    if idx.size == 0:
        return None
    closed = gauss_newton_closure(leg, data, q, idx, tol_m, iters)
    return None if closed is None else closed[0]


def gauss_newton_closure(leg: LegSpec, data, q: np.ndarray, idx: np.ndarray, tol_m: float = 1e-10,
                         iters: int = 20) -> tuple[np.ndarray, np.ndarray] | None:
    """Close ``leg``'s loops by moving the velocity coordinates ``idx`` only, from configuration ``q``.

    Gauss-Newton on the loop residual (least squares on the columns ``idx`` of the loop Jacobian, steps
    capped at 0.5 to stay in the basin), at most ``iters`` steps.

    Returns:
        ``(q, J)``: the closed configuration and the loop Jacobian there (from the last residual check, no
        extra kinematics pass), or ``None`` when the residual is still above ``tol_m`` [m] after ``iters`` steps.
    """
    import pinocchio as pin

    m = leg.model
    q = np.array(q, dtype=float)
    for k in range(iters + 1):
        e, J, _ = loop_terms(leg, data, q)
        if not e.size or float(np.abs(e).max()) < tol_m:
            return q, J
        if k == iters or idx.size == 0:
            break
        dv = np.zeros(m.nv)
        dv[idx] = np.linalg.lstsq(J[:, idx], -e, rcond=None)[0]
        step = float(np.linalg.norm(dv))
        if step > 0.5:  # keep Gauss-Newton in its basin
            dv *= 0.5 / step
        q = pin.integrate(m, q, dv)
    return None


def require_closed(leg: LegSpec, data, q: np.ndarray, where: str, tol_m: float = 1e-6) -> None:
    """Raise InvalidInput naming the loop when a loop of ``leg`` is open by more than ``tol_m`` at ``q``."""
    import pinocchio as pin

    if not leg.loops:
        return
    pin.framesForwardKinematics(leg.model, data, q)
    for c in leg.loops:
        d = float(np.linalg.norm(data.oMf[c.frame_a].translation - data.oMf[c.frame_b].translation))
        if d > tol_m:
            raise InvalidInput(f"the loop {c.name} cannot close at {where} (open by {d * 1000:.2f} mm; "
                               f"the passive joints cannot reach it within their ranges)")
