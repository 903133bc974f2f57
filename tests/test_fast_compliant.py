"""Cassie with free springs (``springs=compliant``): spring torques, the equilibrium start, the motor-side controller.

Independent checks: the spring constants against MuJoCo's own compiled model of the file, the start
pose against the KKT forward dynamics (a leg at rest holding its gravity torques must not accelerate),
the simulation step against M a + h = τ + τ_spring + J_cᵀ λ recomputed here, the motor-side state
against the twin's loop closure, and the reason a QP with the springs in its own model fails (the foot
acceleration it can reach).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from decart_kin.fast import FastParams, leg_from_urdf
from decart_kin.fast._geometry import geometry_for
from decart_kin.fast._search import default_runner
from decart_kin.fast.compliant import CompliantTrialRunner
from decart_kin.fast.constrained import LoopTrialRunner, constrained_step
from decart_kin.fast.equilibrium import spring_torque, static_state
from decart_kin.fast.loops import loop_terms
from decart_kin.fast.peers import peers_dir

CASSIE = peers_dir() / "cassie" / "cassie_fixed.xml"
LEG = "left-hip-roll,left-hip-yaw,left-hip-pitch,left-knee,left-shin,left-tarsus,left-foot"
pytestmark = pytest.mark.skipif(not CASSIE.is_file(), reason="../shared/peers/cassie absent")
P = FastParams(springs="compliant")


def compliant():
    return leg_from_urdf(CASSIE, "left-foot", "left-hip-pitch", LEG, "left-knee", springs="compliant")


def test_spring_constants_are_mujocos():
    """Stiffness, rest angle and damping of each free spring equal MuJoCo's compiled model of the file."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(CASSIE))
    for g in spec.geoms:  # compile without the mesh files (not shipped with the peer models)
        if g.type == mujoco.mjtGeom.mjGEOM_MESH:
            g.type = mujoco.mjtGeom.mjGEOM_SPHERE
            g.size = [0.01, 0, 0]
            g.meshname = ""
    for mesh in list(spec.meshes):
        spec.delete(mesh)
    for mat in spec.materials:
        mat.textures = [""] * len(mat.textures)
    for tex in list(spec.textures):
        spec.delete(tex)
    mj = spec.compile()
    leg = compliant()
    rest, damp = dict(leg.spring_rest), dict(leg.spring_damping)
    assert {n for n, _ in leg.stiffness} == {"left-shin", "left-heel-spring"}
    for name, k in leg.stiffness:
        j = mj.joint(name).id
        assert k == pytest.approx(mj.jnt_stiffness[j])
        assert rest[name] == pytest.approx(mj.qpos_spring[mj.jnt_qposadr[j]])
        assert damp[name] == pytest.approx(mj.dof_damping[mj.jnt_dofadr[j]])
    assert leg.rigid_twin is not None and leg.rigid_twin.locked_joints == ("left-shin", "left-heel-spring")
    assert default_runner(leg) is CompliantTrialRunner


def test_start_is_the_static_equilibrium():
    """At the start pose, holding its gravity torques, the leg does not accelerate (KKT dynamics).

    At the springs' rest angles (the previous start) the passive joints would need over 1 N·m.
    """
    leg = compliant()
    g = geometry_for(leg, P)
    st = static_state(leg, g.q_start)
    assert st.passive_residual_nm < 1e-8 and st.loop_residual_m < 1e-9
    act = np.array(leg.actuated_v)
    tau = np.where(act, st.tau, 0.0)
    ctrl = LoopTrialRunner(leg, g, P).ctrl
    _, _, a, _ = constrained_step(ctrl, g.q_start, np.zeros(leg.model.nv), tau, 1e-3)
    assert np.abs(a).max() < 1e-5
    # the springs really carry load there (the start is not the rest pose of the springs)
    sp = spring_torque(leg, g.q_start)
    assert np.abs(sp).max() > 1.0
    q_rest = g.q_start.copy()
    for name, r in leg.spring_rest:
        q_rest[leg.model.joints[leg.model.getJointId(name)].idx_q] = r
    assert static_state(leg, q_rest).passive_residual_nm > 1.0
    # the foot is still on the swing's start point
    import pinocchio as pin

    d = leg.model.createData()
    pin.framesForwardKinematics(leg.model, d, g.q_start)
    np.testing.assert_allclose(d.oMf[leg.foot_frame_id].translation, g.p_start, atol=1e-9)


def test_simulation_step_has_the_spring_torques_in_the_dynamics():
    """One KKT step from a deflected, moving state: M a + h = τ + τ_spring(end of step) + J_cᵀ λ, J_c a = rhs."""
    import pinocchio as pin

    leg = compliant()
    g = geometry_for(leg, P)
    ctrl = LoopTrialRunner(leg, g, P).ctrl
    m = leg.model
    rng = np.random.default_rng(5)
    q = g.q_start.copy()
    v = np.zeros(m.nv)
    for name, _ in leg.stiffness:  # deflect and move the springs
        j = m.joints[m.getJointId(name)]
        q[j.idx_q] += 0.02
        v[j.idx_v] = rng.normal()
    dt = 1e-3
    tau = np.where(np.array(leg.actuated_v), rng.normal(size=m.nv) * 5, 0.0)
    pin.forwardKinematics(m, ctrl.data, q, v, np.zeros(m.nv))
    pin.computeJointJacobians(m, ctrl.data)
    _, Jr, rhs, _ = ctrl.constraint_rows(q, v)
    q1, v1, a, lam = constrained_step(ctrl, q, v, tau, dt)
    M = pin.crba(m, m.createData(), q, pin.Convention.WORLD)
    h = pin.nle(m, m.createData(), q, v)
    # the springs are implicit: their torque at the end of the step, -k (q + dt v1 - rest) - c v1
    tau_s = np.zeros(m.nv)
    rest, damp = dict(leg.spring_rest), dict(leg.spring_damping)
    for name, k in leg.stiffness:
        j = m.joints[m.getJointId(name)]
        tau_s[j.idx_v] = -k * (q[j.idx_q] + dt * v1[j.idx_v] - rest[name]) - damp[name] * v1[j.idx_v]
    np.testing.assert_allclose(M @ a + h, tau + tau_s + Jr.T @ lam, atol=1e-8)
    np.testing.assert_allclose(Jr @ a, rhs, atol=1e-8)
    assert np.abs(tau_s).max() > 10  # 0.02 rad on 1500 N·m/rad: the springs matter in this check


def test_motor_side_state_closes_the_twins_loops():
    leg = compliant()
    g = geometry_for(leg, P)
    r = CompliantTrialRunner(leg, g, P)
    c = r.ctrl
    m = leg.model
    rng = np.random.default_rng(1)
    v = np.where(np.array(leg.actuated_v), rng.normal(size=m.nv), 0.0)
    qt, vt = c.motor_side(g.q_start, v, r.twin_geometry.q_start)
    twin = leg.rigid_twin
    e, J, _ = loop_terms(twin, twin.model.createData(), qt)
    assert np.abs(e).max() < 1e-9 and np.abs(J @ vt).max() < 1e-9
    for jn in twin.actuated_joints:
        a, b = twin.model.joints[twin.model.getJointId(jn)], m.joints[m.getJointId(jn)]
        assert qt[a.idx_q] == g.q_start[b.idx_q] and vt[a.idx_v] == v[b.idx_v]


def test_compliant_swing_passes_with_loops_closed_and_fails_at_lift_off_when_short():
    leg = compliant()
    g = geometry_for(leg, P)
    r = CompliantTrialRunner(leg, g, dataclasses.replace(P, early_stop=False))
    slow = r.run(0.7)
    assert slow.passed and slow.qp_failures == 0
    assert slow.max_loop_residual_m is not None and 0 < slow.max_loop_residual_m < 2e-5
    fast = r.run(0.4)
    assert not fast.passed and fast.failed_at_s is not None and fast.failed_at_s < 0.02  # the springs lag at lift-off
    # torques went only to the motors
    act = np.array(leg.actuated_v)
    assert all(slow.peak_torque_nm[n] == 0.0 for n, a in zip(leg.joint_names, act, strict=True) if not a)


def test_a_qp_with_the_springs_in_its_model_cannot_reach_the_foot():
    """Why the controller is motor-side: a QP with the springs free in its dynamics barely reaches the foot.

    Its feasible accelerations move the foot strongly in one direction only (the spring hinges pass no
    angular acceleration); the rigid twin's reach it in all three.
    """
    import scipy.linalg as sl

    leg = compliant()
    g = geometry_for(leg, P)
    c = LoopTrialRunner(leg, g, P).ctrl  # the QP on the compliant model itself
    pb = c.build(g.q_start, np.zeros(leg.model.nv), g.p_start, np.zeros(3), np.zeros(3))
    r = c.rank
    T = np.hstack([pb.M, -pb.J_c.T])
    A = np.vstack([np.hstack([pb.J_c, np.zeros((r, r))]), T[c.pas_idx]])
    N = sl.null_space(A)
    s = np.linalg.svd(np.hstack([pb.J, np.zeros((3, r))]) @ N, compute_uv=False)
    assert s[0] > 0.5 and s[1] < 0.05 and s[2] < 0.05
    # the rigid twin's QP reaches the foot in all three directions
    twin = leg.rigid_twin
    gt = geometry_for(twin, FastParams())
    ct = LoopTrialRunner(twin, gt, FastParams()).ctrl
    pbt = ct.build(gt.q_start, np.zeros(twin.model.nv), gt.p_start, np.zeros(3), np.zeros(3))
    rt = ct.rank
    Tt = np.hstack([pbt.M, -pbt.J_c.T])
    At = np.vstack([np.hstack([pbt.J_c, np.zeros((rt, rt))]), Tt[ct.pas_idx]])
    st = np.linalg.svd(np.hstack([pbt.J, np.zeros((3, rt))]) @ sl.null_space(At), compute_uv=False)
    assert st[2] > 0.1
