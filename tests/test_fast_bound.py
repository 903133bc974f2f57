"""The controller-free bound ``fast_bound_s`` and FAST's definition (one answer whatever the start).

The bound is checked against independent computations: a brute-force time-scaling of the reference path
(torques from ``crba``/``nle`` at q̇ = q'/T, q̈ = q''/T², scanned over T), scipy's LP solver at every
sample, and the dynamics the optimal point must satisfy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from decart_kin.fast import FastParams, fast_for_design, fast_for_leg, leg_for_design, leg_from_urdf, scan
from decart_kin.fast import bound as B
from decart_kin.fast._geometry import geometry_for
from decart_kin.fast._search import default_runner, non_monotone_pairs
from decart_kin.fast.peers import PEERS, peer_path, peers_dir

P = FastParams()
CASSIE_LEG = ("left-hip-roll", "left-hip-yaw", "left-hip-pitch", "left-knee", "left-shin", "left-tarsus", "left-foot")
#: The design of issue 22: pass/fail is not monotone in T near its FAST (0.135 passes, 0.136 fails).
ISSUE_22 = {"leg_length_motor.velocity": 20.0, "leg_pitch_motor.effort": 150.0}


def _runner(leg, params=P):
    return default_runner(leg)(leg, geometry_for(leg, params), params)


def _legs(design):
    out = {"DecARt": leg_for_design(design), "DecARt-S": leg_for_design(design, serial=True)}
    for name, s in PEERS.items():
        p = peer_path(name)
        if p is not None:
            out[name] = leg_from_urdf(p, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint)
    cassie = peers_dir() / "cassie" / "cassie_fixed.xml"
    if cassie.is_file():
        out["Cassie"] = leg_from_urdf(cassie, "left-foot", "left-hip-pitch", CASSIE_LEG, "left-knee")
    return out


def _brute_force_reference_bound(leg, runner, path) -> float:
    """Shortest T at which the reference's own accelerations keep every torque and speed within limits.

    Independent of the closed form: at each T the joint speeds and accelerations are q'/T and q''/T²,
    the torques M(q) q̈ + nle(q, q̇) recomputed by Pinocchio, checked against the controller's limits; the
    shortest feasible T is bisected (feasibility is monotone in T, which the scan below also checks).
    """
    import pinocchio as pin

    m = leg.model
    d = m.createData()
    tau_max, v_max = runner.ctrl.tau_max, runner.ctrl.v_max

    def ok(T: float) -> bool:
        for k in range(len(path.tau)):
            qd, qdd = path.dq[k] / T, path.ddq[k] / T**2
            tau = pin.crba(m, d, path.q[k], pin.Convention.WORLD) @ qdd + pin.nle(m, d, path.q[k], qd)
            if np.any(np.abs(tau) > tau_max * (1 + 1e-12)) or np.any(np.abs(qd) > v_max * (1 + 1e-12)):
                return False
        return True

    Ts = np.linspace(0.05, 1.0, 40)
    verdicts = [ok(T) for T in Ts]
    assert verdicts == sorted(verdicts), "feasibility of the reference is monotone in T"
    lo, hi = Ts[verdicts.index(True) - 1], Ts[verdicts.index(True)]
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def test_closed_form_matches_a_brute_force_time_scaling(design):
    leg = leg_for_design(design, serial=True)
    r = _runner(leg)
    b = B.fast_bound(r)
    path = B.reference_path(leg, r.geometry, False)
    brute = _brute_force_reference_bound(leg, r, path)
    assert b.reference_accel_bound_s == pytest.approx(brute, rel=1e-5)
    # the leg's redundancy only lowers it, and the reference path puts the foot on the swing
    assert b.fast_bound_s <= b.reference_accel_bound_s
    assert path.ik_residual_m < 1e-9


def test_lp_matches_scipy_and_the_dynamics_at_every_sample(design):
    """Vertex enumeration against HiGHS at every sample; the optimum satisfies M a + h = τ within the limits."""
    from scipy.optimize import linprog

    leg = leg_for_design(design)
    r = _runner(leg)
    path = B.reference_path(leg, r.geometry, False)
    names = list(leg.joint_names)
    worst_T = 0.0
    for k in range(len(path.tau)):
        Aeq, beq, rows, speeds, a, Jr = B._sample_terms(leg, r.ctrl, path, k, names)
        packed = B._pack(rows, Aeq.shape[1])
        u_v = B._speed_cap(speeds)[0]
        cap = min(u_v, B.U_CAP)
        u, x, _ = B.lp_max_u(Aeq, beq, packed, cap)
        R, g, lim, _ = packed
        n = Aeq.shape[1]
        c = np.zeros(n)
        c[-1] = -1.0
        ref = linprog(c, A_ub=np.vstack([R, -R]), b_ub=np.concatenate([lim - g, lim + g]), A_eq=Aeq, b_eq=beq,
                      bounds=[(None, None)] * (n - 1) + [(0.0, cap)], method="highs")
        assert ref.status == 0
        assert u == pytest.approx(ref.x[-1], rel=1e-6)
        # the optimum by the dynamics: a = y/u gives the foot the reference acceleration with every torque in range
        y = x[: leg.model.nv] / u
        tau = path.M[k] @ y + path.c[k] + path.g[k] / u
        assert np.all(np.abs(tau) * u <= r.ctrl.tau_max * (1 + 1e-7))
        assert path.J[k] @ y == pytest.approx(path.J[k] @ path.ddq[k], abs=1e-8)
        worst_T = max(worst_T, 1 / math.sqrt(u))
    assert B.fast_bound(r).fast_bound_s == pytest.approx(worst_T, abs=2e-6)  # the pruning skips no binding sample


def test_bound_converges_with_the_samples(design):
    leg = leg_for_design(design, serial=True)  # a velocity-limited bound: the peak between samples matters
    r = _runner(leg)
    fine = B._bound_of_path(leg, r.ctrl, B.reference_path(leg, r.geometry, False, n=401), "leg")
    coarse = B.fast_bound(r)
    assert coarse.kind == fine.kind == "velocity" and coarse.joint == fine.joint == "knee"
    assert coarse.fast_bound_s == pytest.approx(fine.fast_bound_s, rel=1e-3)


def test_rods_bound_uses_the_ankle_motors(design):
    leg = leg_for_design(design)
    joint = B.fast_bound(_runner(leg))
    weak = P.replace(ankle_limits="rods")
    rods = B.fast_bound(_runner(leg, weak))
    assert rods.fast_bound_s is not None and rods.fast_bound_s > 0
    one_nm = design.with_values({"ankle_motor_a.effort": 1.0, "ankle_motor_b.effort": 1.0})
    tiny = B.fast_bound(_runner(leg_for_design(one_nm), weak))
    # 1 N·m motors take the ankle's help away from the hip: the bound rises and the motors are active limits
    assert tiny.fast_bound_s is not None and tiny.fast_bound_s > 1.2 * joint.fast_bound_s
    assert {"ankle_motor_a", "ankle_motor_b"} <= set(tiny.active)


def test_fast_is_at_least_the_bound_or_the_fast_trial_saturates_its_limit(design):
    """On every leg: FAST ≥ the bound, or the controller passes by saturating the bound's limit within the tolerances.

    The bound assumes exact tracking; the acceptance test allows 0.1 m/s of velocity error, so a controller
    that saturates the binding limit for a few ms and lags can pass below it (T1 and Cassie do).
    """
    for name, leg in _legs(design).items():
        res = fast_for_leg(leg, P)
        assert res.fast_s is not None and res.fast_bound_s is not None, name
        if res.fast_s >= res.fast_bound_s:
            continue
        fast_trial = next(t for t in res.trials if t.duration_s == res.fast_s)
        hit = {(s.kind, s.joint) for s in fast_trial.saturations}
        assert (res.bound.kind, res.bound.joint) in hit, (name, res.fast_s, res.fast_bound_s, hit)


def test_fast_is_the_first_pass_above_the_floor(design):
    res = fast_for_design(design, params=P)
    r = P.resolution_s
    tried = {round(t.duration_s / r): t.passed for t in res.trials}
    n_floor, n_fast = round(res.floor_s / r), round(res.fast_s / r)
    assert n_floor < n_fast and res.floor_s <= res.fast_bound_s
    assert all(k in tried and not tried[k] for k in range(n_floor, n_fast))  # every duration from the floor fails
    assert tried[n_fast]


@pytest.mark.parametrize("serial", [False, True])
def test_issue_design_gives_one_fast_cold_warm_and_from_any_guess(design, serial):
    d = design.with_values(ISSUE_22)
    cold = fast_for_design(d, serial=serial, params=P)
    others = [fast_for_design(d, serial=serial, params=P, hint_s=h) for h in (cold.fast_s, 0.3, 0.05)]
    others += [fast_for_design(d, serial=serial, params=P.replace(t_guess_s=g)) for g in (0.135, 0.3, 0.05)]
    assert {o.fast_s for o in others} == {cold.fast_s}
    assert all(o.non_monotone == () for o in others)


def test_issue_design_non_monotone_pair_is_found_and_fast_unchanged(design):
    d = design.with_values(ISSUE_22)
    plain = fast_for_design(d, params=P)
    checked = fast_for_design(d, params=P.replace(monotone_check_s=0.005))
    assert checked.fast_s == plain.fast_s == 0.135
    assert checked.non_monotone == ((0.135, 0.136),)
    assert checked.to_dict()["non_monotone"] == [[0.135, 0.136]]
    # the same pair from a scan (the trials do not depend on the order they are run in)
    trials = scan(leg_for_design(d), [0.134, 0.135, 0.136, 0.137], P)
    assert non_monotone_pairs(trials) == [(0.135, 0.136)]


def test_warm_and_cold_studies_give_identical_fast_columns(tmp_path, design):
    """A tiny study through the issue's non-monotone design: the parquet FAST columns agree, warm or cold."""
    import pyarrow.parquet as pq

    from decart_kin.study import LocalPool, run_study, space_from_args

    grid = ["leg_length_motor.velocity=20:20:1", "leg_pitch_motor.effort=145:155:3"]
    cols = {}
    pool = LocalPool(1)
    try:
        for warm in (True, False):
            out = tmp_path / ("warm" if warm else "cold")
            run_study(space_from_args(vary=grid), out, params=P, backend=pool, warm=warm, progress=False)
            t = pq.read_table(out / "results.parquet").to_pylist()
            t.sort(key=lambda row: row["index"])
            cols[warm] = [(row["fast_decart_s"], row["fast_serial_s"], row["trials_decart"], row["trials_serial"])
                          for row in t]
    finally:
        pool.close()
    assert cols[True] == cols[False]
    assert (0.135, ) == tuple(row[0] for row in cols[True] if row[0] == 0.135)  # the issue's point is in the study
