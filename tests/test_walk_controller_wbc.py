"""Whole-body QP: the solution satisfies the dynamics, the contacts, the cones and the motor limits.

The robot is a small free-flyer biped built here joint by joint in Pinocchio (6 joints per leg,
hip yaw/roll/pitch, knee, ankle pitch/roll), so the QP is tested independently of the biped models.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from decart_kin.walk.wbc import WbcParams, WbcReference, WholeBodyQP

CORNERS = np.array([[0.1, 0.04, 0.0], [0.1, -0.04, 0.0], [-0.06, 0.04, 0.0], [-0.06, -0.04, 0.0]])


def toy_biped() -> tuple[pin.Model, np.ndarray]:
    model = pin.Model()
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    torso = pin.Inertia(20.0, np.array([0, 0, 0.1]), np.diag([0.5, 0.4, 0.3]))
    model.appendBodyToJoint(root, torso, pin.SE3.Identity())
    axes = [("hip_yaw", pin.JointModelRZ()), ("hip_roll", pin.JointModelRX()), ("hip_pitch", pin.JointModelRY()),
            ("knee", pin.JointModelRY()), ("ankle_pitch", pin.JointModelRY()), ("ankle_roll", pin.JointModelRX())]
    offsets = [np.zeros(3), np.zeros(3), np.zeros(3), np.array([0, 0, -0.35]), np.array([0, 0, -0.35]), np.zeros(3)]
    for side, y in (("left", 0.1), ("right", -0.1)):
        parent = root
        for i, ((name, jm), off) in enumerate(zip(axes, offsets, strict=True)):
            place = pin.SE3(np.eye(3), off + (np.array([0, y, -0.05]) if i == 0 else 0))
            parent = model.addJoint(parent, jm, place, f"{side}_{name}")
            model.appendBodyToJoint(parent, pin.Inertia(1.5 if i in (2, 3) else 0.5, np.array([0, 0, -0.1]),
                                                         np.eye(3) * 0.01), pin.SE3.Identity())
        model.addFrame(pin.Frame(f"{side}_sole", parent, 0, pin.SE3(np.eye(3), np.array([0, 0, -0.05])),
                                 pin.FrameType.OP_FRAME))
    q = pin.neutral(model)
    bend = {"hip_pitch": -0.3, "knee": 0.6, "ankle_pitch": -0.3}
    for side in ("left", "right"):
        for k, val in bend.items():
            q[model.joints[model.getJointId(f"{side}_{k}")].idx_q] = val
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    q[2] = -data.oMf[model.getFrameId("left_sole")].translation[2]
    return model, q


@pytest.fixture(scope="module")
def setup():
    model, q = toy_biped()
    effort = np.full(12, 150.0)
    wbc = WholeBodyQP(model, foot_frames=("left_sole", "right_sole"), foot_contacts=CORNERS, friction=0.8,
                      motor_effort=effort, params=WbcParams())
    return model, q, wbc, effort


def _ref(wbc, q, stance, com_offset=(0.0, 0.0, 0.0)):
    feet = wbc.foot_poses(q)
    data = wbc.model.createData()
    com = pin.centerOfMass(wbc.model, data, q)
    ref = WbcReference(stance=stance, com_pos=com + np.asarray(com_offset), com_vel=np.zeros(3), com_acc=np.zeros(3),
                       torso_R=np.eye(3), q_joints=q[7:].copy())
    for s in ("left", "right"):
        p, R = feet[s]
        ref.swing_pos[s] = p + np.array([0.05, 0, 0.08])
        ref.swing_vel[s] = np.array([0.3, 0, 0.2])
        ref.swing_acc[s] = np.zeros(3)
        ref.swing_R[s] = R
    return ref


def _check(model, q, v, pb, sol, effort):
    # the full dynamics: M a + h = Sᵀ τ + Jᵀ f, base rows unactuated
    gen = np.concatenate([np.zeros(6), sol.tau]) + pb.Jc.T @ sol.f
    np.testing.assert_allclose(pb.M @ sol.a + pb.h, gen, atol=1e-8)
    # and M, h are Pinocchio's own (an independent computation on a fresh Data)
    d = model.createData()
    M = pin.crba(model, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    np.testing.assert_allclose(pb.M, M, atol=1e-10)
    np.testing.assert_allclose(pb.h, pin.rnea(model, d, q, v, np.zeros(model.nv)), atol=1e-10)
    f = sol.f.reshape(-1, 3)
    mu = 0.8 / math.sqrt(2)
    assert (f[:, 2] >= -1e-7).all()
    assert (np.abs(f[:, 0]) <= mu * f[:, 2] + 1e-7).all()
    assert (np.abs(f[:, 1]) <= mu * f[:, 2] + 1e-7).all()
    assert (np.abs(sol.motor_tau) <= effort + 1e-6).all()
    # the stance feet do not accelerate, apart from the damping of their velocity
    for s, on in zip(("left", "right"), pb.stance, strict=True):
        if on:
            fid = model.getFrameId(f"{s}_sole")
            pin.forwardKinematics(model, d, q, v, sol.a)
            pin.updateFramePlacements(model, d)
            acc = pin.getFrameClassicalAcceleration(model, d, fid, pin.LOCAL_WORLD_ALIGNED)
            vel = pin.getFrameVelocity(model, d, fid, pin.LOCAL_WORLD_ALIGNED)
            kd = WbcParams().contact_kd
            np.testing.assert_allclose(acc.linear, -kd * vel.linear, atol=1e-6)
            np.testing.assert_allclose(acc.angular, -kd * vel.angular, atol=1e-6)


@pytest.mark.parametrize("stance", [(True, True), (True, False), (False, True)])
def test_solution_satisfies_dynamics_cones_and_limits(setup, stance):
    model, q, wbc, effort = setup
    v = np.zeros(model.nv)
    ref = _ref(wbc, q, stance, com_offset=np.array([0.01, 0.0, -0.01]))
    pb = wbc.build(q, v, ref, np.eye(12))
    sol = wbc.solve(pb)
    assert sol.ok
    _check(model, q, v, pb, sol, effort)
    # Newton: the contact forces sum to m (a_com - g), a_com from the solved accelerations
    d = model.createData()
    pin.centerOfMass(model, d, q, v, sol.a)
    mass = sum(i.mass for i in model.inertias)
    np.testing.assert_allclose(sol.f.reshape(-1, 3).sum(axis=0), mass * (d.acom[0] - model.gravity.linear), atol=1e-6)


def test_torque_limits_bind_through_the_motor_map(setup):
    model, q, wbc, _ = setup
    v = np.random.default_rng(0).normal(scale=0.3, size=model.nv)
    ref = _ref(wbc, q, (True, False), com_offset=np.array([0.05, 0.05, 0.05]))
    # a coupling map (like the ankle rods) and tight limits on the mapped motors
    A = np.eye(12)
    A[4, 4:6] = [0.7, 0.7]
    A[5, 4:6] = [0.7, -0.7]
    effort = np.full(12, 150.0)
    effort[4:6] = 5.0
    tight = WholeBodyQP(model, foot_frames=("left_sole", "right_sole"), foot_contacts=CORNERS, friction=0.8,
                        motor_effort=effort, params=WbcParams(torque_margin=1.0))
    pb = tight.build(q, v, ref, A)
    sol = tight.solve(pb)
    assert sol.ok
    np.testing.assert_allclose(sol.motor_tau, A @ sol.tau, atol=1e-12)
    assert np.abs(sol.motor_tau[4:6]).max() == pytest.approx(5.0, abs=1e-5)  # the limit binds
    _check(model, q, v, pb, sol, effort)
    unconstrained = wbc.solve(wbc.build(q, v, ref, A))
    assert np.abs(unconstrained.motor_tau[4:6]).max() > 5.0  # and without it the QP would exceed it


def test_unloading_a_foot_bounds_its_normal_force(setup):
    model, q, wbc, effort = setup
    v = np.zeros(model.nv)
    ref = _ref(wbc, q, (True, True))
    ref.fz_max = (math.inf, 20.0)
    pb = wbc.build(q, v, ref, np.eye(12))
    sol = wbc.solve(pb)
    assert sol.ok
    f = sol.f.reshape(2, 4, 3)
    assert f[1, :, 2].sum() <= 20.0 + 1e-6
    assert f[0, :, 2].sum() > 200.0
    _check(model, q, v, pb, sol, effort)


def test_polished_solution_is_proxsuites_optimum_exactly(setup):
    from proxsuite import proxqp

    model, q, wbc, _ = setup
    v = np.random.default_rng(2).normal(scale=0.2, size=model.nv)
    ref = _ref(wbc, q, (True, True), com_offset=np.array([0.03, -0.02, 0.02]))
    ref.fz_max = (math.inf, 60.0)
    pb = wbc.build(q, v, ref, np.eye(12))
    before = wbc.unpolished
    sol = wbc.solve(pb)
    assert wbc.unpolished == before  # the KKT polish verified
    qp = proxqp.dense.QP(pb.H.shape[0], pb.A.shape[0], pb.C.shape[0])
    qp.settings.eps_abs = 1e-10
    qp.init(pb.H, pb.g, pb.A, pb.b, pb.C, pb.l, pb.u)
    qp.solve()
    np.testing.assert_allclose(np.concatenate([sol.a, sol.f]), qp.results.x, atol=1e-5)
    # and it is exact on its equalities to round-off
    assert np.abs(pb.A @ np.concatenate([sol.a, sol.f]) - pb.b).max() < 1e-9
