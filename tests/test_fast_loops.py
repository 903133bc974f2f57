"""FAST on a leg with closed loops (Cassie, read from ../shared/peers): model, QP, simulation, CLI.

Independent checks: the leg-only model against the full MJCF model (mass matrix, loop anchors through
the full model's own kinematics), the QP solution against the equations of motion it must satisfy,
and a loop-free leg through the constrained path against the plain path.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from decart_kin.cli import main
from decart_kin.fast import CubicSwing, FastParams, fast_for_leg, leg_for_design, leg_from_urdf
from decart_kin.fast._geometry import geometry_for
from decart_kin.fast.constrained import LoopTrialRunner
from decart_kin.fast.peers import peers_dir

CASSIE = peers_dir() / "cassie" / "cassie_fixed.xml"
LEG = "left-hip-roll,left-hip-yaw,left-hip-pitch,left-knee,left-shin,left-tarsus,left-foot"
ARGS = ["--urdf", str(CASSIE), "--foot-frame", "left-foot", "--hip-pitch-joint", "left-hip-pitch",
        "--leg-joints", LEG, "--knee-joint", "left-knee"]
needs_cassie = pytest.mark.skipif(not CASSIE.is_file(), reason="../shared/peers/cassie absent")


def cassie(springs: str = "rigid"):
    return leg_from_urdf(CASSIE, "left-foot", "left-hip-pitch", LEG, "left-knee", springs=springs)


@needs_cassie
def test_cassie_leg_model_loops_and_actuators():
    leg = cassie()
    assert len(leg.loops) == 2 and leg.locked_joints == ("left-shin", "left-heel-spring")
    assert leg.actuated_joints == ("left-hip-roll", "left-hip-yaw", "left-hip-pitch", "left-knee", "left-foot")
    lim = {a.joint: a for a in leg.actuator_limits()}
    # torque = gear × ctrlrange, speed = no-load rpm / gear (the <actuator> block of the file)
    assert lim["left-hip-pitch"].effort_nm == pytest.approx(16 * 12.2)
    assert lim["left-hip-pitch"].velocity_radps == pytest.approx(1300 * 2 * math.pi / 60 / 16)
    assert lim["left-foot"].effort_nm == pytest.approx(50 * 0.9)
    assert lim["left-hip-roll"].velocity_radps == pytest.approx(2900 * 2 * math.pi / 60 / 25)
    assert all(a.source == "actuator" for a in lim.values())
    # the file's knee range [-164, -37] deg (Pinocchio 4.1 alone shifts it by -ref)
    m = leg.model
    kq = m.joints[leg.knee_id].idx_q
    assert m.lowerPositionLimit[kq] == pytest.approx(math.radians(-164))
    assert m.upperPositionLimit[kq] == pytest.approx(math.radians(-37))


@needs_cassie
def test_leg_model_matches_the_full_model():
    """Mass matrix and loop anchors of the leg-only model equal the full MJCF model's at the same pose."""
    import pinocchio as pin

    leg = cassie()
    full, cons = pin.buildModelAndLegacyConstraintsFromMJCF(str(CASSIE))
    g = geometry_for(leg, FastParams())
    q_full = next(np.array(e.data()) for e in full.referenceConfigurations if e.key() == "qpos0")
    m = leg.model
    for j in range(1, m.njoints):
        jm, fj = m.joints[j], full.joints[full.getJointId(m.names[j])]
        q_full[fj.idx_q:fj.idx_q + fj.nq] = g.q_start[jm.idx_q:jm.idx_q + jm.nq]
    Mf = pin.crba(full, full.createData(), q_full, pin.Convention.WORLD)
    iv = [full.joints[full.getJointId(m.names[j])].idx_v + k for j in range(1, m.njoints)
          for k in range(m.joints[j].nv)]
    Mr = pin.crba(m, m.createData(), g.q_start, pin.Convention.WORLD)
    np.testing.assert_allclose(Mr, Mf[np.ix_(iv, iv)], atol=1e-9)
    # the two left-leg loops close at the start pose in the full model's own kinematics
    d = full.createData()
    pin.forwardKinematics(full, d, q_full)
    left = [c for c in cons if full.names[c.joint1_id].startswith("left")]
    for c in left:
        pa = (d.oMi[c.joint1_id] * c.joint1_placement).translation
        pb = (d.oMi[c.joint2_id] * c.joint2_placement).translation
        assert np.linalg.norm(pa - pb) < 1e-7


@needs_cassie
def test_stretched_length_is_the_most_extended_knee_with_loops_closed():
    g = geometry_for(cassie(), FastParams())
    assert g.knee_stretched_rad == pytest.approx(math.radians(-37), abs=1e-6)  # the knee's range end
    assert g.stretched_length_m == pytest.approx(0.981, abs=0.001)  # peers README: 0.981 m at -37 deg


def _steps(leg, P, T=0.4, n=60):
    """(controller, list of (problem, solution)) of n closed-loop steps of a swing of duration T."""
    from decart_kin.fast.constrained import constrained_step

    g = geometry_for(leg, P)
    r = LoopTrialRunner(leg, g, P)
    c = r.ctrl
    sw = CubicSwing(g.p_start, g.p_end, g.up, g.apex_m, T)
    q, v = g.q_start.copy(), np.zeros(leg.model.nv)
    out = []
    for k in range(n):
        pr, vr, ar = sw.evaluate(np.array([k * P.dt_s]))
        pb = c.build(q, v, pr[0], vr[0], ar[0])
        sol = c.solve(pb)
        out.append((pb, sol))
        q, v, _, _ = constrained_step(c, q, v, np.clip(sol.tau, -c.tau_max, c.tau_max), P.dt_s, pb.M, pb.h)
    return c, out


@needs_cassie
def test_qp_solution_satisfies_the_loops_and_the_equations_of_motion():
    import pinocchio as pin

    leg = cassie()
    c, steps = _steps(leg, FastParams())
    m = leg.model
    d = m.createData()
    act = np.array(leg.actuated_v)
    assert c.rank == 5  # 6 loop rows, one redundant (the planar plantar 4-bar)
    for pb, sol in steps:
        assert sol.ok
        np.testing.assert_allclose(pb.J_c @ sol.a, pb.rhs_c, atol=1e-6)  # J_c a + γ = -Kp e - Kd ė
        assert np.all(sol.tau[~act] == 0.0)
        assert np.all(np.abs(sol.tau[act]) <= c.tau_max[act] * (1 + 1e-6))
        # M a + h = τ + J_cᵀ λ with M, h recomputed here (fresh data) and J_c from the full rows
        M = pin.crba(m, d, pb.q, pin.Convention.WORLD)
        h = pin.nle(m, d, pb.q, pb.v)
        np.testing.assert_allclose(M @ sol.a + h, sol.tau + pb.J_c.T @ sol.lam, atol=1e-5)


@needs_cassie
def test_constraint_jacobian_by_finite_differences():
    from decart_kin.fast.loops import loop_terms

    leg = cassie()
    import pinocchio as pin

    g = geometry_for(leg, FastParams())
    d = leg.model.createData()
    rng = np.random.default_rng(3)
    dv = rng.normal(size=leg.model.nv)
    e0, J, _ = loop_terms(leg, d, g.q_start)
    eps = 1e-7
    e1, _, _ = loop_terms(leg, d, pin.integrate(leg.model, g.q_start, eps * dv))
    np.testing.assert_allclose((e1 - e0) / eps, J @ dv, atol=1e-5)


@needs_cassie
def test_simulation_keeps_the_loops_closed_in_a_swing():
    leg = cassie()
    P = FastParams(early_stop=False)
    t = LoopTrialRunner(leg, geometry_for(leg, P), P).run(0.35)
    assert t.passed and t.qp_failures == 0 and t.steps == 350
    assert t.max_loop_residual_m is not None and 0 < t.max_loop_residual_m < 2e-4  # bounded, ≪ 1 mm


@needs_cassie
@pytest.mark.parametrize("springs", ["rigid", "compliant"])
def test_free_fall_keeps_the_loops_closed_and_the_energy(springs):
    """Zero torque for 0.3 s from the start pose: loops closed, energy (+ spring energy) conserved."""
    import pinocchio as pin

    from decart_kin.fast.constrained import constrained_step
    from decart_kin.fast.loops import loop_residual

    leg = cassie(springs)
    P = FastParams(springs=springs)
    g = geometry_for(leg, P)
    c = LoopTrialRunner(leg, g, P).ctrl
    m = leg.model
    d = m.createData()

    def energy(q, v):
        M = pin.crba(m, d, q, pin.Convention.WORLD)
        return 0.5 * v @ M @ v + pin.computePotentialEnergy(m, d, q) + sum(
            0.5 * k * (q[iq] - rest) ** 2 for iq, _, k, rest, _ in c.springs)

    q, v = g.q_start.copy(), np.zeros(m.nv)
    e0, worst_e, worst_r, lost = energy(q, v), 0.0, 0.0, 0.0
    for _ in range(300):
        q, v, _, _ = constrained_step(c, q, v, np.zeros(m.nv), 1e-3)
        lost += sum(cd * v[iv] ** 2 for _, iv, _, _, cd in c.springs) * 1e-3  # spring damping's work
        worst_e = max(worst_e, abs(energy(q, v) + lost - e0))
        worst_r = max(worst_r, loop_residual(leg, d, q))
    assert np.abs(v).max() > 1.0  # it really fell
    assert worst_r < 1e-4
    assert worst_e < 0.02  # J; semi-implicit Euler, O(dt)
    assert (len(c.springs) == 2) == (springs == "compliant")


def test_loop_free_leg_gives_the_same_fast_through_the_loop_path(design):
    leg = leg_for_design(design)
    P = FastParams(resolution_s=0.002)
    plain = fast_for_leg(leg, P)
    looped = fast_for_leg(leg, P, runner_factory=LoopTrialRunner)
    assert plain.fast_s == looped.fast_s and plain.status == "ok"
    by_T = {t.duration_s: t for t in plain.trials}
    assert {t.duration_s for t in looped.trials} == set(by_T)  # the same trials, so every one is compared below
    for t in looped.trials:
        assert t.passed == by_T[t.duration_s].passed
        assert t.worst_velocity_error_mps == pytest.approx(by_T[t.duration_s].worst_velocity_error_mps, abs=1e-4)


@needs_cassie
def test_cassie_cli_json(capsys):
    rc = main(["fast", *ARGS, "--json"])
    out = capsys.readouterr().out
    assert rc == 0
    d = json.loads(out)
    assert d["constraints"] == 2 and 0 < d["max_loop_residual_m"] < 2e-4
    assert d["actuated_joints"] == ["left-hip-roll", "left-hip-yaw", "left-hip-pitch", "left-knee", "left-foot"]
    lim = {a["joint"]: a for a in d["actuator_limits"]}
    assert lim["left-knee"]["effort_nm"] == pytest.approx(195.2) and lim["left-knee"]["gear"] == 16
    assert d["parameters"]["springs"] == "rigid" and d["model"]["springs"] == "rigid"
    assert d["model"]["start_foot"] == "leg_tilt" and 0.2 < d["fast_s"] < 1.0


@needs_cassie
def test_cassie_cli_compliant_reports_the_springs(capsys):
    rc = main(["fast", *ARGS, "--json", "--param", "springs=compliant", "--param", "resolution_s=0.01"])
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["status"] == "ok"
    assert 0.309 < d["fast_s"] < 1.0  # slower than rigid (0.309 s): the springs lag at lift-off
    assert d["model"]["spring_joints"] == {"left-shin": 1500.0, "left-heel-spring": 1250.0}
    assert d["model"]["controller_model"] == "rigid_twin_motor_side"
    assert d["model"]["start_rest_residual_nm"] < 1e-8
    assert d["model"]["locked_joints"] == [] and d["constraints"] == 2
    assert d["max_loop_residual_m"] is not None


@needs_cassie
def test_a_trial_verdict_does_not_depend_on_the_trials_before():
    """The constrained QP starts fresh each trial (the scan found a margin case that depended on history)."""
    leg = cassie()
    P = FastParams(resolution_s=0.002)
    g = geometry_for(leg, P)
    a = LoopTrialRunner(leg, g, P).run(0.31)
    r = LoopTrialRunner(leg, g, P)
    r.run(0.25)
    r.run(0.5)
    b = r.run(0.31)
    assert a.passed == b.passed and a.relaxed_steps == b.relaxed_steps
    assert a.worst_velocity_error_mps == pytest.approx(b.worst_velocity_error_mps, abs=1e-9)
