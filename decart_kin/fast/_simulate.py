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
from typing import Any, Literal, Protocol

import numpy as np

from ..errors import Cancelled
from ._controller import BIG, TaskSpaceQP
from ._geometry import SwingGeometry
from ._leg_spec import LegSpec
from ._params import FastParams
from ._swing import CubicSwing

#: Reference samples evaluated before the loop; the rest only when a trial runs past them (failing trials
#: stop within a few tens of steps of lift-off).
FIRST_CHUNK = 48
#: A limit reached in a trial: a joint's torque or speed, or (``ankle_limits=rods``) an ankle motor's.
SaturationKind = Literal["torque", "velocity", "motor_torque", "motor_velocity"]


@dataclass(frozen=True)
class Saturation:
    """A limit that was reached during a trial.

    Attributes:
        kind: ``torque`` / ``velocity`` of a joint, or ``motor_torque`` / ``motor_velocity`` of an ankle
            motor (``ankle_limits=rods``; then ``joint`` names the motor).
        joint: the joint (or motor) name.
        first_s, last_s: first and last time at the limit [s]. steps: control steps at the limit.
        rod_set: for an ankle motor: the rod set (``front`` / ``rear``) carrying the load at first_s.
    """

    kind: SaturationKind
    joint: str
    first_s: float
    last_s: float
    steps: int
    rod_set: str | None = None

    def to_dict(self) -> dict:
        """JSON form (``rod_set`` only for an ankle motor)."""
        d: dict = {"kind": self.kind, "joint": self.joint, "first_s": self.first_s, "last_s": self.last_s,
                   "steps": self.steps}
        if self.rod_set is not None:
            d["rod_set"] = self.rod_set
        return d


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
        q_rad: the joint vector (model q order, :attr:`LegSpec.joint_names`) [rad] at each ``t_s``
            (not in :meth:`to_dict`: :class:`~decart_kin.fast.FastResult` exports the FAST trial's).
        tau_nm, qd_radps: each joint's applied torque [N·m] and speed [rad/s] (velocity order) at each
            ``t_s``; v_err_mps: |v_foot - v_ref| [m/s] at each ``t_s`` (not in :meth:`to_dict`; for the
            limit chart, :func:`decart_kin.fast.plot.limit_chart`).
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
    q_rad: tuple[tuple[float, ...], ...] = field(default=(), repr=False, compare=False)
    tau_nm: tuple[tuple[float, ...], ...] = field(default=(), repr=False, compare=False)
    qd_radps: tuple[tuple[float, ...], ...] = field(default=(), repr=False, compare=False)
    v_err_mps: tuple[float, ...] = field(default=(), repr=False, compare=False)
    max_loop_residual_m: float | None = None

    def to_dict(self, profiles: bool = True) -> dict:
        """JSON form of the trial (``profiles``: with the foot-speed profiles)."""
        d: dict[str, Any] = {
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
        if self.max_loop_residual_m is not None:
            d["max_loop_residual_m"] = self.max_loop_residual_m
        if profiles:
            d["t_s"], d["v_ref_mps"], d["v_mps"] = list(self.t_s), list(self.v_ref_mps), list(self.v_mps)
        return d


class CancelFlag(Protocol):
    """Anything with ``is_set()`` (a :class:`threading.Event`)."""

    def is_set(self) -> bool:
        """True once the run must stop."""
        ...


#: What a caller passes to stop a run: an Event (``is_set()``), a callable returning True to stop, or None.
Cancel = CancelFlag | Callable[[], bool] | None


def check_cancel(cancel: Cancel) -> None:
    """Raise Cancelled when ``cancel`` (an Event or a callable) says so."""
    if cancel is None:
        return
    hit = cancel.is_set() if hasattr(cancel, "is_set") else cancel()
    if hit:
        raise Cancelled("FAST cancelled by the caller")


class PostureTarget:
    """The posture target of the controller, following the start-pose rule (docs/fast.md).

    ``posture="neutral"``: the hip pitch and the knee toward their neutral values; every other joint
    toward its value in the start pose, moving to its value in the end pose with the horizontal phase
    of the swing, ``s(t) = 3 τ² - 2 τ³``. Under ``leg_tilt`` those joints sit at their neutral values at
    start and end, so the target is the neutral pose; under ``flat`` it follows the flat-foot ankle
    angles. ``posture="start"``: the start pose, constant.
    """

    def __init__(self, leg: LegSpec, geometry: SwingGeometry, params: FastParams):
        """Set up from the arguments (see the class docstring)."""
        m = leg.model
        self.model = m
        if params.posture == "start":
            self.base = np.array(geometry.q_start, dtype=float)
            self.moving = False
            return
        base = leg.neutral_q
        swing_q = [m.joints[leg.hip_pitch_id].idx_q, m.joints[leg.knee_id].idx_q]
        keep = np.ones(m.nq, dtype=bool)
        keep[swing_q] = False
        self.keep = keep
        self.swing_q = swing_q
        qs, qe = np.asarray(geometry.q_start, float), np.asarray(geometry.q_end, float)
        self.q_start, self.q_end = qs, qe
        self.base = base.copy()
        self.base[keep] = qs[keep]
        self.moving = not (np.array_equal(qs[keep], base[keep]) and np.array_equal(qe[keep], base[keep]))
        if not self.moving:
            self.base = base

    def along(self, n: int, dt: float) -> np.ndarray | None:
        """The target at each of ``n`` steps of ``dt`` [s] ((n, nq)), or None when it is constant."""
        if not self.moving:
            return None
        import pinocchio as pin

        tau = np.arange(n) / max(n, 1)
        s = 3 * tau**2 - 2 * tau**3
        m = self.model
        out = np.empty((n, m.nq))
        vec = m.nq == m.nv
        for k in range(n):
            qk = (self.q_start + s[k] * (self.q_end - self.q_start) if vec
                  else pin.interpolate(m, self.q_start, self.q_end, float(s[k])))
            out[k] = np.where(self.keep, qk, self.base)
        return out


class TrialRunner:
    """Runs trials of one leg (controller and buffers allocated once; one runner per thread)."""

    def __init__(self, leg: LegSpec, geometry: SwingGeometry, params: FastParams):
        """Set up from the arguments (see the class docstring)."""
        import pinocchio as pin

        self.pin = pin
        self.leg = leg
        self.geometry = geometry
        self.params = params
        self.posture = PostureTarget(leg, geometry, params)
        if not geometry.foot_flat and params.foot_orientation_weight > 0:
            params = dataclasses.replace(params, foot_orientation_weight=0.0)  # leg_tilt: the foot tilts
        self.ctrl = self._controller(leg, params, self.posture.base, geometry.R_foot_ref)
        self.names = leg.joint_names
        self.constrained = False  #: the loop runner integrates through :meth:`advance`
        self.loop_residual = 0.0
        self.diverged = False  #: set by :meth:`advance` when the state leaves finite values

    def _controller(self, leg: LegSpec, params: FastParams, q_posture: np.ndarray, R_foot_ref):
        if params.ankle_limits == "rods":
            from .rod_limits import RodTaskSpaceQP

            return RodTaskSpaceQP(leg, params, q_posture, R_foot_ref=R_foot_ref)
        return TaskSpaceQP(leg, params, q_posture, R_foot_ref=R_foot_ref)

    def _motor_saturations(self, MU: np.ndarray, MV: np.ndarray, Q: np.ndarray, dt: float) -> list[Saturation]:
        return _motor_sats(self.ctrl, MU, MV, Q, dt)

    def advance(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, pb) -> tuple[np.ndarray, np.ndarray]:
        """One integration step of the constrained runner (the plain runner integrates inline)."""
        raise NotImplementedError  # pragma: no cover - only LoopTrialRunner sets ``constrained``

    def run(self, duration_s: float, cancel: Cancel = None) -> TrialResult:
        """Simulate one swing of ``duration_s`` [s] and judge it."""
        P, G, ctrl, pin = self.params, self.geometry, self.ctrl, self.pin
        m = self.leg.model
        nv = m.nv
        dt = P.dt_s
        n = max(1, int(round(duration_s / dt)))
        T = n * dt
        swing = CubicSwing(G.p_start, G.p_end, G.up, G.apex_m, T)
        # the reference in two parts: the first FIRST_CHUNK steps, where failing trials stop, then the rest
        m0 = min(n + 1, FIRST_CHUNK)
        pr, vr, ar = swing.evaluate(np.arange(m0) * dt)
        q_posts = self.posture.along(n, dt)
        # per-step records, analysed after the loop (keeps the loop lean)
        VF = np.zeros((n + 1, 3))  # foot velocity [m/s]
        PF = np.zeros((n + 1, 3))  # foot position [m]
        TAU = np.zeros((n, nv))  # applied torques [N·m]
        V = np.zeros((n, nv))  # joint velocities after each step [rad/s]
        Q = np.zeros((n, m.nq))
        rods = P.ankle_limits == "rods"
        if rods:
            MU = np.zeros((n, nv))  # motor-space torques (leg_length motor, ankle motors a, b) [N·m]
            MV = np.zeros((n, 2))  # ankle motor speeds [rad/s]
        q = np.array(G.q_start, dtype=float)
        v = np.zeros(nv)
        tau_max = ctrl.tau_max
        neg_tau_max = -tau_max
        vtol2 = P.velocity_tolerance_mps ** 2
        failed_k = -1
        relaxed = qp_fail = 0
        sub = P.sim_substeps
        h_dt = dt / sub
        vec = m.nq == m.nv
        from scipy.linalg import lapack

        posv = lapack.dposv
        minimum, maximum = np.minimum, np.maximum
        build, solve = ctrl.build, ctrl.solve
        early = P.early_stop
        k_done = n
        for k in range(n):
            if k == m0:
                rest = swing.evaluate(np.arange(m0, n + 1) * dt)
                pr, vr, ar = (np.concatenate([a, b]) for a, b in zip((pr, vr, ar), rest, strict=True))
            if k & 63 == 0:
                check_cancel(cancel)
            pb = build(q, v, pr[k], vr[k], ar[k], None if q_posts is None else q_posts[k])
            VF[k] = pb.v_foot
            PF[k] = pb.p_foot
            ev = pb.v_foot - vr[k]
            if failed_k < 0 and ev @ ev > vtol2:
                failed_k = k
                if early:
                    k_done = k
                    break
            sol = solve(pb)
            if sol.relaxed:
                relaxed += 1
            if not sol.ok:
                qp_fail += 1
            if rods:
                tau, MU[k] = ctrl.clip(sol.tau, pb)
            else:
                tau = minimum(maximum(sol.tau, neg_tau_max), tau_max)
            TAU[k] = tau
            if self.constrained:
                q, v = self.advance(q, v, tau, pb)
                if self.diverged:
                    failed_k = k if failed_k < 0 else failed_k
                    k_done = k
                    break
            elif sub == 1:
                v = v + posv(pb.M, tau - pb.h)[1] * dt  # a = M⁻¹(τ − h), M symmetric positive definite
                q = q + v * dt if vec else pin.integrate(m, q, v * dt)
            else:
                for _ in range(sub):
                    Mk = pin.crba(m, ctrl.data, q, pin.Convention.WORLD)
                    hk = pin.nle(m, ctrl.data, q, v)
                    v = v + posv(Mk, tau - hk)[1] * h_dt
                    q = q + v * h_dt if vec else pin.integrate(m, q, v * h_dt)
            V[k] = v
            Q[k] = q
            if rods:
                MV[k] = pb.Jm_rods @ v
        end_err = None
        if len(pr) < n + 1 and k_done == n:  # n == m0: the loop ended before the second part
            rest = swing.evaluate(np.arange(len(pr), n + 1) * dt)
            pr, vr, ar = (np.concatenate([a, b]) for a, b in zip((pr, vr, ar), rest, strict=True))
        last = k_done  # rows 0..last of VF/PF are filled
        if k_done == n:
            p, vf, _, _ = ctrl.kinematics(q, v)
            VF[n], PF[n] = vf, p
            ev = vf - vr[n]
            if failed_k < 0 and ev @ ev > vtol2:
                failed_k = n
            d = p - G.p_end
            end_err = math.sqrt(d @ d)
        else:
            VF[last], PF[last] = pb.v_foot, pb.p_foot
        ev = VF[: last + 1] - vr[: last + 1]
        verr = np.sqrt(np.einsum("ij,ij->i", ev, ev))
        ep = PF[: last + 1] - pr[: last + 1]
        worst_v = float(verr.max())
        worst_p = float(np.sqrt(np.einsum("ij,ij->i", ep, ep)).max())
        steps = k_done
        TAU, V, Q = TAU[:steps], V[:steps], Q[:steps]
        excess = 0.0
        if steps and vec:
            excess = max(0.0, float((ctrl.q_min - Q).max()), float((Q - ctrl.q_max).max()))
        tol_end = P.end_tolerance_frac * G.swing_length_m
        vtol = P.velocity_tolerance_mps
        reasons = []
        if self.diverged:
            reasons.append(f"the simulation diverged at t = {k_done * dt:.3f} s")
        elif failed_k >= 0:
            reasons.append(f"foot velocity error above {vtol:g} m/s at t = {failed_k * dt:.3f} s")
        if end_err is not None and end_err > tol_end:
            reasons.append(f"foot ends {end_err * 1000:.1f} mm from its destination (allowed {tol_end * 1000:.1f} mm)")
        sats = []
        abs_tau, abs_v = np.abs(TAU), np.abs(V)
        kinds: tuple[tuple[SaturationKind, np.ndarray, np.ndarray], ...] = (
            ("torque", abs_tau, tau_max), ("velocity", abs_v, ctrl.v_max))
        for kind, absx, lim in kinds:
            hit = absx >= lim * (1 - 1e-4)
            for i in np.nonzero(hit.any(axis=0) & (lim < BIG))[0]:  # only the joints that reached a limit
                ks = np.nonzero(hit[:, i])[0]
                sats.append(Saturation(kind, self.names[i], round(ks[0] * dt, 9), round(ks[-1] * dt, 9), len(ks)))
        if rods and steps:
            sats += self._motor_saturations(MU[:steps], MV[:steps], Q, dt)
        sats.sort(key=lambda x: (-x.steps, x.first_s))
        peak_tau = abs_tau.max(axis=0) if steps else np.zeros(nv)
        peak_v = abs_v.max(axis=0) if steps else np.zeros(nv)
        stride = max(1, int(round(P.profile_dt_s / dt)))
        ks = np.arange(0, last + 1, stride)
        if ks[-1] != last:
            ks = np.append(ks, last)
        # q at t = k dt: the start pose for k = 0, else the state after step k - 1 (only the sampled rows)
        q_s = np.empty((len(ks), m.nq))
        q_s[ks == 0] = G.q_start
        q_s[ks > 0] = Q[ks[ks > 0] - 1]
        # joint speed at t = k dt (after step k - 1; 0 at the start) and the torque applied over step k
        qd_s = np.zeros((len(ks), nv))
        qd_s[ks > 0] = V[ks[ks > 0] - 1]
        tau_s = TAU[np.minimum(ks, max(steps - 1, 0))] if steps else np.zeros((len(ks), nv))
        loop_res = None
        if self.constrained:
            loop_res = float(self.loop_residual)
        return TrialResult(
            duration_s=round(T, 9),
            passed=not reasons,
            end_error_m=end_err,
            end_tolerance_m=tol_end,
            worst_velocity_error_mps=worst_v,
            worst_position_error_m=worst_p,
            failed_at_s=None if failed_k < 0 else round(failed_k * dt, 9),
            stopped_early=k_done < n,
            reason="; ".join(reasons),
            steps=steps,
            relaxed_steps=int(relaxed),
            qp_failures=int(qp_fail),
            position_limit_excess_rad=float(excess),
            saturations=tuple(sats),
            peak_torque_nm={nm: round(float(x), 6) for nm, x in zip(self.names, peak_tau, strict=True)},
            peak_speed_radps={nm: round(float(x), 6) for nm, x in zip(self.names, peak_v, strict=True)},
            t_s=tuple(np.round(ks * dt, 6).tolist()),
            v_ref_mps=tuple(np.round(np.linalg.norm(vr[ks], axis=1), 5).tolist()),
            v_mps=tuple(np.round(np.linalg.norm(VF[ks], axis=1), 5).tolist()),
            q_rad=tuple(map(tuple, q_s.tolist())),
            max_loop_residual_m=loop_res,
            tau_nm=tuple(map(tuple, np.round(tau_s, 5).tolist())),
            qd_radps=tuple(map(tuple, np.round(qd_s, 5).tolist())),
            v_err_mps=tuple(np.round(np.linalg.norm(VF[ks] - vr[ks], axis=1), 6).tolist()),
        )


def _motor_sats(ctrl, MU: np.ndarray, MV: np.ndarray, Q: np.ndarray, dt: float) -> list[Saturation]:
    """Saturations of the leg-length and ankle motors (``ankle_limits=rods``), with the ankle's rod set."""
    from .rod_limits import ANKLE_MOTORS, LEG_LENGTH_MOTOR

    out = []
    cols = ((ctrl.i_ll, LEG_LENGTH_MOTOR), (ctrl.i_r, ANKLE_MOTORS[0]), (ctrl.i_p, ANKLE_MOTORS[1]))
    for col, motor in cols:
        lim = ctrl.lim[col]
        ks = np.nonzero(np.abs(MU[:, col]) >= lim * (1 - 1e-4))[0]
        if len(ks) and lim < BIG:
            rs = ctrl.rod_set(Q[ks[0]], motor) if motor in ANKLE_MOTORS else None
            out.append(Saturation("motor_torque", motor, round(ks[0] * dt, 9), round(ks[-1] * dt, 9), len(ks), rs))
    for j, motor in enumerate(ANKLE_MOTORS):
        lim = ctrl.mv_max[j]
        ks = np.nonzero(np.abs(MV[:, j]) >= lim * (1 - 1e-4))[0]
        if len(ks) and lim < BIG:
            out.append(Saturation("motor_velocity", motor, round(ks[0] * dt, 9), round(ks[-1] * dt, 9), len(ks),
                                  ctrl.rod_set(Q[ks[0]], motor)))
    return out


def run_trial(leg: LegSpec, geometry: SwingGeometry, duration_s: float, params: FastParams | None = None,
              cancel: Cancel = None) -> TrialResult:
    """Simulate and judge one swing of ``duration_s`` [s] (convenience wrapper over :class:`TrialRunner`)."""
    return TrialRunner(leg, geometry, params or FastParams()).run(duration_s, cancel)
