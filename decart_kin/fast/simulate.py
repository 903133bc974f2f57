"""One FAST trial: track a swing of duration T with the QP controller, integrating the full dynamics.

Integration: semi-implicit (symplectic) Euler at ``dt_s`` (default 1 ms): the commanded torques τ
(clipped to the limits) are held over the step, ``a = M(q)⁻¹ (τ - h(q, v))`` (Pinocchio ``crba`` and
``nle``; ``aba`` refuses mimic models), ``v ← v + a dt``, then ``q ← q ⊕ v dt``. With
``sim_substeps > 1`` the step is split and M, h are re-evaluated at every substep.

Acceptance (DECART.md §6): the trial passes when the foot ends (at t = T) within
``end_tolerance_frac · L`` of its destination and the foot velocity error |v_foot - v_ref| never exceeds
``velocity_tolerance_mps`` (checked at every control step and at t = T).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import Cancelled
from .controller import BIG, TaskSpaceQP
from .geometry import SwingGeometry
from .leg import LegSpec
from .params import FastParams
from .swing import CubicSwing


@dataclass(frozen=True)
class Saturation:
    """A limit that was reached during a trial: ``kind`` 'torque' or 'velocity', the joint, when, how long."""

    kind: str
    joint: str
    first_s: float
    last_s: float
    steps: int

    def to_dict(self) -> dict:
        return {"kind": self.kind, "joint": self.joint, "first_s": self.first_s, "last_s": self.last_s,
                "steps": self.steps}


@dataclass(frozen=True)
class TrialResult:
    """The outcome of one swing duration.

    Attributes:
        duration_s: T [s]. passed: the acceptance verdict.
        end_error_m: |p_foot(T) - p_end| (None when stopped early). end_tolerance_m: the allowed value.
        worst_velocity_error_mps: max |v_foot - v_ref| over the simulated part.
        worst_position_error_m: max |p_foot - p_ref| over the simulated part.
        failed_at_s: time at which the velocity error first exceeded the tolerance (None if never).
        stopped_early: the trial was cut at failed_at_s (``early_stop``).
        reason: why it failed ('' when it passed).
        steps: control steps simulated. relaxed_steps: steps whose acceleration bounds were dropped.
        qp_failures: steps where proxsuite did not report success.
        position_limit_excess_rad: largest excursion of any joint beyond its range.
        saturations: limits reached (torque within 1e-4 relative of its limit, velocity likewise).
        peak_torque_nm, peak_speed_radps: largest |τ| and |v| of each joint (joint name -> value).
        t_s, v_ref_mps, v_mps: foot speed profile |v_ref| and |v_foot| sampled every profile_dt_s.
    """

    duration_s: float
    passed: bool
    end_error_m: float | None
    end_tolerance_m: float
    worst_velocity_error_mps: float
    worst_position_error_m: float
    failed_at_s: float | None
    stopped_early: bool
    reason: str
    steps: int
    relaxed_steps: int
    qp_failures: int
    position_limit_excess_rad: float
    saturations: tuple[Saturation, ...] = ()
    peak_torque_nm: dict[str, float] = field(default_factory=dict)
    peak_speed_radps: dict[str, float] = field(default_factory=dict)
    t_s: tuple[float, ...] = field(default=(), repr=False)
    v_ref_mps: tuple[float, ...] = field(default=(), repr=False)
    v_mps: tuple[float, ...] = field(default=(), repr=False)

    def to_dict(self, profiles: bool = True) -> dict:
        d = {
            "duration_s": self.duration_s,
            "passed": self.passed,
            "end_error_m": self.end_error_m,
            "end_tolerance_m": self.end_tolerance_m,
            "worst_velocity_error_mps": self.worst_velocity_error_mps,
            "worst_position_error_m": self.worst_position_error_m,
            "failed_at_s": self.failed_at_s,
            "stopped_early": self.stopped_early,
            "reason": self.reason,
            "steps": self.steps,
            "relaxed_steps": self.relaxed_steps,
            "qp_failures": self.qp_failures,
            "position_limit_excess_rad": self.position_limit_excess_rad,
            "saturations": [s.to_dict() for s in self.saturations],
            "peak_torque_nm": dict(self.peak_torque_nm),
            "peak_speed_radps": dict(self.peak_speed_radps),
        }
        if profiles:
            d.update(t_s=list(self.t_s), v_ref_mps=list(self.v_ref_mps), v_mps=list(self.v_mps))
        return d


def _check_cancel(cancel) -> None:
    if cancel is None:
        return
    hit = cancel.is_set() if hasattr(cancel, "is_set") else cancel()
    if hit:
        raise Cancelled("FAST cancelled by the caller")


class TrialRunner:
    """Runs trials of one leg (controller and buffers allocated once; one runner per thread)."""

    def __init__(self, leg: LegSpec, geometry: SwingGeometry, params: FastParams):
        import pinocchio as pin

        self.pin = pin
        self.leg = leg
        self.geometry = geometry
        self.params = params
        q_post = pin.neutral(leg.model) if params.posture == "neutral" else geometry.q_start
        if not geometry.foot_flat and params.foot_orientation_weight > 0:
            params = dataclasses.replace(params, foot_orientation_weight=0.0)  # no ankle to hold the foot
        self.ctrl = TaskSpaceQP(leg, params, q_post, R_foot_ref=geometry.R_foot_ref)
        self.names = leg.joint_names

    def run(self, duration_s: float, cancel: Callable[[], bool] | object | None = None) -> TrialResult:
        """Simulate one swing of ``duration_s`` [s] and judge it."""
        P, G, ctrl, pin = self.params, self.geometry, self.ctrl, self.pin
        m = self.leg.model
        dt = P.dt_s
        n = max(1, int(round(duration_s / dt)))
        T = n * dt
        swing = CubicSwing(G.p_start, G.p_end, G.up, G.apex_m, T)
        pr, vr, ar = swing.evaluate(np.arange(n + 1) * dt)
        vr_norm = np.sqrt(np.einsum("ij,ij->i", vr, vr))
        v_meas = np.zeros(n + 1)
        q = np.array(G.q_start, dtype=float)
        v = np.zeros(m.nv)
        tau_max, v_max = ctrl.tau_max, ctrl.v_max
        tau_sat = tau_max * (1 - 1e-4)
        v_sat = v_max * (1 - 1e-4)
        vtol = P.velocity_tolerance_mps
        tau_first = np.full(m.nv, -1)
        tau_last = np.zeros(m.nv, dtype=int)
        tau_steps = np.zeros(m.nv, dtype=int)
        vel_first = np.full(m.nv, -1)
        vel_last = np.zeros(m.nv, dtype=int)
        vel_steps = np.zeros(m.nv, dtype=int)
        worst_v = 0.0
        worst_p = 0.0
        peak_tau = np.zeros(m.nv)
        peak_v = np.zeros(m.nv)
        failed_k = -1
        relaxed = qp_fail = 0
        excess = 0.0
        sub = P.sim_substeps
        h_dt = dt / sub
        vec = m.nq == m.nv
        qmin, qmax = ctrl.q_min, ctrl.q_max
        from scipy.linalg import lapack

        posv = lapack.dposv
        neg_tau_max = -tau_max
        minimum, maximum = np.minimum, np.maximum
        k_done = n
        for k in range(n):
            if k & 63 == 0:
                _check_cancel(cancel)
            pb = ctrl.build(q, v, pr[k], vr[k], ar[k])
            ev = pb.v_foot - vr[k]
            e = math.sqrt(ev @ ev)
            v_meas[k] = math.sqrt(pb.v_foot @ pb.v_foot)
            if e > worst_v:
                worst_v = e
            ep = pb.p_foot - pr[k]
            ep = math.sqrt(ep @ ep)
            if ep > worst_p:
                worst_p = ep
            if e > vtol and failed_k < 0:
                failed_k = k
                if P.early_stop:
                    k_done = k
                    break
            sol = ctrl.solve(pb)
            relaxed += sol.relaxed
            qp_fail += not sol.ok
            tau = minimum(maximum(sol.tau, neg_tau_max), tau_max)
            abs_tau = np.abs(tau)
            maximum(peak_tau, abs_tau, out=peak_tau)
            sat = abs_tau >= tau_sat
            if sat.any():
                idx = np.nonzero(sat)[0]
                tau_first[idx] = np.where(tau_first[idx] < 0, k, tau_first[idx])
                tau_last[idx] = k
                tau_steps[idx] += 1
            if sub == 1:
                a = posv(pb.M, tau - pb.h)[1]  # M is symmetric positive definite
                v = v + a * dt
                q = q + v * dt if vec else pin.integrate(m, q, v * dt)
            else:
                for _ in range(sub):
                    Mk = pin.crba(m, ctrl.data, q, pin.Convention.WORLD)
                    hk = pin.nle(m, ctrl.data, q, v)
                    v = v + posv(Mk, tau - hk)[1] * h_dt
                    q = q + v * h_dt if vec else pin.integrate(m, q, v * h_dt)
            abs_v = np.abs(v)
            maximum(peak_v, abs_v, out=peak_v)
            vs = abs_v >= v_sat
            if vs.any():
                idx = np.nonzero(vs)[0]
                vel_first[idx] = np.where(vel_first[idx] < 0, k, vel_first[idx])
                vel_last[idx] = k
                vel_steps[idx] += 1
            if vec:
                ex = max((qmin - q).max(), (q - qmax).max())
                if ex > excess:
                    excess = float(ex)
        end_err = None
        if k_done == n:
            p, vf, _, _ = ctrl.kinematics(q, v)
            ev = vf - vr[n]
            e = math.sqrt(ev @ ev)
            v_meas[n] = math.sqrt(vf @ vf)
            worst_v = max(worst_v, e)
            if e > vtol and failed_k < 0:
                failed_k = n
            d = p - G.p_end
            end_err = math.sqrt(d @ d)
        tol_end = P.end_tolerance_frac * G.swing_length_m
        reasons = []
        if failed_k >= 0:
            reasons.append(f"foot velocity error above {vtol:g} m/s at t = {failed_k * dt:.3f} s")
        if end_err is not None and end_err > tol_end:
            reasons.append(f"foot ends {end_err * 1000:.1f} mm from its destination (allowed {tol_end * 1000:.1f} mm)")
        passed = not reasons
        sats = []
        for kind, first, last, steps, lim in (("torque", tau_first, tau_last, tau_steps, tau_max),
                                              ("velocity", vel_first, vel_last, vel_steps, v_max)):
            for i in range(m.nv):
                if first[i] >= 0 and lim[i] < BIG:
                    sats.append(Saturation(kind, self.names[i], round(first[i] * dt, 9), round(last[i] * dt, 9),
                                           int(steps[i])))
        sats.sort(key=lambda s: (-s.steps, s.first_s))
        stride = max(1, int(round(P.profile_dt_s / dt)))
        last = k_done if k_done < n else n
        ks = np.arange(0, last + 1, stride)
        if ks[-1] != last:
            ks = np.append(ks, last)
        return TrialResult(
            duration_s=round(T, 9),
            passed=passed,
            end_error_m=end_err,
            end_tolerance_m=tol_end,
            worst_velocity_error_mps=float(worst_v),
            worst_position_error_m=float(worst_p),
            failed_at_s=None if failed_k < 0 else round(failed_k * dt, 9),
            stopped_early=k_done < n,
            reason="; ".join(reasons),
            steps=k_done,
            relaxed_steps=int(relaxed),
            qp_failures=int(qp_fail),
            position_limit_excess_rad=float(max(excess, 0.0)),
            saturations=tuple(sats),
            peak_torque_nm={nm: round(float(x), 6) for nm, x in zip(self.names, peak_tau, strict=True)},
            peak_speed_radps={nm: round(float(x), 6) for nm, x in zip(self.names, peak_v, strict=True)},
            t_s=tuple(np.round(ks * dt, 6).tolist()),
            v_ref_mps=tuple(np.round(vr_norm[ks], 5).tolist()),
            v_mps=tuple(np.round(v_meas[ks], 5).tolist()),
        )


def run_trial(leg: LegSpec, geometry: SwingGeometry, duration_s: float, params: FastParams | None = None,
              cancel=None) -> TrialResult:
    """Simulate and judge one swing of ``duration_s`` [s] (convenience wrapper over :class:`TrialRunner`)."""
    return TrialRunner(leg, geometry, params or FastParams()).run(duration_s, cancel)
