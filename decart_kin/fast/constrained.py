"""FAST on a leg with closed loops and passive joints (Cassie): the constrained QP and the KKT simulation.

Equations of motion with the loop constraints (``J_c``, ``γ_c`` of :mod:`~decart_kin.fast.loops`)::

    M a + h - τ_spring = τ + J_cᵀ λ,        τ_i = 0 for a passive joint i,

``λ`` the loop forces [N] and ``τ_spring = -K (q - q_rest) - C q̇`` the springs of ``springs=compliant``
(taken implicitly, at the end of each step: :meth:`LoopTaskSpaceQP.dynamics`).

**Controller** (one QP per step; decision variables ``x = (a, λ)``): the cost is the plain controller's
(foot task, posture regularisation; :mod:`~decart_kin.fast._controller`) plus ``w_λ |λ|²``
(``w_λ = 1e-12``, only to make the QP strictly convex), subject to

* loop rows, Baumgarte-stabilised: ``J_c a + γ_c = -K_p e - K_d ė`` (``e`` the loop residual, ``ė = J_c v``,
  ``loop_kp``, ``loop_kd``);
* passive rows: ``S_p (M a + h - τ_spring - J_cᵀ λ) = 0``;
* torque limits on the actuated joints only: ``-τ_max <= S_a (M a + h - τ_spring - J_cᵀ λ) <= τ_max``;
* the plain controller's velocity and position bounds on ``a`` (position bounds on 1-DoF joints).

With ``qp_shortcut`` the equality-constrained minimiser is computed first (one KKT solve); when it
meets every inequality it is the QP's solution and proxsuite is skipped (as the plain controller's
unconstrained shortcut).

Redundant loop rows (a planar 4-bar closed by a 3D point constraint has one) are removed every step:
the rows become ``U_rᵀ J_c`` for the ``r`` leading left singular vectors of ``J_c`` (``r`` its rank at the
start pose), so the constraint forces are unique.

**Simulation** (constrained forward dynamics, semi-implicit Euler at ``dt_s``): with the commanded
torque held (clipped to the limits; zero on passive joints), the KKT system
``[M  -J_cᵀ; J_c  0] (a, λ) = (τ - h + τ_spring, -γ_c - K_p e - K_d ė)`` is solved through its Schur
complement (``J_c M⁻¹ J_cᵀ``, positive definite after the row reduction), then ``v ← v + a dt``,
``q ← q ⊕ v dt``. The loop residual ``|e|`` is tracked at every step (``max_loop_residual_m``).
"""

from __future__ import annotations

import numpy as np

from ._controller import BIG, QPProblem, QPSolution, TaskSpaceQP
from ._geometry import SwingGeometry
from ._leg_spec import LegSpec
from ._params import FastParams
from ._simulate import Cancel, TrialResult, TrialRunner
from .equilibrium import spring_index
from .loops import loop_residual, loop_terms

#: Weight of |λ|² in the constrained QP (strict convexity only).
LAMBDA_WEIGHT = 1e-12
#: A joint speed beyond this [rad/s] (or a non-finite state) ends a trial as diverged.
DIVERGED_RADPS = 1e4


class LoopTaskSpaceQP(TaskSpaceQP):
    """The constrained per-step QP over ``(a, λ)`` (see the module docstring)."""

    def __init__(self, leg: LegSpec, params: FastParams, q_posture: np.ndarray,
                 R_foot_ref: np.ndarray | None = None, q_rank: np.ndarray | None = None):
        """Set up from the arguments (see the class docstring)."""
        super().__init__(leg, params, q_posture, R_foot_ref)
        from proxsuite import proxqp

        m = self.model
        nv = self.nv
        self.act = np.array(leg.actuated_v, dtype=bool)
        self.pas_idx = np.nonzero(~self.act)[0]
        self.act_idx = np.nonzero(self.act)[0]
        self.tau_max = np.where(self.act, self.tau_max, BIG)
        self.springs = spring_index(leg)  # (idx_q, idx_v, k, rest, c) of the free springs
        q_r = leg.neutral_q if q_rank is None else q_rank
        _, Jc, _ = loop_terms(leg, self.data, q_r)
        sv = np.linalg.svd(Jc, compute_uv=False) if Jc.size else np.zeros(0)
        self.rank = int(np.sum(sv > 1e-8 * max(1.0, float(sv.max()) if sv.size else 1.0)))
        self.n_x = nv + self.rank
        self.n_eq = self.rank + len(self.pas_idx)
        self.n_in = len(self.act_idx)
        self.rev = np.array([m.joints[j].nq == 1 and m.joints[j].nv == 1 for j in range(1, m.njoints)
                             for _ in range(m.joints[j].nv)], dtype=bool)
        self.rev_q = np.array([m.joints[j].idx_q for j in range(1, m.njoints) for _ in range(m.joints[j].nv)])
        self._cqp, self._cqp_t = (self._new_qp(proxqp, self.n_x, box, n_eq=self.n_eq, n_in=self.n_in, max_iter=500)
                                  for box in (True, False))
        self._cinit = [False, False]

    def reset(self) -> None:
        """Start a trial: a fresh proxsuite start (no warm start from the previous trial's last step)."""
        self._cinit = [False, False]

    def dynamics(self, q: np.ndarray, v: np.ndarray, dt: float, M: np.ndarray | None = None,
                 h: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(M_eff, h_eff) of ``M_eff a + h_eff = τ + J_cᵀ λ`` over a step ``dt`` with implicit springs.

        The spring torque is taken at the end of the step, ``-K (q + dt (v + a dt) - rest) - C (v + a dt)``,
        so ``M_eff = M + dt² K + dt C`` and ``h_eff = h + K (q - rest) + dt K v + C v``: unconditionally stable for
        Cassie's stiff, light heel spring (ω ≈ 2500 rad/s, beyond explicit 1 ms steps). Without
        springs, (M, h). ``M``, ``h`` (``crba``, ``nle`` at (q, v)) may be passed when computed.
        """
        import pinocchio as pin

        m, d = self.model, self.data
        if M is None:
            M = pin.crba(m, d, q, pin.Convention.WORLD)
        if h is None:
            h = pin.nle(m, d, q, v)
        if not self.springs:
            return M, h
        M = np.array(M, dtype=float)
        h = np.array(h, dtype=float)
        for iq, iv, k, rest, c in self.springs:
            M[iv, iv] += dt * dt * k + dt * c
            h[iv] += k * (q[iq] - rest) + dt * k * v[iv] + c * v[iv]
        return M, h

    def constraint_rows(self, q: np.ndarray, v: np.ndarray):
        """(e (3m,), J_r (r, nv), rhs_r (r,), U_r (3m, r)): the rank-reduced Baumgarte loop rows at (q, v).

        Needs ``forwardKinematics(q, v, 0)`` and ``computeJointJacobians`` on ``self.data`` (``kinematics``).
        """
        P = self.params
        e, Jc, gam = loop_terms(self.leg, self.data, q, v, kinematics=False)
        if self.rank == 0:
            return e, np.zeros((0, self.nv)), np.zeros(0), np.zeros((len(e), 0))
        rhs = -gam - P.loop_kp * e - P.loop_kd * (Jc @ v)
        U = np.linalg.svd(Jc, full_matrices=False)[0][:, : self.rank]
        return e, U.T @ Jc, U.T @ rhs, U

    def build(self, q: np.ndarray, v: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray,
              a_ref: np.ndarray, q_post: np.ndarray | None = None) -> QPProblem:
        """The plain step's cost and bounds, plus the loop rows; ``h`` is ``h - τ_spring``."""
        pb = super().build(q, v, p_ref, v_ref, a_ref, q_post)
        pb.M, pb.h = self.dynamics(q, v, self.params.dt_s, pb.M, pb.h)
        pb.C = pb.M
        e, Jr, rhs, _ = self.constraint_rows(q, v)
        pb.e_c, pb.J_c, pb.rhs_c = e, Jr, rhs
        if self.params.position_limits and not self.vector_space:
            dt = self.params.dt_s
            qi = q[self.rev_q]
            lo = np.where(self.rev, (self.q_min[self.rev_q] - qi - v * dt) / (dt * dt), -BIG)
            hi = np.where(self.rev, (self.q_max[self.rev_q] - qi - v * dt) / (dt * dt), BIG)
            pb.lb = np.maximum(pb.lb, lo)
            pb.ub = np.minimum(pb.ub, hi)
        return pb

    def solve(self, pb: QPProblem) -> QPSolution:
        """Solve the constrained QP; the torque τ = M a + h - J_rᵀ λ (zero on passive joints)."""
        nv, r = self.nv, self.rank
        n = self.n_x
        H = np.zeros((n, n))
        H[:nv, :nv] = pb.H
        H[nv:, nv:] = LAMBDA_WEIGHT * np.eye(r)
        g = np.concatenate([pb.g, np.zeros(r)])
        Jr, rhs_c = pb.J_c, pb.rhs_c
        if Jr is None or rhs_c is None:
            raise ValueError("LoopTaskSpaceQP.solve needs a problem from LoopTaskSpaceQP.build")
        T = np.hstack([pb.M, -Jr.T])  # τ = T x + h (h here is h - τ_spring)
        A = np.vstack([np.hstack([Jr, np.zeros((r, r))]), T[self.pas_idx]])
        b = np.concatenate([rhs_c, -pb.h[self.pas_idx]])
        C = T[self.act_idx]
        tmax = self.tau_max[self.act_idx]
        hl = pb.h[self.act_idx]
        lb = np.concatenate([pb.lb, np.full(r, -BIG)])
        ub = np.concatenate([pb.ub, np.full(r, BIG)])
        relaxed = False
        ok = False
        x = np.zeros(n)
        iters = 0
        if self.shortcut:  # the equality-constrained minimiser (KKT); when it meets every inequality it is the QP's
            ne = A.shape[0]
            K = np.zeros((n + ne, n + ne))
            K[:n, :n] = H
            K[:n, n:] = A.T
            K[n:, :n] = A
            try:
                xs = np.linalg.solve(K, np.concatenate([-g, b]))[:n]
            except np.linalg.LinAlgError:
                xs = None
            if xs is not None and np.all(np.isfinite(xs)):
                cx = C @ xs
                if ((cx >= -tmax - hl).all() and (cx <= tmax - hl).all() and (xs >= lb).all() and (xs <= ub).all()
                        and (ne == 0 or np.abs(A @ xs - b).max() <= 1e-8 * (1.0 + np.abs(b).max()))):
                    return self._solution(pb, xs, Jr, False, True, 0)
        if (pb.lb <= pb.ub).all():
            qp = self._cqp
            ok = self._warm_solve(qp, self._cinit[0], H, g, A, b, C, -tmax - hl, tmax - hl, lb, ub)
            self._cinit[0] = True
            x, iters = qp.results.x.copy(), int(qp.results.info.iter)
        if not ok:
            relaxed = True
            qp = self._cqp_t
            ok = self._warm_solve(qp, self._cinit[1], H, g, A, b, C, -tmax - hl, tmax - hl)
            self._cinit[1] = True
            x, iters = qp.results.x.copy(), int(qp.results.info.iter)
        return self._solution(pb, x, Jr, relaxed, ok, iters)

    def _solution(self, pb: QPProblem, x: np.ndarray, Jr: np.ndarray, relaxed: bool, ok: bool,
                  iters: int) -> QPSolution:
        nv = self.nv
        a = x[:nv]
        lam = x[nv:]
        tau = pb.M @ a + pb.h - Jr.T @ lam
        tau[self.pas_idx] = 0.0
        sol = QPSolution(a, tau, relaxed, ok, iters)
        sol.lam = lam  # type: ignore[attr-defined]
        return sol


def constrained_step(ctrl: LoopTaskSpaceQP, q: np.ndarray, v: np.ndarray, tau: np.ndarray, dt: float,
                     M: np.ndarray | None = None, h: np.ndarray | None = None,
                     rows: tuple[np.ndarray, np.ndarray] | None = None):
    """(q', v', a, λ): one semi-implicit Euler step of the constrained forward dynamics.

    ``M``, ``h``: the step's (M_eff, h_eff) of :meth:`LoopTaskSpaceQP.dynamics` when already computed
    (the controller's, for the same ``dt``); ``rows``: the loop rows (J_r, rhs_r) at (q, v) likewise.
    """
    import pinocchio as pin

    m, d = ctrl.model, ctrl.data
    if M is None or h is None:
        M, h = ctrl.dynamics(q, v, dt)
    if rows is None:
        pin.forwardKinematics(m, d, q, v, ctrl.zero_v)
        pin.computeJointJacobians(m, d)
        _, Jr, rhs, _ = ctrl.constraint_rows(q, v)
    else:
        Jr, rhs = rows
    L = np.linalg.cholesky(M)
    a0 = np.linalg.solve(L.T, np.linalg.solve(L, tau - h))
    if Jr.shape[0]:
        MiJt = np.linalg.solve(L.T, np.linalg.solve(L, Jr.T))
        lam = np.linalg.solve(Jr @ MiJt, rhs - Jr @ a0)
        a = a0 + MiJt @ lam
    else:
        lam = np.zeros(0)
        a = a0
    v = v + a * dt
    q = pin.integrate(m, q, v * dt)
    return q, v, a, lam


class LoopTrialRunner(TrialRunner):
    """Trial runner of a leg with loops or passive joints: the constrained QP and KKT simulation."""

    def __init__(self, leg: LegSpec, geometry: SwingGeometry, params: FastParams):
        """Set up from the arguments (see the class docstring)."""
        super().__init__(leg, geometry, params)
        self.constrained = True
        self._data = leg.model.createData()

    def _controller(self, leg: LegSpec, params: FastParams, q_posture: np.ndarray, R_foot_ref):
        self._refuse_rods(leg, params)
        return LoopTaskSpaceQP(leg, params, q_posture, R_foot_ref, q_rank=self.geometry.q_start)

    def advance(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, pb) -> tuple[np.ndarray, np.ndarray]:
        """Constrained forward dynamics over one control step (``sim_substeps`` sub-steps)."""
        P = self.params
        sub = P.sim_substeps
        h_dt = P.dt_s / sub
        for i in range(sub):
            first = i == 0 and sub == 1
            q, v, _, _ = constrained_step(self.ctrl, q, v, tau, h_dt, pb.M if first else None,
                                          pb.h if first else None, (pb.J_c, pb.rhs_c) if first else None)
        return self._after_step(q, v)

    @staticmethod
    def _refuse_rods(leg: LegSpec, params: FastParams) -> None:
        """InvalidInput for ``ankle_limits=rods``: a leg with loops of its own has no DecARt rod linkage."""
        if params.ankle_limits == "rods":
            from ..errors import InvalidInput

            raise InvalidInput(f"ankle_limits=rods needs the DecARt leg of a design (its rod linkage); {leg.name} "
                               f"has loops of its own; choices: ankle_limits=joint")

    def _after_step(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) after a control step: marks the trial diverged, else tracks the largest loop residual."""
        if not (np.all(np.isfinite(q)) and float(np.abs(v).max()) < DIVERGED_RADPS):
            self.diverged = True
            return q, v
        if self.leg.loops:
            self.loop_residual = max(self.loop_residual, loop_residual(self.leg, self._data, q))
        return q, v

    def run(self, duration_s: float, cancel: Cancel = None) -> TrialResult:
        """Simulate and judge one swing (see :class:`~decart_kin.fast.TrialRunner`)."""
        self.loop_residual = loop_residual(self.leg, self._data, self.geometry.q_start) if self.leg.loops else 0.0
        self.diverged = False
        # a fresh proxsuite start per trial: its warm start must not carry one trial's history into the
        # next (the verdict of a duration would depend on which trials ran before; the scan found it)
        self.ctrl.reset()
        res = super().run(duration_s, cancel)
        if not self.leg.loops:
            return res
        import dataclasses

        return dataclasses.replace(res, max_loop_residual_m=float(self.loop_residual))

