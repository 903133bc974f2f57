"""The per-step QP: dynamics and limits hold at its solution; the drift term is J̇v of the foot point."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from decart_kin.fast import FastParams, TaskSpaceQP, leg_for_design, leg_from_urdf
from decart_kin.fast.peers import PEERS, peer_path


def _legs(design):
    legs = [leg_for_design(design)]
    try:
        legs.append(leg_for_design(design, serial=True))
    except Exception:  # pragma: no cover - before decart_kin.serial exists
        pass
    p = peer_path("G1")
    if p is not None:
        s = PEERS["G1"]
        legs.append(leg_from_urdf(p, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint))
    return legs


def _state(leg, rng, speed=3.0):
    m = leg.model
    lo = np.maximum(m.lowerPositionLimit, -2.0)
    hi = np.minimum(m.upperPositionLimit, 2.0)
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, m.nq)
    v = rng.normal(size=m.nv) * speed
    return q, v


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.sampled_from([1.0, 30.0, 300.0]))
def test_qp_solution_satisfies_dynamics_and_limits(design, seed, scale):
    rng = np.random.default_rng(seed)
    for leg in _legs(design):
        ctrl = TaskSpaceQP(leg, FastParams(), pin.neutral(leg.model))
        q, v = _state(leg, rng)
        v = np.clip(v, -0.9 * ctrl.v_max, 0.9 * ctrl.v_max)
        a_ref = rng.normal(size=3) * scale  # large references saturate the torques
        pb = ctrl.build(q, v, rng.normal(size=3) * 0.1 - np.array([0, 0, 0.5]), rng.normal(size=3), a_ref)
        sol = ctrl.solve(pb)
        assert sol.ok
        # the equations of motion, with Pinocchio's own M and h at (q, v)
        d = leg.model.createData()
        M = pin.crba(leg.model, d, q, pin.Convention.WORLD)
        h = pin.nle(leg.model, d, q, v)
        np.testing.assert_allclose(M @ sol.a + h, sol.tau, atol=1e-9)
        tol = 1e-6 * (1 + ctrl.tau_max)
        assert np.all(np.abs(sol.tau) <= ctrl.tau_max + tol), (leg.name, sol.tau, ctrl.tau_max)
        if not sol.relaxed:
            assert np.all(sol.a >= pb.lb - 1e-6 * (1 + np.abs(pb.lb)))
            assert np.all(sol.a <= pb.ub + 1e-6 * (1 + np.abs(pb.ub)))
            v_next = v + sol.a * FastParams().dt_s
            assert np.all(np.abs(v_next) <= ctrl.v_max * (1 + 1e-6) + 1e-9)


def test_unconstrained_qp_tracks_the_task(design):
    """With no limit active the foot acceleration J a + J̇v matches the desired one (posture weight tiny)."""
    leg = leg_for_design(design)
    ctrl = TaskSpaceQP(leg, FastParams(posture_weight=1e-9), pin.neutral(leg.model))
    q = np.array([0.05, 0.02, 0.3, -0.5, 0.0, 0.1])
    pb = ctrl.build(q, np.zeros(6), np.array([0.0, 0.0, -0.55]), np.zeros(3), np.array([1.0, 0.0, 0.5]))
    sol = ctrl.solve(pb)
    np.testing.assert_allclose(pb.J @ sol.a + pb.drift, pb.a_foot_des, rtol=1e-5, atol=1e-6)


def test_torque_saturation_is_reported_by_the_qp(design):
    leg = leg_for_design(design)
    ctrl = TaskSpaceQP(leg, FastParams(), pin.neutral(leg.model))
    q = np.array([0.0, 0.0, 0.5, -0.3, 0.0, 0.0])
    pb = ctrl.build(q, np.zeros(6), np.array([-0.3, 0.0, -0.6]), np.zeros(3), np.array([500.0, 0.0, 0.0]))
    sol = ctrl.solve(pb)
    hp = leg.hip_pitch_v
    assert abs(sol.tau[hp]) == pytest.approx(ctrl.tau_max[hp], rel=1e-6)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_drift_is_classical_foot_acceleration(design, seed):
    """Drift = d/dt (J(q(t)) v) at a = 0, by finite differences along q(t) = q + t v."""
    rng = np.random.default_rng(seed)
    for leg in _legs(design):
        ctrl = TaskSpaceQP(leg, FastParams(), pin.neutral(leg.model))
        q, v = _state(leg, rng, speed=2.0)
        _, vf, J, drift = ctrl.kinematics(q, v)
        eps = 1e-6
        Jp = ctrl.kinematics(pin.integrate(leg.model, q, v * eps), v)[2]
        Jm = ctrl.kinematics(pin.integrate(leg.model, q, -v * eps), v)[2]
        fd = (Jp - Jm) @ v / (2 * eps)
        np.testing.assert_allclose(drift, fd, atol=1e-5 * (1 + np.abs(fd).max()))
        # the spatial (non-classical) acceleration differs by ω × v: using it would be wrong
        d = ctrl.data
        pin.forwardKinematics(leg.model, d, q, v, np.zeros(leg.model.nv))
        spatial = pin.getFrameAcceleration(leg.model, d, leg.foot_frame_id, pin.LOCAL_WORLD_ALIGNED).linear
        assert np.linalg.norm(spatial - fd) > 1e-3 * (1 + np.linalg.norm(fd))


def test_mimic_mass_matrix_is_the_projected_full_one(design):
    """Crba of the mimic model equals Gᵀ M_full G, also when its Data is reused (the LOCAL convention is not)."""
    from decart_kin.conventions import ACTUATED_JOINTS, MIMIC_JOINTS
    from decart_kin.models import design_urdf_bytes, pinocchio_model

    m = pinocchio_model(design)
    full = pin.buildModelFromXML(design_urdf_bytes(design).decode())
    G = np.zeros((full.nv, 6))
    for j in range(1, full.njoints):
        n, iv = full.names[j], full.joints[j].idx_v
        if n in ACTUATED_JOINTS:
            G[iv, ACTUATED_JOINTS.index(n)] = 1.0
        else:
            leader, mult = MIMIC_JOINTS[n]
            G[iv, ACTUATED_JOINTS.index(leader)] = mult
    q = np.array([0.1, 0.2, 0.5, -0.6, 0.1, 0.2])
    v = np.array([0.3, -0.2, 1.0, -2.0, 0.5, 0.1])
    ref = G.T @ pin.crba(full, full.createData(), G @ q) @ G
    d = m.createData()
    for _ in range(3):
        np.testing.assert_allclose(pin.crba(m, d, q, pin.Convention.WORLD), ref, atol=1e-12)
    np.testing.assert_allclose(pin.nle(m, d, q, v), G.T @ pin.nle(full, full.createData(), G @ q, G @ v), atol=1e-10)


def test_orientation_task_drift_and_dynamics(design):
    """The optional orientation task: its drift is d/dt (J_ω v) and the QP still obeys M a + h = τ."""
    leg = leg_for_design(design)
    ctrl = TaskSpaceQP(leg, FastParams(foot_orientation_weight=1.0), pin.neutral(leg.model))
    q = np.array([0.05, 0.1, 0.4, -0.5, 0.1, -0.3])
    v = np.array([0.2, -0.3, 2.0, -1.5, 0.4, 0.8])
    pb = ctrl.build(q, v, np.array([0.0, 0.0, -0.55]), np.zeros(3), np.array([50.0, 0.0, 10.0]))
    eps = 1e-6
    ctrl.kinematics(q + v * eps, v)
    Jp = ctrl.J6[3:].copy()
    ctrl.kinematics(q - v * eps, v)
    Jm = ctrl.J6[3:].copy()
    np.testing.assert_allclose(pb.drift_rot, (Jp - Jm) @ v / (2 * eps), atol=1e-5)
    sol = ctrl.solve(pb)
    assert sol.ok
    np.testing.assert_allclose(pb.M @ sol.a + pb.h, sol.tau, atol=1e-9)
    assert np.all(np.abs(sol.tau) <= ctrl.tau_max * (1 + 1e-6))
