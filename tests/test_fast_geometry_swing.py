"""FAST swing geometry (L = 0.98 l for a straight leg, apex = rise of the tilt) and the cubic swing's derivatives."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from decart_kin.errors import InvalidInput
from decart_kin.fast import CubicSwing, FastParams, leg_for_design, leg_from_urdf, swing_geometry


def _foot(leg, q):
    d = leg.model.createData()
    pin.framesForwardKinematics(leg.model, d, q)
    return np.array(d.oMf[leg.foot_frame_id].translation)


def test_decart_straight_leg_geometry(design):
    leg = leg_for_design(design)
    g = swing_geometry(leg)
    l_ankle = design.leg_length(0.0)  # l1 + l3 + 2 l2, the stretched hip-pitch-axis-to-ankle length
    assert g.stretched_length_m == pytest.approx(l_ankle, abs=1e-9)
    assert g.swing_length_m == pytest.approx(0.98 * l_ankle, abs=1e-9)  # 2 (0.98 l) sin 30° = 0.98 l
    assert g.apex_m == pytest.approx(0.98 * l_ankle * (1 - math.cos(math.radians(30))), abs=1e-12)
    # start behind, end ahead, same height, and the poses put the foot there
    assert g.p_start[0] < 0 < g.p_end[0]
    assert g.p_start[2] == pytest.approx(g.p_end[2], abs=1e-12)
    np.testing.assert_allclose(_foot(leg, g.q_start), g.p_start, atol=1e-9)
    np.testing.assert_allclose(_foot(leg, g.q_end), g.p_end, atol=1e-9)
    # the DecARt leg is telescopic: the start pose is the leg pitched back 30°, knee set for the length
    assert g.q_start[2] == pytest.approx(math.radians(30), abs=1e-9)
    assert design.leg_length(g.q_start[3]) == pytest.approx(0.98 * l_ankle, abs=1e-9)


@settings(max_examples=15, deadline=None)
@given(tilt=st.floats(5.0, 45.0), factor=st.floats(0.85, 0.995))
def test_tilt_and_factor_formulas(design, tilt, factor):
    leg = leg_for_design(design)
    g = swing_geometry(leg, FastParams(tilt_deg=tilt, length_factor=factor))
    rho = factor * g.stretched_length_m
    th = math.radians(tilt)
    assert g.swing_length_m == pytest.approx(2 * rho * math.sin(th), rel=1e-9)
    assert g.apex_m == pytest.approx(rho * (1 - math.cos(th)), rel=1e-9)
    np.testing.assert_allclose(_foot(leg, g.q_start), g.p_start, atol=1e-9)


def test_sole_frame_is_longer(design):
    a = swing_geometry(leg_for_design(design, foot_frame="ankle"))
    s = swing_geometry(leg_for_design(design, foot_frame="sole"))
    assert s.stretched_length_m == pytest.approx(a.stretched_length_m + design.l4, abs=1e-9)


def test_serial_geometry_same_length(design):
    pytest.importorskip("decart_kin.serial")
    g = swing_geometry(leg_for_design(design, serial=True))
    assert g.stretched_length_m == pytest.approx(design.leg_length(0.0), abs=1e-6)
    assert g.swing_length_m == pytest.approx(0.98 * design.leg_length(0.0), abs=1e-6)


def test_peer_geometry(peer):
    path, p = peer
    leg = leg_from_urdf(path, p.foot_frame, p.hip_pitch_joint, p.leg_joints, p.knee_joint)
    assert leg.model.nv == 6
    g = swing_geometry(leg)
    assert g.swing_length_m == pytest.approx(0.98 * g.stretched_length_m, rel=1e-9)
    np.testing.assert_allclose(_foot(leg, g.q_start), g.p_start, atol=1e-8)
    np.testing.assert_allclose(_foot(leg, g.q_end), g.p_end, atol=1e-8)


def test_knee_that_cannot_shorten_is_an_error(design):
    leg = leg_for_design(design)
    with pytest.raises(InvalidInput, match="cannot shorten"):
        swing_geometry(leg, FastParams(length_factor=0.1))


# --- the swing reference ---------------------------------------------------------

def _swing(T=0.3, h=0.1):
    return CubicSwing(np.array([-0.3, 0.01, -0.6]), np.array([0.35, 0.01, -0.6]), np.array([0.0, 0.0, 1.0]), h, T)


@settings(max_examples=40, deadline=None)
@given(T=st.floats(0.05, 2.0), h=st.floats(0.0, 0.3), frac=st.floats(0.01, 0.99))
def test_swing_derivatives_match_finite_differences(T, h, frac):
    sw = _swing(T, h)
    t = frac * T
    eps = 1e-6 * T
    if abs(t - T / 2) < 2 * eps:  # the vertical acceleration jumps at the apex knot
        t += 4 * eps
    p, v, a = sw.evaluate(np.array([t - eps, t, t + eps]))
    np.testing.assert_allclose((p[2] - p[0]) / (2 * eps), v[1], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose((v[2] - v[0]) / (2 * eps), a[1], rtol=1e-5, atol=1e-4 / T)


def test_swing_knots():
    T, h = 0.4, 0.08
    sw = _swing(T, h)
    p, v, a = sw.evaluate(np.array([0.0, T / 2, T]))
    np.testing.assert_allclose(p[0], sw.p_start, atol=1e-15)
    np.testing.assert_allclose(p[2], sw.p_end, atol=1e-15)
    assert p[1][2] == pytest.approx(sw.p_start[2] + h)  # apex at mid-swing
    np.testing.assert_allclose(v[:, 2], 0.0, atol=1e-12)  # zero vertical velocity at lift-off, apex, touch-down
    np.testing.assert_allclose(v[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(v[2], 0.0, atol=1e-12)
    # batch-first: any shape of times
    P, V, A = sw.evaluate(np.linspace(0, T, 12).reshape(3, 4))
    assert P.shape == V.shape == A.shape == (3, 4, 3)


def test_swing_bad_duration():
    with pytest.raises(InvalidInput, match="duration"):
        _swing(T=0.0)


def test_start_and_end_poses_hold_the_foot_flat(design):
    leg = leg_for_design(design)
    g = swing_geometry(leg, FastParams(start_foot="flat"))
    assert g.foot_flat and g.start_foot == "flat"
    d = leg.model.createData()
    for q in (g.q_start, g.q_end):
        pin.framesForwardKinematics(leg.model, d, q)
        np.testing.assert_allclose(d.oMf[leg.foot_frame_id].rotation, g.R_foot_ref, atol=1e-7)
        assert np.all(q >= leg.model.lowerPositionLimit) and np.all(q <= leg.model.upperPositionLimit)
