"""FAST of a leg with free springs (``springs=compliant``, Cassie): springs in the physics, a motor-side controller.

**Physics** (the simulation the verdict is read from): the leg with its spring joints free, their MJCF
stiffness and damping as passive torques (:mod:`~decart_kin.fast.equilibrium`), the loops closed by the
KKT step of :mod:`~decart_kin.fast.constrained` (springs implicit), starting at rest under gravity.
The pass test reads the *true* foot (the compliant model's foot frame), with the same bounds as for
every other leg.

**Controller**: the same QP (foot task, posture, limits, loop rows; :class:`LoopTaskSpaceQP`) on the
leg's ``rigid_twin`` (springs locked at rest), fed the *motor-side* state: the actuated joints' angles
and speeds, the passive joints placed by closing the rigid twin's loops from them (Gauss-Newton from
the previous step) and their speeds from ``J_c v = 0``. Its torques drive the actuated joints of the
compliant leg. This is how a series-elastic leg is swung (the springs are stiff: 1500 and 1250 N·m/rad
on Cassie); it is the one controller choice that differs, and it is forced by two measurements:

* a QP with the springs free in its own dynamics cannot act on the foot at the acceleration level: the
  spring hinges pass no angular acceleration, so at Cassie's start the map from the feasible
  accelerations to the foot acceleration has singular values 0.99, 0.017 and 0.0076 (only the lateral
  direction is stiff); the QP reaches a fraction of the foot acceleration asked and no duration up to
  2 s passes, even from the static equilibrium;
* the rigid controller fed the true (spring-side) foot state is non-collocated feedback on a flexible
  leg: the springs ring up and a 2 s swing fails at t = 0.13 s (foot velocity error 20 m/s).
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput
from ._controller import QPProblem, QPSolution
from ._geometry import SwingGeometry, geometry_for
from ._leg_spec import LegSpec
from ._params import FastParams
from ._simulate import PostureTarget
from .constrained import LoopTaskSpaceQP, LoopTrialRunner, constrained_step
from .loops import gauss_newton_closure, passive_v


class MotorSideQP:
    """The rigid twin's QP fed the motor-side state of the compliant leg (see the module docstring).

    Exposes what :class:`~decart_kin.fast.TrialRunner` reads of a controller (limits,
    ``kinematics`` of the true foot, ``build``, ``solve``) in the compliant leg's coordinates.
    """

    def __init__(self, leg: LegSpec, geometry: SwingGeometry, twin: LegSpec, twin_geometry: SwingGeometry,
                 params: FastParams, q_posture: np.ndarray, R_foot_ref: np.ndarray | None):
        """Set up from the arguments (``q_posture`` in the twin's coordinates)."""
        self.leg, self.twin, self.params = leg, twin, params
        self.inner = LoopTaskSpaceQP(twin, params, q_posture, R_foot_ref, q_rank=twin_geometry.q_start)
        # the physics (its loop rank at the start pose, as the loop runner's)
        self.plant = LoopTaskSpaceQP(leg, params, leg.neutral_q, R_foot_ref, q_rank=geometry.q_start)
        self.model, self.data = self.plant.model, self.plant.data
        self.zero_v = self.plant.zero_v
        self.tau_max, self.v_max = self.plant.tau_max, self.plant.v_max
        self.q_min, self.q_max = self.plant.q_min, self.plant.q_max
        self._twin_data = twin.model.createData()
        m, tm = leg.model, twin.model
        act = np.array(twin.actuated_v, dtype=bool)
        self._pas = passive_v(twin)
        self._act = np.nonzero(act)[0]
        rows: list[tuple[int, int, int, int]] = []  # (twin idx_q, plant idx_q, twin idx_v, plant idx_v)
        for j in range(1, tm.njoints):
            a, b = tm.joints[j], m.joints[m.getJointId(tm.names[j])]
            if a.nv == 1 and act[a.idx_v]:
                rows.append((a.idx_q, b.idx_q, a.idx_v, b.idx_v))
        self._map = np.array(rows, dtype=int).reshape(-1, 4)
        self._q_start = np.array(twin_geometry.q_start, dtype=float)
        self._q_twin = self._q_start.copy()  # the last motor-side pose (the closure's first guess)
        self.plant_terms: tuple | None = None  # (problem, M_eff, h_eff, J_r, rhs_r) of the physics at build's state

    def reset(self) -> None:
        """Start a trial: fresh solver warm start, the twin's closure from its start pose."""
        self.inner.reset()
        self._q_twin = self._q_start.copy()

    def motor_side(self, q: np.ndarray, v: np.ndarray, q_guess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The twin's (q, v) from the actuated joints of the compliant state (q, v), loops closed."""
        mp = self._map
        qt = np.array(q_guess, dtype=float)
        qt[mp[:, 0]] = q[mp[:, 1]]
        qc, J = self._close(qt)
        vt = np.zeros(self.twin.model.nv)
        vt[mp[:, 2]] = v[mp[:, 3]]
        if J.shape[0]:
            vt[self._pas] = np.linalg.lstsq(J[:, self._pas], -J[:, self._act] @ vt[self._act], rcond=None)[0]
        return qc, vt

    def _close(self, q: np.ndarray, tol_m: float = 1e-10, iters: int = 20) -> tuple[np.ndarray, np.ndarray]:
        """The twin's loops closed by its passive joints from ``q``, and the loop Jacobian there.

        :func:`~decart_kin.fast.loops.close_loops`'s Gauss-Newton; the Jacobian comes from the last residual
        check, not from another kinematics pass.
        """
        closed = gauss_newton_closure(self.twin, self._twin_data, q, self._pas, tol_m, iters)
        if closed is not None:
            return closed
        raise InvalidInput(f"the loops of {self.twin.name}'s motor-side model cannot close at the current motor "
                           f"angles")

    def kinematics(self, q: np.ndarray, v: np.ndarray):
        """The true foot of the compliant leg: (p (3,), v (3,), J (3, nv), drift (3,))."""
        return self.plant.kinematics(q, v)

    def build(self, q: np.ndarray, v: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray,
              a_ref: np.ndarray, q_post: np.ndarray | None = None) -> QPProblem:
        """The twin's problem at the motor-side state; ``p_foot``/``v_foot`` are the true foot's."""
        qt, vt = self.motor_side(q, v, self._q_twin)
        self._q_twin = qt
        pb = self.inner.build(qt, vt, p_ref, v_ref, a_ref, q_post)
        p, vf, _, _ = self.plant.kinematics(q, v)
        pb.p_foot, pb.v_foot = p, vf
        # the physics' loop rows and dynamics at this state, while its kinematics are fresh (the step reuses them)
        _, Jr, rhs, _ = self.plant.constraint_rows(q, v)
        M, h = self.plant.dynamics(q, v, self.params.dt_s / self.params.sim_substeps)
        self.plant_terms = (pb, M, h, Jr, rhs)
        return pb

    def solve(self, pb: QPProblem) -> QPSolution:
        """Solve the twin's QP; the torques mapped onto the compliant leg (zero on every passive joint)."""
        sol = self.inner.solve(pb)
        tau = np.zeros(self.leg.model.nv)
        tau[self._map[:, 3]] = sol.tau[self._map[:, 2]]
        return QPSolution(sol.a, tau, sol.relaxed, sol.ok, sol.iterations)


class CompliantTrialRunner(LoopTrialRunner):
    """Trial runner of a leg with free springs: compliant physics, motor-side controller on the rigid twin."""

    def __init__(self, leg: LegSpec, geometry: SwingGeometry, params: FastParams):
        """Set up from the arguments (``leg.rigid_twin`` must be set)."""
        if leg.rigid_twin is None:
            raise ValueError("CompliantTrialRunner needs a leg with free springs and its rigid_twin")
        self.twin_geometry = geometry_for(leg.rigid_twin, params)
        super().__init__(leg, geometry, params)

    def _controller(self, leg: LegSpec, params: FastParams, q_posture: np.ndarray, R_foot_ref):
        twin = leg.rigid_twin
        if twin is None:  # pragma: no cover - checked in __init__
            raise ValueError("no rigid twin")
        self._refuse_rods(leg, params)
        self.posture = PostureTarget(twin, self.twin_geometry, params)  # in the twin's coordinates
        return MotorSideQP(leg, self.geometry, twin, self.twin_geometry, params, self.posture.base,
                           self.twin_geometry.R_foot_ref)

    def advance(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, pb) -> tuple[np.ndarray, np.ndarray]:
        """Constrained forward dynamics of the compliant leg (its own M, h, springs and loop rows)."""
        P = self.params
        sub = P.sim_substeps
        terms = self.ctrl.plant_terms
        for i in range(sub):
            if i == 0 and terms is not None and terms[0] is pb:  # the terms build computed at this state
                q, v, _, _ = constrained_step(self.ctrl.plant, q, v, tau, P.dt_s / sub, terms[1], terms[2],
                                              (terms[3], terms[4]))
            else:
                q, v, _, _ = constrained_step(self.ctrl.plant, q, v, tau, P.dt_s / sub)
        return self._after_step(q, v)
