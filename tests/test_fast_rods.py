"""``ankle_limits=rods``: the ankle motors' torque box through the rod Jacobian, a pose-dependent polytope."""

from __future__ import annotations

import numpy as np
import pytest

from decart_kin.errors import InvalidInput
from decart_kin.fast import FastParams, TrialRunner, fast_for_design, leg_for_design
from decart_kin.fast._geometry import geometry_for
from decart_kin.fast.rod_limits import ANKLE_MOTORS, RodTaskSpaceQP

COARSE = FastParams(resolution_s=0.004, ankle_limits="rods")


def test_motor_map_matches_the_rod_solver_by_finite_differences(design):
    """Jm (ankle motor speeds per joint speed) against finite differences of the solver's motor angles."""
    from decart_kin.rods import solve_rods

    leg = leg_for_design(design)
    ctrl = RodTaskSpaceQP(leg, COARSE, leg.neutral_q)
    q = leg.neutral_q.copy()
    names = list(leg.joint_names)
    q[names.index("leg_length")], q[names.index("ankle_roll")], q[names.index("ankle_pitch")] = -0.5, 0.15, -0.3
    _, Jm = ctrl.motor_map(q)
    eps = 1e-6
    for j in ("leg_length", "ankle_roll", "ankle_pitch"):
        i = names.index(j)
        hi, lo = q.copy(), q.copy()
        hi[i] += eps
        lo[i] -= eps
        m_hi = solve_rods(design, hi[ctrl.iq[0]], hi[ctrl.iq[1]], hi[ctrl.iq[2]]).motor_angles
        m_lo = solve_rods(design, lo[ctrl.iq[0]], lo[ctrl.iq[1]], lo[ctrl.iq[2]]).motor_angles
        np.testing.assert_allclose((m_hi - m_lo) / (2 * eps), Jm[:, i], atol=1e-6)
    # virtual power: motor-space torques T τ do the same work as τ at any joint speed
    T, _ = ctrl.motor_map(q)
    rng = np.random.default_rng(1)
    tau, qd = rng.normal(size=6), rng.normal(size=6)
    mu = T @ tau
    i_ll = names.index("leg_length")
    motor_power = mu[[ctrl.i_r, ctrl.i_p]] @ (Jm @ qd) + mu[i_ll] * qd[i_ll]
    others = [k for k in range(6) if k not in (i_ll, ctrl.i_r, ctrl.i_p)]
    assert motor_power + mu[others] @ qd[others] == pytest.approx(tau @ qd)


def _weak(design, effort=1.0):
    return design.with_values({"ankle_motor_a.effort": effort, "ankle_motor_b.effort": effort})


def test_polytope_holds_at_every_step_and_binds_when_an_ankle_motor_is_weak(design):
    d = _weak(design)
    leg = leg_for_design(d)
    P = COARSE.replace(early_stop=False)
    runner = TrialRunner(leg, geometry_for(leg, P), P)
    ctrl = runner.ctrl
    seen = []
    clip, solve = ctrl.clip, ctrl.solve
    relaxed = []

    def record_solve(pb):
        sol = solve(pb)
        relaxed.append(sol.relaxed)
        return sol

    def record(tau, pb):
        seen.append((pb.T_rods @ tau, pb.C @ np.linalg.solve(pb.M, tau - pb.h), pb.l, pb.u, relaxed[-1]))
        return clip(tau, pb)

    ctrl.clip, ctrl.solve = record, record_solve
    res = runner.run(0.2)
    assert res.steps == 200 and len(seen) == 200
    lim = ctrl.lim
    at_limit = 0
    n = len(lim)
    for mu, cx, lo, hi, was_relaxed in seen:
        assert np.all(np.abs(mu) <= lim * (1 + 1e-6) + 1e-9)  # the QP's torques lie in the motor box
        rows = n if was_relaxed else len(cx)  # a relaxed step keeps the torque rows, drops the speed rows
        assert np.all(cx[:rows] >= lo[:rows] - 1e-6) and np.all(cx[:rows] <= hi[:rows] + 1e-6)
        at_limit += int(np.any(np.abs(mu[[ctrl.i_r, ctrl.i_p]]) >= lim[[ctrl.i_r, ctrl.i_p]] * (1 - 1e-6)))
    assert at_limit >= 10  # the ankle motors' box is active
    sats = [s for s in res.saturations if s.joint in ANKLE_MOTORS]
    assert sats and all(s.kind in ("motor_torque", "motor_velocity") and s.rod_set in ("front", "rear")
                        for s in sats)


def test_the_json_names_the_motor_and_the_rod_set(design):
    res = fast_for_design(_weak(design), params=COARSE)
    d = res.to_dict()
    assert d["limiting"]["kind"] == "motor_torque" and d["limiting"]["joint"] in ANKLE_MOTORS
    assert d["limiting"]["rod_set"] in ("front", "rear")
    assert d["parameters"]["ankle_limits"] == "rods"


def test_joint_limits_unchanged_and_rods_do_not_bind_on_the_default_design(design):
    joint = fast_for_design(design, params=FastParams(resolution_s=0.004))
    rods = fast_for_design(design, params=COARSE)
    assert joint.to_dict()["parameters"]["ankle_limits"] == "joint"
    assert joint.fast_s == rods.fast_s  # the 35 N·m ankle motors never saturate in the default swing
    assert not any(s.joint in ANKLE_MOTORS for t in rods.trials for s in t.saturations)


@pytest.mark.parametrize("serial", [True])
def test_rods_refused_where_there_are_none(design, serial):
    with pytest.raises(InvalidInput, match="ankle_limits=rods needs the DecARt leg"):
        fast_for_design(design, serial=serial, params=COARSE)
