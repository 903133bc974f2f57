"""A straightforward per-step FAST trial loop: the benchmark's reference (same method, no optimisation).

Per control step it evaluates the spline at one time, calls Pinocchio's convenience functions
(``computeFrameJacobian`` redoes the kinematics, ``updateFramePlacements`` all frames), builds the QP
from scratch in a *new* proxsuite object (no warm start, no unconstrained shortcut), and the simulator
evaluates M and h again with its own Data and integrates with ``pinocchio.integrate``. No early stop.
It must give the same verdicts as :class:`~decart_kin.fast.TrialRunner` (bench/fast_bench.py checks).
"""

from __future__ import annotations

import numpy as np

from ._controller import BIG, scaled_limits
from ._geometry import SwingGeometry
from ._leg_spec import LegSpec
from ._params import FastParams
from ._simulate import Cancel, TrialResult, check_cancel
from ._swing import CubicSwing


class ReferenceRunner:
    """Reference trial runner (same interface as TrialRunner)."""

    def __init__(self, leg: LegSpec, geometry: SwingGeometry, params: FastParams):
        """Set up from the arguments (see the class docstring)."""
        self.leg, self.geometry, self.params = leg, geometry, params

    def run(self, duration_s: float, cancel: Cancel = None) -> TrialResult:
        """Run one trial (same interface as TrialRunner.run)."""
        import pinocchio as pin
        from proxsuite import proxqp

        P, G, m = self.params, self.geometry, self.leg.model
        fid = self.leg.foot_frame_id
        ctrl_data, sim_data = m.createData(), m.createData()
        dt = P.dt_s
        n = max(1, int(round(duration_s / dt)))
        T = n * dt
        swing = CubicSwing(G.p_start, G.p_end, G.up, G.apex_m, T)
        tau_max = scaled_limits(m.effortLimit, P.torque_limit_scale)
        v_max = scaled_limits(m.velocityLimit, P.velocity_limit_scale)
        q_min = np.where(np.isfinite(m.lowerPositionLimit), m.lowerPositionLimit, -BIG)
        q_max = np.where(np.isfinite(m.upperPositionLimit), m.upperPositionLimit, BIG)
        q_post = pin.neutral(m) if P.posture == "neutral" else G.q_start
        q = np.array(G.q_start, dtype=float)
        v = np.zeros(m.nv)
        worst_v = worst_p = 0.0
        failed_k = -1
        relaxed = 0
        for k in range(n):
            check_cancel(cancel)
            p_ref, v_ref, a_ref = (x.reshape(3) for x in swing.evaluate(np.array([k * dt])))
            pin.forwardKinematics(m, ctrl_data, q, v, np.zeros(m.nv))
            J = pin.computeFrameJacobian(m, ctrl_data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3, :]
            pin.forwardKinematics(m, ctrl_data, q, v, np.zeros(m.nv))
            pin.updateFramePlacements(m, ctrl_data)
            drift = pin.getFrameClassicalAcceleration(m, ctrl_data, fid, pin.LOCAL_WORLD_ALIGNED).linear
            p = ctrl_data.oMf[fid].translation.copy()
            M = pin.crba(m, ctrl_data, q, pin.Convention.WORLD).copy()
            h = pin.nle(m, ctrl_data, q, v).copy()
            vf = J @ v
            e = float(np.linalg.norm(vf - v_ref))
            worst_v = max(worst_v, e)
            worst_p = max(worst_p, float(np.linalg.norm(p - p_ref)))
            if e > P.velocity_tolerance_mps and failed_k < 0:
                failed_k = k
            a_des = a_ref + P.foot_kp * (p_ref - p) + P.foot_kd * (v_ref - vf)
            a_post = P.posture_kp * pin.difference(m, q, q_post) - P.posture_kd * v
            H = P.foot_weight * J.T @ J + P.posture_weight * np.eye(m.nv)
            g = -P.foot_weight * J.T @ (a_des - drift) - P.posture_weight * a_post
            lb = (-v_max - v) / dt
            ub = (v_max - v) / dt
            if P.position_limits:
                lb = np.maximum(lb, (q_min - q - v * dt) / dt**2)
                ub = np.minimum(ub, (q_max - q - v * dt) / dt**2)
            qp = proxqp.dense.QP(m.nv, 0, m.nv, True)
            qp.settings.eps_abs = P.qp_eps_abs
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = 200
            qp.settings.max_iter_in = 100
            qp.init(H, g, None, None, M, -tau_max - h, tau_max - h, lb, ub)
            qp.solve()
            if qp.results.info.status != proxqp.QPSolverOutput.PROXQP_SOLVED:
                relaxed += 1
                qp = proxqp.dense.QP(m.nv, 0, m.nv, False)
                qp.settings.eps_abs = P.qp_eps_abs
                qp.settings.eps_rel = 0.0
                qp.init(H, g, None, None, M, -tau_max - h, tau_max - h)
                qp.solve()
            a_cmd = qp.results.x.copy()
            tau = np.clip(M @ a_cmd + h, -tau_max, tau_max)
            # simulator: its own evaluation of the dynamics
            M_sim = pin.crba(m, sim_data, q, pin.Convention.WORLD)
            h_sim = pin.nle(m, sim_data, q, v)
            a = np.linalg.solve(M_sim, tau - h_sim)
            v = v + a * dt
            q = pin.integrate(m, q, v * dt)
        pin.forwardKinematics(m, ctrl_data, q, v)
        pin.updateFramePlacements(m, ctrl_data)
        J = pin.computeFrameJacobian(m, ctrl_data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3, :]
        e = float(np.linalg.norm(J @ v))
        worst_v = max(worst_v, e)
        if e > P.velocity_tolerance_mps and failed_k < 0:
            failed_k = n
        end_err = float(np.linalg.norm(ctrl_data.oMf[fid].translation - G.p_end))
        tol_end = P.end_tolerance_frac * G.swing_length_m
        reasons = []
        if failed_k >= 0:
            reasons.append(f"foot velocity error above {P.velocity_tolerance_mps:g} m/s at t = {failed_k * dt:.3f} s")
        if end_err > tol_end:
            reasons.append(f"foot ends {end_err * 1000:.1f} mm from its destination")
        return TrialResult(
            duration_s=round(T, 9), passed=not reasons, end_error_m=end_err, end_tolerance_m=tol_end,
            worst_velocity_error_mps=worst_v, worst_position_error_m=worst_p,
            failed_at_s=None if failed_k < 0 else round(failed_k * dt, 9), stopped_early=False,
            reason="; ".join(reasons), steps=n, relaxed_steps=relaxed, qp_failures=0, position_limit_excess_rad=0.0,
        )
