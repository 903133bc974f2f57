"""Whole-body control: one task-space inverse-dynamics QP per control step (Pinocchio + proxsuite).

Decision variables ``x = (a, f)``: the generalized accelerations ``a`` (nv = 6 + n joints) and a
world-frame force ``f_k`` (3,) at each of the 4 sole corners of each stance foot.

Equalities:

* the floating-base rows of the dynamics ``M[:6] a + h[:6] = Σ J_kᵀ[:6] f_k`` (the base is unactuated);
* each stance sole does not accelerate: ``J_foot a + J̇_foot v = -K_c J_foot v`` (6 rows per foot;
  ``K_c`` damps what sliding velocity the plant shows).

Inequalities:

* linearised friction pyramids per corner, inscribed in the cone: ``|f_x|, |f_y| <= μ/√2 f_z``;
* ``f_z >= 0`` at every corner (so the centre of pressure stays in the sole's polygon) and a bound on
  each foot's total normal force (``fz_max``, used to unload a foot before it lifts);
* the motors' torque limits, ``|A(q) τ| <= τ_max``, where ``τ = M[6:] a + h[6:] - Σ J_kᵀ[6:] f_k`` is
  the joint torque the actuated rows give and ``A`` is the robot's ``motor_map`` (ankle motors
  through the rods).

Cost (weighted least squares, TSID-style): CoM acceleration toward a PD reference (per-axis weights,
so the horizontal CoM can be left to the footstep planner), centroidal angular momentum damping,
torso orientation, swing-foot pose, joint posture, and small force / acceleration regularisation.

:meth:`WholeBodyQP.build` returns an inspectable :class:`WbcProblem`; :meth:`WholeBodyQP.solve`
solves it with a dense proxsuite QP per contact mode (both feet, left, right), warm-started.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Stand-in for an infinite bound in proxsuite.
BIG = 1e20
SIDES = ("left", "right")


@dataclass(frozen=True)
class WbcParams:
    """Gains [1/s², 1/s] and weights of the whole-body QP (documented defaults).

    Attributes:
        com_kp, com_kd: CoM PD gains.
        com_weight: per-axis weight (x, y, z) of the CoM task.
        ang_mom_kd: centroidal angular momentum damping gain [1/s]; ``ang_mom_weight`` its weight.
        torso_kp, torso_kd, torso_weight: torso orientation task.
        swing_kp, swing_kd, swing_weight, swing_rot_weight: swing foot position / orientation task.
        posture_kp, posture_kd, posture_weight: joint posture task.
        force_weight: regularisation of the contact forces [1/N²] (relative).
        accel_weight: regularisation of the accelerations.
        contact_kd: damping of the stance foot's residual velocity [1/s].
        contact_weight: weight of the stance feet's rows when the rigid-contact QP is infeasible (``relax``).
        torque_margin: the motors' limits are used times this factor.
        eps_abs: proxsuite's absolute tolerance (its active set is then solved exactly, see ``_polish``).
    """

    com_kp: float = 100.0
    com_kd: float = 20.0
    com_weight: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ang_mom_kd: float = 10.0
    ang_mom_weight: float = 0.05
    torso_kp: float = 200.0
    torso_kd: float = 28.0
    torso_weight: float = 1.0
    swing_kp: float = 400.0
    swing_kd: float = 40.0
    swing_weight: float = 1.0
    swing_rot_weight: float = 0.3
    posture_kp: float = 50.0
    posture_kd: float = 14.0
    posture_weight: float = 0.01
    force_weight: float = 1e-6
    accel_weight: float = 1e-6
    contact_kd: float = 20.0
    contact_weight: float = 1e4
    torque_margin: float = 0.98
    eps_abs: float = 1e-6


@dataclass
class WbcReference:
    """What the whole-body QP tracks at one control step (world frame, SI).

    Attributes:
        stance: (left, right) in contact.
        com_pos, com_vel, com_acc: CoM reference (3,) each.
        torso_R: torso orientation reference (3, 3).
        swing_pos, swing_vel, swing_acc: per side (3,) each, used for a foot not in stance.
        swing_R: per side sole orientation reference (3, 3).
        q_joints: posture reference of the joints (n,).
        fz_max: per side, the largest total normal force the foot may take [N].
        cop_weight: weight [1/(N·m)²] of the horizontal moment of a stance foot's corner forces about
            ``cop_point[side]`` (3,) (0: no such task): keeps the centre of pressure there, as the ALIP assumes.
        com_weight: this step's per-axis CoM weights (None: ``WbcParams.com_weight``).
    """

    stance: tuple[bool, bool]
    com_pos: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    torso_R: np.ndarray
    q_joints: np.ndarray
    swing_pos: dict[str, np.ndarray] = field(default_factory=dict)
    swing_vel: dict[str, np.ndarray] = field(default_factory=dict)
    swing_acc: dict[str, np.ndarray] = field(default_factory=dict)
    swing_R: dict[str, np.ndarray] = field(default_factory=dict)
    fz_max: tuple[float, float] = (math.inf, math.inf)
    cop_weight: float = 0.0
    cop_point: dict[str, np.ndarray] = field(default_factory=dict)
    com_weight: tuple[float, float, float] | None = None


@dataclass
class WbcProblem:
    """One step's QP: min ½ xᵀHx + gᵀx s.t. A x = b, l <= C x <= u, with its ingredients.

    Attributes:
        H (n, n), g (n,): cost. A (n_eq, n), b (n_eq,): equalities. C (n_in, n), l, u (n_in,): inequalities.
        M (nv, nv), h (nv,): mass matrix and nonlinear effects at (q, v).
        Jc (3k, nv): the corner point Jacobians of the stance feet (world axes), stacked per corner.
        motor_map (n_motors, n_joints): motor torques = motor_map @ joint torques.
        tau_max (n_motors,) [N·m]: the motor limits the QP used (margin applied).
        stance: (left, right); nv, nf: sizes.
        relaxed: the stance feet's acceleration rows are weighted costs, not equalities (:meth:`WholeBodyQP.relax`).
        com, vcom (3,): CoM position and velocity; hg_ang (3,): centroidal angular momentum [kg·m²/s].
        feet: per side (position (3,), rotation (3, 3)) of the sole frame.
    """

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray
    M: np.ndarray
    h: np.ndarray
    Jc: np.ndarray
    motor_map: np.ndarray
    tau_max: np.ndarray
    stance: tuple[bool, bool]
    nv: int
    nf: int
    com: np.ndarray
    vcom: np.ndarray
    hg_ang: np.ndarray
    feet: dict[str, tuple[np.ndarray, np.ndarray]]
    relaxed: bool = False


@dataclass
class WbcSolution:
    """The solved step.

    Attributes:
        a (nv,): accelerations. f (nf,): corner forces (world, 3 per corner, stance feet in order).
        tau (n,): joint torques [N·m]. motor_tau (n_motors,): motor torques [N·m].
        ok: proxsuite reported solved. iterations: proxsuite iterations.
    """

    a: np.ndarray
    f: np.ndarray
    tau: np.ndarray
    motor_tau: np.ndarray
    ok: bool
    iterations: int


def skew(r: np.ndarray) -> np.ndarray:
    """The (3, 3) cross-product matrix of r."""
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


class WholeBodyQP:
    """The per-step whole-body QP of a floating-base biped (preallocated; one per simulation)."""

    def __init__(self, model, *, foot_frames: tuple[str, str], foot_contacts: np.ndarray, friction: float,
                 motor_effort: np.ndarray, params: WbcParams | None = None, torso_joint: int = 1):
        """Set up for ``model`` (a Pinocchio free-flyer model, root joint ``torso_joint``).

        Args:
            model: Pinocchio model; joint 1 is the free flyer (the torso).
            foot_frames: (left, right) sole frame names.
            foot_contacts: (4, 3) corner points in the sole frame [m].
            friction: Coulomb friction coefficient of the soles.
            motor_effort: (n_motors,) torque limits [N·m].
            params: gains and weights.
            torso_joint: the joint whose orientation the torso task holds.
        """
        import pinocchio as pin
        from proxsuite import proxqp

        self.pin, self.proxqp = pin, proxqp
        self.model = model
        self.data = model.createData()
        self.nv = model.nv
        self.nj = model.nv - 6
        self.params = params or WbcParams()
        self.fids = {s: model.getFrameId(n) for s, n in zip(SIDES, foot_frames, strict=True)}
        for s, n in zip(SIDES, foot_frames, strict=True):
            if self.fids[s] >= model.nframes:
                raise ValueError(f"foot frame {n!r} is not in the model")
        self.corners = np.asarray(foot_contacts, dtype=float).reshape(4, 3)
        self.mu = float(friction) / math.sqrt(2.0)
        self.tau_max = np.asarray(motor_effort, dtype=float) * self.params.torque_margin
        self.torso_joint = torso_joint
        self.mass = float(sum(i.mass for i in model.inertias))
        self.zero_v = np.zeros(self.nv)
        self._qps: dict[Any, Any] = {}
        self._templates: dict[Any, dict[str, np.ndarray]] = {}
        #: solved steps whose KKT polish did not verify (proxsuite's own solution was used)
        self.unpolished = 0
        #: steps solved with the stance feet's rows as costs (the rigid-contact QP was infeasible)
        self.relaxed_steps = 0
        #: steps solved by the active-set refinement alone (no proxsuite call)
        self.active_set_steps = 0
        self._guess: dict[tuple[bool, bool], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._lwa = pin.LOCAL_WORLD_ALIGNED
        self._world = pin.Convention.WORLD
        self._solved = proxqp.QPSolverOutput.PROXQP_SOLVED

    # ------------------------------------------------------------------ kinematics
    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Compute the kinematics and dynamics at (q, v): ``com``, ``vcom``, ``hg_ang`` and ``feet`` are then current.

        :meth:`build` with ``updated=True`` reuses them (the planner reads the CoM and momentum first).
        """
        pin, m, d = self.pin, self.model, self.data
        self.Jcom = pin.jacobianCenterOfMass(m, d, q, False).copy()
        pin.centerOfMass(m, d, q, v, self.zero_v)  # forward kinematics of all orders, a = 0
        self.com = d.com[0].copy()
        self.vcom = d.vcom[0].copy()
        self.acom0 = d.acom[0].copy()
        pin.computeJointJacobians(m, d)
        pin.updateFramePlacements(m, d)
        self.M = pin.crba(m, d, q, self._world).copy()
        self.M = np.triu(self.M) + np.triu(self.M, 1).T
        self.h = pin.nle(m, d, q, v).copy()
        Ag = pin.ccrba(m, d, q, v)
        self.Ag_ang = np.array(Ag[3:])
        self.hg_ang = np.array(d.hg.angular)
        pin.computeCentroidalMomentumTimeVariation(m, d, q, v, self.zero_v)
        self.dhg0_ang = np.array(d.dhg.angular)
        self.feet = {s: (d.oMf[f].translation.copy(), d.oMf[f].rotation.copy()) for s, f in self.fids.items()}

    def _frame(self, fid: int, v: np.ndarray):
        pin, m, d = self.pin, self.model, self.data
        J = pin.getFrameJacobian(m, d, fid, self._lwa)
        acc = pin.getFrameClassicalAcceleration(m, d, fid, self._lwa)
        drift = np.concatenate([acc.linear, acc.angular])
        oMf = d.oMf[fid]
        return J, drift, oMf.translation.copy(), oMf.rotation.copy()

    def foot_poses(self, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(position (3,), rotation (3, 3)) of each sole frame at q."""
        pin, m, d = self.pin, self.model, self.data
        pin.framesForwardKinematics(m, d, q)
        return {s: (d.oMf[f].translation.copy(), d.oMf[f].rotation.copy()) for s, f in self.fids.items()}

    # ------------------------------------------------------------------ problem
    def build(self, q: np.ndarray, v: np.ndarray, ref: WbcReference, motor_map: np.ndarray, *,
              updated: bool = False) -> WbcProblem:
        """The QP at state (q, v) for reference ``ref``; ``motor_map`` (n_motors, n joints) at q.

        ``updated``: :meth:`update` was already called at this (q, v).
        """
        pin, P = self.pin, self.params
        nv = self.nv
        if not updated:
            self.update(q, v)
        stance = (bool(ref.stance[0]), bool(ref.stance[1]))
        sides = [s for s, on in zip(SIDES, stance, strict=True) if on]
        nf = 12 * len(sides)
        n = nv + nf
        tpl = self._template(stance, n_motors=np.shape(motor_map)[0])
        rows: list[np.ndarray] = []  # task rows over a, their targets and weights
        tgts: list[np.ndarray] = []
        wts: list[np.ndarray | float] = []
        # CoM
        a_com = ref.com_acc + P.com_kp * (ref.com_pos - self.com) + P.com_kd * (ref.com_vel - self.vcom)
        rows.append(self.Jcom)
        tgts.append(a_com - self.acom0)
        wts.append(np.asarray(P.com_weight if ref.com_weight is None else ref.com_weight, float))
        # centroidal angular momentum damping
        if P.ang_mom_weight > 0:
            rows.append(self.Ag_ang)
            tgts.append(-P.ang_mom_kd * self.hg_ang - self.dhg0_ang)
            wts.append(P.ang_mom_weight)
        # torso orientation
        d = self.data
        Jt = pin.getJointJacobian(self.model, d, self.torso_joint, self._lwa)[3:]
        R_t = d.oMi[self.torso_joint].rotation
        acc_t = pin.getClassicalAcceleration(self.model, d, self.torso_joint, self._lwa).angular
        rows.append(Jt)
        tgts.append(P.torso_kp * pin.log3(ref.torso_R @ R_t.T) - P.torso_kd * (Jt @ v) - acc_t)
        wts.append(P.torso_weight)
        # feet
        feet: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        Jc_blocks = []
        cop_terms: list[tuple[int, np.ndarray]] = []
        A_contact = []
        b_contact = []
        for s in SIDES:
            J6, drift, p, R = self._frame(self.fids[s], v)
            feet[s] = (p, R)
            if s in sides:
                A_contact.append(J6)
                b_contact.append(-drift - P.contact_kd * (J6 @ v))
                rc = self.corners @ R.T  # (4, 3) corner offsets, world axes
                # v_corner = v_lin + ω × r = v_lin - [r]× ω
                S = np.zeros((4, 3, 3))
                S[:, 0, 1], S[:, 0, 2], S[:, 1, 2] = -rc[:, 2], rc[:, 1], -rc[:, 0]
                S[:, 1, 0], S[:, 2, 0], S[:, 2, 1] = rc[:, 2], -rc[:, 1], rc[:, 0]
                Jc_blocks.append((J6[:3][None] - S @ J6[3:]).reshape(12, nv))
                if ref.cop_weight > 0 and s in ref.cop_point:
                    rk = (p + rc) - ref.cop_point[s]  # corners relative to the wanted CoP (4, 3)
                    rows_f = np.zeros((2, 12))  # horizontal moment Σ r × f (x, y rows)
                    rows_f[0, 1::3], rows_f[0, 2::3] = -rk[:, 2], rk[:, 1]
                    rows_f[1, 0::3], rows_f[1, 2::3] = rk[:, 2], -rk[:, 0]
                    cop_terms.append((len(Jc_blocks) - 1, rows_f))
            elif s in ref.swing_pos:
                vf = J6 @ v
                a_lin = (ref.swing_acc[s] + P.swing_kp * (ref.swing_pos[s] - p)
                         + P.swing_kd * (ref.swing_vel[s] - vf[:3]))
                R_ref = ref.swing_R.get(s, R)
                al = P.swing_kp * pin.log3(R_ref @ R.T) - P.swing_kd * vf[3:]
                rows.append(J6)
                tgts.append(np.concatenate([a_lin, al]) - drift)
                wts.append(np.array([P.swing_weight] * 3 + [P.swing_rot_weight] * 3))
        # posture
        dq = pin.difference(self.model, q, np.concatenate([q[:7], ref.q_joints]))[6:]
        rows.append(tpl["Sj"])
        tgts.append(P.posture_kp * dq - P.posture_kd * v[6:])
        wts.append(P.posture_weight)
        T = np.vstack(rows)
        tg = np.concatenate(tgts)
        wv = np.concatenate([w if isinstance(w, np.ndarray) else np.full(t.shape[0], w)
                             for w, t in zip(wts, tgts, strict=True)])
        Tw = T * wv[:, None]
        H = tpl["H0"].copy()
        H[:nv, :nv] += T.T @ Tw
        g = np.zeros(n)
        g[:nv] = -(Tw.T @ tg)
        for i, rows_f in cop_terms:
            o = nv + 12 * i
            H[o: o + 12, o: o + 12] += ref.cop_weight * (rows_f.T @ rows_f)

        Jc = np.vstack(Jc_blocks) if Jc_blocks else np.zeros((0, nv))
        # equalities: base dynamics and contact accelerations
        A = tpl["A0"].copy()
        b = np.empty(A.shape[0])
        A[:6, :nv] = self.M[:6]
        A[:6, nv:] = -Jc[:, :6].T
        b[:6] = -self.h[:6]
        for i, (Jf, bf) in enumerate(zip(A_contact, b_contact, strict=True)):
            A[6 + 6 * i: 12 + 6 * i, :nv] = Jf
            b[6 + 6 * i: 12 + 6 * i] = bf
        # inequalities: friction pyramids and normal forces (constant rows), foot loads, motor torques
        motor_map = np.asarray(motor_map, dtype=float)
        C = tpl["C0"].copy()
        lo = tpl["l0"].copy()
        hi = tpl["u0"].copy()
        r = 5 * 4 * len(sides)
        for i, s in enumerate(sides):
            fmax = ref.fz_max[SIDES.index(s)]
            hi[r + i] = fmax if math.isfinite(fmax) else BIG
        r += len(sides)
        C[r:, :nv] = motor_map @ self.M[6:]
        C[r:, nv:] = -motor_map @ Jc[:, 6:].T
        mh = motor_map @ self.h[6:]
        lo[r:] = -self.tau_max - mh
        hi[r:] = self.tau_max - mh
        return WbcProblem(H, g, A, b, C, lo, hi, self.M, self.h, Jc, motor_map, self.tau_max, stance,
                          nv, nf, self.com, self.vcom, self.hg_ang, feet)

    def _template(self, stance: tuple[bool, bool], n_motors: int) -> dict[str, np.ndarray]:
        """The rows of one contact mode that do not change from step to step (built once per mode)."""
        key = (stance, n_motors)
        tpl = self._templates.get(key)
        if tpl is not None:
            return tpl
        nv, P = self.nv, self.params
        n_feet = int(stance[0]) + int(stance[1])
        nf = 12 * n_feet
        n = nv + nf
        n_corner = 4 * n_feet
        H0 = np.zeros((n, n))
        H0[:nv, :nv] = P.accel_weight * np.eye(nv)
        H0[nv:, nv:] = P.force_weight * np.eye(nf)
        C0 = np.zeros((5 * n_corner + n_feet + n_motors, n))
        l0 = np.full(C0.shape[0], -BIG)
        u0 = np.zeros(C0.shape[0])
        mu = self.mu
        for k in range(n_corner):
            ix, iy, iz = nv + 3 * k, nv + 3 * k + 1, nv + 3 * k + 2
            r0 = 5 * k
            C0[r0, ix], C0[r0, iz] = 1.0, -mu
            C0[r0 + 1, ix], C0[r0 + 1, iz] = -1.0, -mu
            C0[r0 + 2, iy], C0[r0 + 2, iz] = 1.0, -mu
            C0[r0 + 3, iy], C0[r0 + 3, iz] = -1.0, -mu
            C0[r0 + 4, iz] = 1.0
            l0[r0 + 4], u0[r0 + 4] = 0.0, BIG
        r = 5 * n_corner
        for i in range(n_feet):
            C0[r + i, nv + 12 * i + 2: nv + 12 * (i + 1): 3] = 1.0
        Sj = np.zeros((self.nj, nv))
        Sj[:, 6:] = np.eye(self.nj)
        tpl = {"H0": H0, "C0": C0, "l0": l0, "u0": u0, "A0": np.zeros((6 + 6 * n_feet, n)), "Sj": Sj}
        self._templates[key] = tpl
        return tpl

    def _qp(self, pb: WbcProblem):
        key = (pb.stance, pb.relaxed)
        qp = self._qps.get(key)
        if qp is None:
            proxqp = self.proxqp
            qp = proxqp.dense.QP(pb.H.shape[0], pb.A.shape[0], pb.C.shape[0])
            qp.settings.eps_abs = self.params.eps_abs
            qp.settings.eps_rel = 0.0
            qp.settings.verbose = False
            qp.settings.max_iter = 400
            qp.settings.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            qp.init(pb.H, pb.g, pb.A, pb.b, pb.C, pb.l, pb.u)
            self._qps[key] = qp
        else:
            qp.update(pb.H, pb.g, pb.A, pb.b, pb.C, pb.l, pb.u, update_preconditioner=True)
        return qp

    def _polish(self, pb: WbcProblem, x: np.ndarray, z: np.ndarray) -> np.ndarray | None:
        """The exact solution on proxsuite's active set, by KKT solves in numpy; None if it does not verify.

        proxsuite's dense solver vectorises differently with the alignment of its buffers, so its last bits
        vary from run to run; the KKT solve on the (identical) active set makes the result a deterministic
        function of the problem (same seed, same run), and exact to round-off.
        """
        Cx = pb.C @ x
        tol = 1e-6
        lower = (Cx - pb.l < tol) & (z < -1e-9)
        upper = (pb.u - Cx < tol) & (z > 1e-9)
        n_corner = pb.nf // 3
        zero = Cx[5 * np.arange(n_corner) + 4] < tol  # corners that carry nothing: their whole force is zero
        out = self._refine(pb, lower, upper, zero)
        if out is None:  # a weakly active row misread: every row at its bound, then none, as the guess
            out = self._refine(pb, Cx - pb.l < tol, pb.u - Cx < tol, zero, max_iter=12)
        if out is None:
            out = self._refine(pb, np.zeros_like(lower), np.zeros_like(upper), zero, max_iter=16)
        return out

    def _refine(self, pb: WbcProblem, lower: np.ndarray, upper: np.ndarray, zero: np.ndarray,
                max_iter: int = 8) -> np.ndarray | None:
        """Active-set refinement from a guess: KKT solve, add violated rows, drop wrong-signed ones.

        Returns x only when it satisfies every KKT condition of the (convex) QP: primal feasible, the
        held rows' multipliers of the right sign, stationary by construction; so x is *the* optimum.
        A corner in ``zero`` has its force fixed at zero (its friction rows are then redundant); its
        ``f_z >= 0`` multiplier is checked like any held row. Leaves the final guess in ``self._guess``.
        """
        lower, upper, zero = lower.copy(), upper.copy(), zero.copy()
        n_corner = pb.nf // 3
        for i in range(n_corner // 4):  # a foot whose total normal force is held at zero carries nothing
            r = 5 * n_corner + i
            if pb.u[r] <= 1e-9:
                zero[4 * i: 4 * i + 4] = True
                upper[r] = lower[r] = False
        for _ in range(max_iter):
            for k in np.flatnonzero(zero):
                lower[5 * k: 5 * k + 5] = False
                upper[5 * k: 5 * k + 5] = False
            xp, lam, act, lam_z = self._kkt(pb, lower, upper, zero)
            if xp is None:
                return None
            Cxp = pb.C @ xp
            lo_v = Cxp < pb.l - 1e-9
            up_v = Cxp > pb.u + 1e-9
            wrong = np.zeros_like(lower)
            if act.size:
                wrong[act] = np.where(lower[act], lam > 1e-9, lam < -1e-9)
            zk = np.flatnonzero(zero)
            release = np.zeros_like(zero)
            release[zk] = lam_z > 1e-9  # the ground would have to pull on this corner: let it carry force
            release &= np.repeat(pb.u[5 * n_corner: 5 * n_corner + n_corner // 4] > 1e-9, 4)
            if not (lo_v.any() or up_v.any() or wrong.any() or release.any()):
                self._guess[pb.stance] = (lower, upper, zero)
                return xp
            lower = (lower | lo_v) & ~wrong
            upper = (upper | up_v) & ~wrong
            zero &= ~release
        return None

    def _kkt(self, pb: WbcProblem, lower: np.ndarray, upper: np.ndarray, zero: np.ndarray):
        """KKT point with rows ``lower`` / ``upper`` of C at their bounds and the ``zero`` corners' forces at 0.

        Returns (x, multipliers of the held rows, their indices, multipliers of the zero corners' f_z);
        x is None when the system is singular.
        """
        nv = pb.nv
        rows = [pb.A]
        rhs = [pb.b]
        act = np.flatnonzero(lower | upper)
        if act.size:
            rows.append(pb.C[act])
            rhs.append(np.where(lower[act], pb.l[act], pb.u[act]))
        zc = np.flatnonzero(zero)
        if zc.size:
            E = np.zeros((3 * zc.size, pb.H.shape[0]))
            for i, k in enumerate(zc):
                E[3 * i: 3 * i + 3, nv + 3 * k: nv + 3 * k + 3] = np.eye(3)
            rows.append(E)
            rhs.append(np.zeros(3 * zc.size))
        G = np.vstack(rows)
        n, m = pb.H.shape[0], G.shape[0]
        K = np.zeros((n + m, n + m))
        K[:n, :n] = pb.H
        K[:n, n:] = G.T
        K[n:, :n] = G
        rhs_all = np.concatenate([-pb.g, *rhs])
        try:
            sol = np.linalg.solve(K, rhs_all)
            bad = not np.all(np.isfinite(sol)) or np.abs(K @ sol - rhs_all).max() > 1e-8 * (1 + np.abs(rhs_all).max())
        except np.linalg.LinAlgError:
            bad = True
        if bad:  # dependent held rows (e.g. a corner of a friction pyramid): the least-squares KKT point
            sol = np.linalg.lstsq(K, rhs_all, rcond=1e-12)[0]
            if not np.all(np.isfinite(sol)) or np.abs(K @ sol - rhs_all).max() > 1e-7 * (1 + np.abs(rhs_all).max()):
                return None, None, act, None
        # KKT: H x + g + Gᵀ λ = 0: a lower bound holds back with λ <= 0, an upper one with λ >= 0
        ne = pb.A.shape[0]
        lam = sol[n + ne: n + ne + act.size]
        lam_z = sol[n + ne + act.size + 2: n + m: 3] if zc.size else np.zeros(0)
        return sol[:n], lam, act, lam_z

    def relax(self, pb: WbcProblem) -> WbcProblem:
        """``pb`` with the stance feet's acceleration rows moved into the cost (weight ``contact_weight``).

        When the motors cannot hold a stance foot still (the foot would tip or slide), the rigid-contact QP
        is infeasible; this one lets the foot accelerate a little instead, and the plant decides.
        """
        from dataclasses import replace

        w = self.params.contact_weight
        Jc, bc = pb.A[6:], pb.b[6:]
        H = pb.H + w * (Jc.T @ Jc)
        g = pb.g - w * (Jc.T @ bc)
        return replace(pb, H=H, g=g, A=pb.A[:6].copy(), b=pb.b[:6].copy(), relaxed=True)

    def solve(self, pb: WbcProblem) -> WbcSolution:
        """Solve ``pb``; the joint and motor torques come from the actuated rows of the dynamics.

        First an active-set refinement from the previous step's active set of this contact mode (usually one
        or two KKT solves); proxsuite (warm-started, then polished on its active set) only when that does not
        reach a point that satisfies the KKT conditions.
        """
        nv = pb.nv
        guess = self._guess.get(pb.stance)
        if guess is not None and guess[0].shape[0] == pb.C.shape[0] and not pb.relaxed:
            x = self._refine(pb, *guess, max_iter=4)
            if x is not None:
                self.active_set_steps += 1
                a, f = x[:nv], x[nv:]
                tau = pb.M[6:] @ a + pb.h[6:] - pb.Jc[:, 6:].T @ f
                return WbcSolution(a, f, tau, pb.motor_map @ tau, True, 0)
        qp = self._qp(pb)
        qp.solve()
        iterations = int(qp.results.info.iter)
        if qp.results.info.status != self._solved:
            # proxsuite's infeasibility test can trip on a warm start far from the new solution: solve cold
            guess = self.proxqp.InitialGuess
            qp.settings.initial_guess = guess.EQUALITY_CONSTRAINED_INITIAL_GUESS
            qp.update(pb.H, pb.g, pb.A, pb.b, pb.C, pb.l, pb.u, update_preconditioner=True)
            qp.solve()
            qp.settings.initial_guess = guess.WARM_START_WITH_PREVIOUS_RESULT
            iterations += int(qp.results.info.iter)
        x = np.array(qp.results.x)
        ok = qp.results.info.status == self._solved and bool(np.all(np.isfinite(x)))
        if ok:
            polished = self._polish(pb, x, np.array(qp.results.z))
            if polished is None:  # solve again, cold and tighter, for a cleaner active set
                guess = self.proxqp.InitialGuess
                qp.settings.initial_guess = guess.EQUALITY_CONSTRAINED_INITIAL_GUESS
                qp.settings.eps_abs = 1e-10
                qp.update(pb.H, pb.g, pb.A, pb.b, pb.C, pb.l, pb.u, update_preconditioner=True)
                qp.solve()
                qp.settings.initial_guess = guess.WARM_START_WITH_PREVIOUS_RESULT
                qp.settings.eps_abs = self.params.eps_abs
                iterations += int(qp.results.info.iter)
                if qp.results.info.status == self._solved:
                    x = np.array(qp.results.x)
                    polished = self._polish(pb, x, np.array(qp.results.z))
            if polished is not None:
                x = polished
            else:
                self.unpolished += 1
        if not ok and not pb.relaxed:
            self.relaxed_steps += 1
            return self.solve(self.relax(pb))
        a, f = x[:nv], x[nv:]
        tau = pb.M[6:] @ a + pb.h[6:] - pb.Jc[:, 6:].T @ f
        return WbcSolution(a, f, tau, pb.motor_map @ tau, ok, iterations)
