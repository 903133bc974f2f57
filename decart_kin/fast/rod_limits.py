"""``ankle_limits=rods``: DecARt's ankle limited by its two ankle motors through the rod linkage.

The ankle motors sit on the hip link; the rods carry their motion across the knee (DECART.md §4,
:mod:`decart_kin.rods`). With the motor angles ``m = (m_a, m_b)`` and the rod Jacobian at the current
pose (:func:`decart_kin.rods.rod_jacobian`), ``ṁ = J_a (roll̇, pitcḣ) + J_k leg_lengtḣ``, virtual power
gives the joint torques the motors produce: ``τ_(roll, pitch) = J_aᵀ τ_m`` and ``J_kᵀ τ_m`` on the
leg-length joint, whose own motor supplies the rest. So the motor torques are a pose-dependent linear
map of the joint torques τ = M a + h::

    τ_m = J_a⁻ᵀ τ_(roll, pitch),      τ_leg_length_motor = τ_leg_length - J_kᵀ τ_m,

and the QP's torque rows for (leg_length, roll, pitch) become the motor box on these (a polytope in
joint-torque space that changes with the pose), plus two rows for the ankle motor speeds
``|J_a (roll̇, pitcḣ)' + J_k leg_lengtḣ'| <= v_max`` at the next step. The ankle joints' own
joint-level torque and speed limits no longer apply. The simulation clips the *motor* torques to their
box and maps them back. When an ankle motor saturates, the result names the motor and the rod set
(front or rear, thigh stage) that carries its load at that moment.
"""

from __future__ import annotations

import numpy as np

from ..design import Design
from ..errors import InvalidInput
from ._controller import BIG, QPProblem, QPSolution, TaskSpaceQP
from ._leg_spec import LegSpec
from ._params import FastParams

ANKLE_MOTORS = ("ankle_motor_a", "ankle_motor_b")
LEG_LENGTH_MOTOR = "leg_length_motor"


class RodTaskSpaceQP(TaskSpaceQP):
    """The plain QP with the (leg_length, roll, pitch) torque rows replaced by motor rows (module docstring)."""

    def __init__(self, leg: LegSpec, params: FastParams, q_posture: np.ndarray,
                 R_foot_ref: np.ndarray | None = None):
        """Set up from the arguments (see the class docstring)."""
        super().__init__(leg, params, q_posture, R_foot_ref)
        from proxsuite import proxqp

        design = leg.design
        if not isinstance(design, Design) or getattr(design, "rods", None) is None:
            raise InvalidInput(f"ankle_limits=rods needs the DecARt leg of a design with a [rods] section; "
                               f"{leg.name} has none (choices: ankle_limits=joint)")
        names = list(leg.joint_names)
        try:
            self.i_ll, self.i_r, self.i_p = (names.index(n) for n in ("leg_length", "ankle_roll", "ankle_pitch"))
        except ValueError:
            raise InvalidInput(f"ankle_limits=rods: {leg.name} lacks leg_length/ankle_roll/ankle_pitch") from None
        m = self.model
        self.iq = [m.joints[m.getJointId(n)].idx_q for n in ("leg_length", "ankle_roll", "ankle_pitch")]
        self.design: Design = design
        motors = design.motors
        ts, vs = params.torque_limit_scale, params.velocity_limit_scale
        self.mu_max = np.array([motors[LEG_LENGTH_MOTOR].effort * ts, motors[ANKLE_MOTORS[0]].effort * ts,
                                motors[ANKLE_MOTORS[1]].effort * ts])
        self.mv_max = np.array([motors[n].velocity * vs for n in ANKLE_MOTORS])
        self.mu_max = np.where(np.isfinite(self.mu_max), self.mu_max, BIG)
        self.mv_max = np.where(np.isfinite(self.mv_max), self.mv_max, BIG)
        for i in (self.i_ll, self.i_r, self.i_p):
            self.tau_max[i] = BIG  # joint-level limits replaced by the motor rows
        for i in (self.i_r, self.i_p):
            self.v_max[i] = BIG
        self.lim = self.tau_max.copy()
        self.lim[[self.i_ll, self.i_r, self.i_p]] = self.mu_max
        self._rqp = self._new_qp(proxqp, self.nv, True, n_in=self.nv + 2)
        self._rqp_t = self._new_qp(proxqp, self.nv, False)
        self._rinit = [False, False]
        from ..rods import working_range

        wr = working_range(design)
        self.range = [wr["leg_length"], wr["ankle_roll"], wr["ankle_pitch"]]

    def pose(self, q: np.ndarray) -> tuple[float, float, float]:
        """(leg_length, ankle_roll, ankle_pitch) of q, clamped into the range the rods serve.

        A trial may overshoot a joint range by a few mrad (steps whose bounds were relaxed); the rods are
        then evaluated at the nearest pose they serve.
        """
        ll, r, p = (min(max(float(q[i]), lo), hi) for i, (lo, hi) in zip(self.iq, self.range, strict=True))
        return ll, r, p

    def motor_map(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(T (nv, nv), Jm (2, nv)) at q: motor-space torques ``T τ``, ankle motor speeds ``Jm v``."""
        from ..rods import rod_jacobian

        ll, r, p = self.pose(q)
        J = rod_jacobian(self.design, ll, r, p)
        Ja = np.asarray(J.motor_per_ankle, float)  # rows motors, columns (roll, pitch)
        Jk = np.asarray(J.motor_per_knee, float)
        JaiT = np.linalg.inv(Ja).T
        nv = self.nv
        T = np.eye(nv)
        a, b = self.i_r, self.i_p
        T[np.ix_([a, b], [a, b])] = JaiT  # rows: motor a, motor b (stored at the roll, pitch indices)
        T[self.i_ll, [a, b]] = -(Jk @ JaiT)
        Jm = np.zeros((2, nv))
        Jm[:, [a, b]] = Ja
        Jm[:, self.i_ll] = Jk
        return T, Jm

    def build(self, q: np.ndarray, v: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray,
              a_ref: np.ndarray, q_post: np.ndarray | None = None) -> QPProblem:
        """The plain step with motor rows: ``C = [T M; Jm dt]``, ``l/u = [±τ_m,max - T h; ±v_m,max - Jm v]``."""
        pb = super().build(q, v, p_ref, v_ref, a_ref, q_post)
        T, Jm = self.motor_map(q)
        dt = self.params.dt_s
        Th = T @ pb.h
        Jv = Jm @ v
        pb.C = np.vstack([T @ pb.M, Jm * dt])
        pb.l = np.concatenate([-self.lim - Th, -self.mv_max - Jv])
        pb.u = np.concatenate([self.lim - Th, self.mv_max - Jv])
        pb.T_rods, pb.Jm_rods = T, Jm  # type: ignore[attr-defined]
        return pb

    def solve(self, pb: QPProblem) -> QPSolution:
        """Unconstrained minimiser when it meets every row, else proxsuite (fallback: the torque rows only)."""
        relaxed = False
        ok = False
        if self.shortcut:
            x, info = self._posv(pb.H, -pb.g)[1:]
            if info == 0:
                cx = pb.C @ x
                if (cx >= pb.l).all() and (cx <= pb.u).all() and (x >= pb.lb).all() and (x <= pb.ub).all():
                    return QPSolution(x, pb.M @ x + pb.h, False, True, 0)
        qp = self._rqp
        if (pb.lb <= pb.ub).all():
            ok = self._warm_solve(qp, self._rinit[0], pb.H, pb.g, None, None, pb.C, pb.l, pb.u, pb.lb, pb.ub)
            self._rinit[0] = True
        if not ok:
            relaxed = True
            qp = self._rqp_t
            n = self.nv
            ok = self._warm_solve(qp, self._rinit[1], pb.H, pb.g, None, None, pb.C[:n], pb.l[:n], pb.u[:n])
            self._rinit[1] = True
        a = qp.results.x.copy()
        return QPSolution(a, pb.M @ a + pb.h, relaxed, ok, int(qp.results.info.iter))

    def clip(self, tau: np.ndarray, pb: QPProblem) -> tuple[np.ndarray, np.ndarray]:
        """(joint torques, motor-space torques) with the motor torques clipped to their box."""
        T = pb.T_rods  # type: ignore[attr-defined]
        mu = np.clip(T @ tau, -self.lim, self.lim)
        return np.linalg.solve(T, mu), mu

    def rod_set(self, q: np.ndarray, motor: str) -> str:
        """``front``/``rear``: the thigh-stage rod set carrying ``motor``'s load at pose q."""
        from ..rods import solve_rods

        ll, r, p = self.pose(q)
        st = solve_rods(self.design, ll, r, p)
        return str(np.asarray(st.active_set("thigh"))[ANKLE_MOTORS.index(motor)])
