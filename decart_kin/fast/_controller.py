"""Task-space inverse dynamics: one QP per control step over the joint accelerations, solved with proxsuite.

Decision variable: the joint accelerations ``a`` (nv,) [rad/s²]. Cost (TSID-style weighted tasks):

    w_f |J a + J̇v - a_foot*|² + w_o |J_ω a + J̇_ω v - α_foot*|² + w_p |a - a_post*|²

* foot position task: ``J`` the (3, nv) linear Jacobian of the foot point (LOCAL_WORLD_ALIGNED),
  ``J̇v`` the *classical* acceleration of the foot point at zero joint acceleration (the spatial
  acceleration's linear part misses ω × v), ``a_foot* = a_ref + Kp (p_ref - p) + Kd (v_ref - J v)``;
* foot orientation task (``foot_orientation_weight``; 0 disables it): the foot keeps its start
  orientation, ``α_foot* = Kp_o log3(R_ref Rᵀ) - Kd_o ω`` (world axes); without it nothing but the weak
  posture term governs the ankle joints, which the QP then whips around to use their reaction torques;
* posture regularisation ``a_post* = Kp_q (q_post - q) - Kd_q v`` toward the neutral (or start) pose.

Constraints:

* torque limits through the equations of motion: ``τ = M a + h`` with ``-τ_max <= τ <= τ_max``, i.e.
  ``-τ_max - h <= M a <= τ_max - h`` (M from ``crba`` in its WORLD convention: with mimic joints and
  a reused Data the LOCAL one accumulates stale terms in Pinocchio 4.1; h from ``nle``; with mimic joints nv counts the
  independent joints and τ is the generalized force of each, e.g. the leg-length motor's torque);
* velocity limits as acceleration bounds: ``(-v_max - v)/dt <= a <= (v_max - v)/dt`` (so that
  ``v + a dt`` is within the limits, matching the semi-implicit Euler step);
* joint position limits (``position_limits``): the next position stays in range,
  ``(q_min - q - v dt)/dt² <= a <= (q_max - q - v dt)/dt²``; with a finite ``position_brake_radps2`` the
  next velocity must also allow stopping before the range end (``|v_next| <= sqrt(2 a_brake gap)``).

When the bounds and the torque limits cannot hold together (braking would need more torque than the
motor has), the step is solved again with the torque limits only, and the step is counted as
``relaxed`` (torque limits are never relaxed).

:meth:`TaskSpaceQP.build` returns the problem as an inspectable :class:`QPProblem`; :meth:`TaskSpaceQP.solve`
solves it with a proxsuite dense QP object that is created once and warm-started with the previous step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._leg_spec import LegSpec
from ._params import FastParams

#: Stand-in for an infinite bound in proxsuite.
BIG = 1e20


@dataclass
class QPProblem:
    """One control step's QP: min ½ aᵀHa + gᵀa  s.t.  l <= C a <= u,  lb <= a <= ub, plus its ingredients.

    Attributes:
        H (nv, nv), g (nv,): cost. C (nv, nv) = M, l/u (nv,): torque rows. lb/ub (nv,): acceleration bounds.
        M (nv, nv) [kg·m²], h (nv,) [N·m]: mass matrix and nonlinear effects at (q, v).
        J (3, nv) [m]: foot linear Jacobian; drift (3,) [m/s²]: classical foot acceleration at a = 0.
        p_foot (3,) [m], v_foot (3,) [m/s]: foot position and velocity; a_foot_des (3,) [m/s²].
        J_rot (3, nv), drift_rot (3,) [rad/s²], alpha_foot_des (3,) [rad/s²]: the orientation task.
        q (nq,), v (nv,): the state the problem was built at.
        e_c (3m,) [m], J_c (r, nv), rhs_c (r,) [m/s²]: loop residual and the rank-reduced, Baumgarte-
            stabilised loop rows ``J_c a = rhs_c`` (constrained controller only; ``h`` is then h - τ_spring).
    """

    H: np.ndarray
    g: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    M: np.ndarray
    h: np.ndarray
    J: np.ndarray
    drift: np.ndarray
    p_foot: np.ndarray
    v_foot: np.ndarray
    a_foot_des: np.ndarray
    q: np.ndarray
    v: np.ndarray
    J_rot: np.ndarray | None = None
    drift_rot: np.ndarray | None = None
    alpha_foot_des: np.ndarray | None = None
    e_c: np.ndarray | None = None
    J_c: np.ndarray | None = None
    rhs_c: np.ndarray | None = None


@dataclass
class QPSolution:
    """The solved step: accelerations a (nv,) [rad/s²], torques τ = M a + h (nv,) [N·m], solver status.

    Attributes:
        relaxed: the acceleration bounds had to be dropped (torque limits kept).
        ok: proxsuite reported PROXQP_SOLVED.
        iterations: proxsuite iterations.
    """

    a: np.ndarray
    tau: np.ndarray
    relaxed: bool
    ok: bool
    iterations: int


def scaled_limits(values: np.ndarray, scale: float) -> np.ndarray:
    """Joint limits times ``scale``; a missing (<= 0 or non-finite) limit becomes ``BIG`` (no limit)."""
    out = np.asarray(values, dtype=float) * scale
    out = np.where((out <= 0) | ~np.isfinite(out), BIG, out)
    return np.minimum(out, BIG)


class TaskSpaceQP:
    """The per-step QP controller of a leg (preallocated; not thread-safe: one per trial runner)."""

    def __init__(self, leg: LegSpec, params: FastParams, q_posture: np.ndarray,
                 R_foot_ref: np.ndarray | None = None):
        """Set up from the arguments (see the class docstring)."""
        import pinocchio as pin
        from proxsuite import proxqp

        self.pin = pin
        self.leg = leg
        self.params = params
        m = leg.model
        self.model = m
        self.data = m.createData()
        self.nv = nv = m.nv
        self.fid = leg.foot_frame_id
        self.tau_max = scaled_limits(m.effortLimit, params.torque_limit_scale)
        self.v_max = scaled_limits(m.velocityLimit, params.velocity_limit_scale)
        self.q_min = np.where(np.isfinite(m.lowerPositionLimit), m.lowerPositionLimit, -BIG)
        self.q_max = np.where(np.isfinite(m.upperPositionLimit), m.upperPositionLimit, BIG)
        self.q_posture = np.array(q_posture, dtype=float)
        if R_foot_ref is None:
            pin.framesForwardKinematics(m, self.data, self.q_posture)
            R_foot_ref = self.data.oMf[self.fid].rotation
        self.R_ref = np.array(R_foot_ref, dtype=float)
        self.w_rot = params.foot_orientation_weight
        self.brake = math.isfinite(params.position_brake_radps2)
        self.vector_space = m.nq == m.nv
        self.zero_v = np.zeros(nv)
        self.eye = np.eye(nv)
        self._wp_eye = params.posture_weight * self.eye
        self._lwa = pin.LOCAL_WORLD_ALIGNED
        self._world = pin.Convention.WORLD
        self._solved = proxqp.QPSolverOutput.PROXQP_SOLVED
        self._qp = self._new_qp(proxqp, nv, box=True)
        self._qp_t = self._new_qp(proxqp, nv, box=False)
        self._init = False
        self._init_t = False
        self.big_box = np.full(nv, BIG)
        from scipy.linalg import lapack

        self._posv = lapack.dposv
        self.shortcut = params.qp_shortcut
        self.eps = 0.0

    def _new_qp(self, proxqp, n: int, box: bool, *, n_eq: int = 0, n_in: int | None = None,
                max_iter: int = 200):
        """A dense proxsuite QP with FAST's settings: n variables, n_eq equalities, n_in inequalities (default n).

        ``max_iter``: the steps take 2-10 iterations; infeasible ones are cut short.
        """
        qp = proxqp.dense.QP(n, n_eq, n if n_in is None else n_in, box)
        qp.settings.eps_abs = self.params.qp_eps_abs
        qp.settings.eps_rel = 0.0
        qp.settings.verbose = False
        qp.settings.max_iter = max_iter
        qp.settings.max_iter_in = 100
        qp.settings.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        return qp

    def _warm_solve(self, qp, warm: bool, *args) -> bool:
        """``qp.init(*args)`` on the first call (``warm`` False), else ``qp.update`` (warm start); solve; solved?"""
        if warm:
            qp.update(*args, update_preconditioner=False)
        else:
            qp.init(*args)
        qp.solve()
        return qp.results.info.status == self._solved

    def kinematics(self, q: np.ndarray, v: np.ndarray):
        """(p_foot (3,), v_foot (3,), J (3, nv), drift (3,)) at (q, v); drift = classical foot acceleration at a = 0.

        Also leaves the (6, nv) Jacobian in ``self.J6``, the angular drift in ``self.drift_rot`` and the
        foot rotation in ``self.R_foot`` (world frame, LOCAL_WORLD_ALIGNED axes).
        """
        pin, m, d = self.pin, self.model, self.data
        pin.forwardKinematics(m, d, q, v, self.zero_v)
        pin.computeJointJacobians(m, d)
        pin.updateFramePlacement(m, d, self.fid)
        J6 = pin.getFrameJacobian(m, d, self.fid, self._lwa)
        acc = pin.getFrameClassicalAcceleration(m, d, self.fid, self._lwa)
        self.J6 = J6
        self.drift_rot = acc.angular
        self.R_foot = d.oMf[self.fid].rotation
        J = J6[:3]
        p = d.oMf[self.fid].translation.copy()
        return p, J @ v, J, acc.linear

    def build(self, q: np.ndarray, v: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray,
              a_ref: np.ndarray, q_post: np.ndarray | None = None) -> QPProblem:
        """The QP of one control step at state (q, v) tracking (p_ref, v_ref, a_ref) (3,) each.

        ``q_post`` overrides the posture target of this step (default: the one given at construction).
        """
        pin, m, d, P = self.pin, self.model, self.data, self.params
        p, vf, J, drift = self.kinematics(q, v)
        M = pin.crba(m, d, q, self._world)  # LOCAL convention accumulates with mimic joints (Pinocchio 4.1)
        h = pin.nle(m, d, q, v)
        a_des = a_ref + P.foot_kp * (p_ref - p) + P.foot_kd * (v_ref - vf)
        qp_ref = self.q_posture if q_post is None else q_post
        dq = (qp_ref - q) if self.vector_space else pin.difference(m, q, qp_ref)
        a_post = P.posture_kp * dq - P.posture_kd * v
        wf, wp = P.foot_weight, P.posture_weight
        JT = J.T
        if wf == 1.0:  # the default: the same values with fewer array operations
            H = JT @ J
            H += self._wp_eye
            g = JT @ (drift - a_des)
            g -= wp * a_post
        else:
            H = wf * (JT @ J) + wp * self.eye
            g = -wf * (JT @ (a_des - drift)) - wp * a_post
        Jr = dr = al = None
        if self.w_rot > 0:
            Jr = self.J6[3:]
            dr = self.drift_rot
            al = P.foot_kp * pin.log3(self.R_ref @ self.R_foot.T) - P.foot_kd * (Jr @ v)
            H += self.w_rot * (Jr.T @ Jr)
            g -= self.w_rot * (Jr.T @ (al - dr))
        dt = P.dt_s
        lb = (-self.v_max - v) / dt
        ub = (self.v_max - v) / dt
        if P.position_limits and self.vector_space:
            # brake before a range end: v_next within ±sqrt(2 a_brake gap), and never cross it in one step
            vdt = v * dt
            dt2 = dt * dt
            lb = np.maximum(lb, (self.q_min - q - vdt) / dt2)
            ub = np.minimum(ub, (self.q_max - q - vdt) / dt2)
            if self.brake:
                two_a = 2.0 * P.position_brake_radps2
                lb = np.maximum(lb, (-np.sqrt(two_a * np.maximum(q - self.q_min, 0.0)) - v) / dt)
                ub = np.minimum(ub, (np.sqrt(two_a * np.maximum(self.q_max - q, 0.0)) - v) / dt)
        return QPProblem(H, g, M, -self.tau_max - h, self.tau_max - h, lb, ub, M, h, J, drift, p, vf, a_des, q, v,
                         Jr, dr, al)

    def solve(self, pb: QPProblem) -> QPSolution:
        """Solve ``pb``; falls back to the torque limits only if the bounds make it infeasible.

        With ``qp_shortcut`` the unconstrained minimiser (H is positive definite) is computed first by a
        Cholesky solve; when it satisfies every constraint it *is* the QP's solution and proxsuite is
        skipped. Otherwise proxsuite solves the QP, warm-started from its previous solution.
        """
        relaxed = False
        ok = False
        qp = self._qp
        if self.shortcut:
            x, info = self._posv(pb.H, -pb.g)[1:]
            if info == 0:
                tau = pb.M @ x + pb.h
                e = self.eps
                if e == 0.0:  # the same test with fewer array operations (|τ| <= τ_max ⇔ -τ_max <= τ <= τ_max)
                    inside = bool((np.abs(tau) <= self.tau_max).all() and (x >= pb.lb).all() and (x <= pb.ub).all())
                else:
                    inside = bool((tau >= -self.tau_max - e).all() and (tau <= self.tau_max + e).all()
                                  and (x >= pb.lb - e).all() and (x <= pb.ub + e).all())
                if inside:
                    return QPSolution(x, tau, False, True, 0)
        if (pb.lb <= pb.ub).all():
            ok = self._warm_solve(qp, self._init, pb.H, pb.g, None, None, pb.C, pb.l, pb.u, pb.lb, pb.ub)
            self._init = True
        if not ok:
            relaxed = True
            qp = self._qp_t
            ok = self._warm_solve(qp, self._init_t, pb.H, pb.g, None, None, pb.C, pb.l, pb.u)
            self._init_t = True
        a = qp.results.x.copy()
        tau = pb.M @ a + pb.h
        return QPSolution(a, tau, relaxed, ok, int(qp.results.info.iter))
