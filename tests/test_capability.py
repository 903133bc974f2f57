"""Capability views: Jacobian vs finite differences of the analytic FK, ellipsoid axes, force polytope, leg axis."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from decart_kin.capability import (
    FORCE_CAP_N,
    active_rows,
    capability,
    joint_limits,
    point_jacobian,
)
from decart_kin.design import default_design
from decart_kin.errors import InvalidInput
from decart_kin.kinematics import forward_kinematics
from decart_kin.serial import serial_fk

D = default_design()
RNG = np.random.default_rng(12)


def _poses(leg: str, n: int) -> np.ndarray:
    lo, hi, _, _ = joint_limits(D, leg)
    u = RNG.uniform(0.05, 0.95, (n, 6))
    return lo + u * (hi - lo)


def _fk_point(leg: str, point: str, q: np.ndarray) -> np.ndarray:
    fk = forward_kinematics(D, q) if leg == "decart" else serial_fk(D, q)
    return fk.ankle_m if point == "ankle" else fk.position_m


@pytest.mark.parametrize("leg", ["decart", "serial"])
@pytest.mark.parametrize("point", ["ankle", "sole"])
def test_jacobian_matches_finite_differences_of_the_analytic_fk(leg, point):
    eps = 1e-6
    for q in _poses(leg, 15):
        p, J = point_jacobian(D, q, leg=leg, point=point)
        np.testing.assert_allclose(p, _fk_point(leg, point, q), atol=1e-12)
        fd = np.stack([(_fk_point(leg, point, q + eps * e) - _fk_point(leg, point, q - eps * e)) / (2 * eps)
                       for e in np.eye(6)], axis=1)
        np.testing.assert_allclose(J, fd, atol=1e-8)


@pytest.mark.parametrize("leg", ["decart", "serial"])
def test_ellipsoid_axes_are_the_singular_values_of_J_scaled_by_the_speed_limits(leg):
    for q in _poses(leg, 10):
        c = capability(D, q, leg=leg, point="sole")
        JD = c.jacobian * c.speed_limits_radps[None, :]
        # independent: the ellipsoid's semi-axes squared are the eigenvalues of J D^2 J^T
        eig = np.sort(np.linalg.eigvalsh(JD @ JD.T))[::-1]
        np.testing.assert_allclose(c.velocity.semi_axes_mps, np.sqrt(np.maximum(eig, 0.0)), rtol=1e-9, atol=1e-12)
        for k in range(3):
            u = c.velocity.axes[:, k]
            target = c.velocity.semi_axes_mps[k] * u
            qd = c.speed_limits_radps * (np.linalg.pinv(JD) @ target)  # least normalised joint speed for it
            np.testing.assert_allclose(c.jacobian @ qd, target, atol=1e-9)
            assert np.linalg.norm(qd / c.speed_limits_radps) == pytest.approx(1.0, abs=1e-9)  # on the boundary
        # random normalised joint speeds on the unit sphere never leave it; 1 % more speed does along an axis
        w = RNG.normal(size=(400, 6))
        w /= np.linalg.norm(w, axis=1, keepdims=True)
        v = (c.jacobian @ (w * c.speed_limits_radps).T).T
        assert c.velocity.contains(v).all()
        assert not c.velocity.contains(1.01 * c.velocity.semi_axes_mps[0] * c.velocity.axes[:, 0])


@pytest.mark.parametrize("leg", ["decart", "serial"])
@pytest.mark.parametrize("point", ["ankle", "sole"])
def test_force_polytope_vertices_hold_the_torque_limits_with_equality_on_active_faces(leg, point):
    checked = 0
    for q in _poses(leg, 8):
        c = capability(D, q, leg=leg, point=point)
        P = c.force
        tau = np.abs(c.jacobian.T @ P.vertices_n.T).T  # (V, 6)
        assert np.all(tau <= c.torque_limits_nm * (1 + 1e-7) + 1e-9)
        for f in P.vertices_n:
            act = active_rows(P, f)
            normals = P.halfspaces[act, :3]
            assert np.linalg.matrix_rank(normals, tol=1e-9) == 3  # a vertex: three independent active limits
        for tri in P.faces:
            common = np.all([active_rows(P, P.vertices_n[i]) for i in tri], axis=0)
            assert common.any(), "a face of the hull lies on no limit"
            j = P.joint_of_halfspace[np.flatnonzero(common)[0]]
            if j >= 0:  # a joint face: its joint's torque is exactly at the limit on the whole face
                for i in tri:
                    assert abs(c.jacobian[:, j] @ P.vertices_n[i]) == pytest.approx(c.torque_limits_nm[j], rel=1e-7)
        # independent: an LP over |J^T f| <= tau reaches the same extent as the vertices in random directions
        A = np.vstack([c.jacobian.T, -c.jacobian.T])
        b = np.r_[c.torque_limits_nm, c.torque_limits_nm]
        if P.capped:
            A, b = np.vstack([A, np.eye(3), -np.eye(3)]), np.r_[b, np.full(6, FORCE_CAP_N)]
        for d in RNG.normal(size=(5, 3)):
            res = linprog(-d, A_ub=A, b_ub=b, bounds=[(None, None)] * 3, method="highs")
            assert res.status == 0
            assert -res.fun == pytest.approx(float((P.vertices_n @ d).max()), rel=1e-7, abs=1e-6)
        checked += 1
    assert checked == 8


def test_decart_axial_force_comes_from_the_length_motor_alone_serial_tangent_loads_the_knee():
    for q in _poses("decart", 10):
        c = capability(D, q, leg="decart")
        others = np.delete(c.axial_torque_per_n, 3)
        assert np.abs(others).max() < 1e-12  # no other joint feels a push along the leg axis
        assert abs(c.axial_torque_per_n[3]) > 1e-3
        assert abs(c.tangential_torque_per_n[3]) < 1e-12  # a push across the axis: the length motor feels none
        assert c.axial_limited_by == "leg_length"
        assert c.max_axial_force_n == pytest.approx(139.0 / abs(2 * D.l2 * np.sin(q[3])), rel=1e-9)
        assert c.length_motor_axis_angle_rad < 1e-9
        # the polytope agrees: the largest force along the axis (LP) is that of the length motor
        A = np.vstack([c.jacobian.T, -c.jacobian.T])
        b = np.r_[c.torque_limits_nm, c.torque_limits_nm]
        res = linprog(-c.leg_axis, A_ub=A, b_ub=b, bounds=[(None, None)] * 3, method="highs")
        if res.status == 0:  # bounded (not the stretched singular leg)
            assert -res.fun >= c.max_axial_force_n * (1 - 1e-7)
    for q in _poses("serial", 10):
        s = capability(D, q, leg="serial")
        assert np.abs(s.axial_torque_per_n[:3]).max() < 1e-12  # a spherical hip: hip torques see no axial push
        assert abs(s.tangential_torque_per_n[3]) > 0.02  # ... but the knee feels a push across the axis
        assert s.length_motor_axis_angle_rad > 0.1  # the knee does not move the foot along the leg axis


def test_stretched_leg_is_singular_its_polytope_capped():
    c = capability(D, np.zeros(6), leg="decart")
    assert c.force.capped
    assert c.velocity.semi_axes_mps[2] < 1e-9  # no velocity along the axis at full stretch
    assert c.max_axial_force_n == float("inf")
    assert np.abs(c.force.vertices_n).max() == pytest.approx(FORCE_CAP_N)


def test_bad_inputs_name_the_value_and_range():
    with pytest.raises(InvalidInput, match=r"q\[leg_length\].*valid range"):
        capability(D, [0, 0, 0, 0.5, 0, 0])
    with pytest.raises(InvalidInput, match="leg"):
        capability(D, np.zeros(6), leg="cassie")  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match="shape"):
        capability(D, [0, 0, 0])
    with pytest.raises(InvalidInput):
        capability(D, [float("nan")] * 6)
