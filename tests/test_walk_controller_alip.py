"""ALIP planner: closed form against numerical integration, periodic orbits, deadbeat placement."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from decart_kin.walk.alip import (
    AlipModel,
    GaitParams,
    axis_momentum,
    momentum_about,
    periodic_end_momentum,
    plan_footstep,
    ramp_speed,
    swing_reference,
)

MODEL = AlipModel(mass_kg=35.0, height_m=0.8)


def _ivp(c0, l0, t):
    def f(_t, y):
        dc, dl = MODEL.derivative(y[:2], y[2:])
        return np.concatenate([dc, dl])

    sol = solve_ivp(f, (0, t), np.concatenate([c0, l0]), rtol=1e-12, atol=1e-12, method="DOP853")
    return sol.y[:2, -1], sol.y[2:, -1]


@pytest.mark.parametrize("t", [0.05, 0.3, 0.6])
def test_closed_form_matches_ode(t):
    c0, l0 = np.array([0.05, -0.08]), np.array([12.0, -4.0])
    c, l = MODEL.evolve(c0, l0, t)
    ci, li = _ivp(c0, l0, t)
    np.testing.assert_allclose(c, ci, atol=1e-9)
    np.testing.assert_allclose(l, li, atol=1e-7)


def test_axis_momentum_of_point_mass_moving_forward_and_left():
    # point mass at height H moving forward at 1 m/s and left at 0.5 m/s, above the contact point
    L = momentum_about(np.zeros(3), np.array([0, 0, 0.8]), np.array([1.0, 0.5, 0.0]), 35.0, np.zeros(3))
    np.testing.assert_allclose(axis_momentum(L), [35 * 0.8 * 1.0, 35 * 0.8 * 0.5])
    # and it drives ċ = l / (m H), the velocity
    dc, _ = MODEL.derivative(np.zeros(2), axis_momentum(L))
    np.testing.assert_allclose(dc, [1.0, 0.5])


def test_sagittal_periodic_orbit_is_a_fixed_point():
    v, T = 0.8, 0.35
    l_des = periodic_end_momentum(MODEL, v, 0.2, T, "left")
    S = v * T
    c, l = MODEL.evolve(np.array([-S / 2]), np.array([l_des[0]]), T)
    np.testing.assert_allclose(c, [S / 2], atol=1e-12)
    np.testing.assert_allclose(l, [l_des[0]], atol=1e-9)


def test_lateral_periodic_orbit_alternates():
    W, T = 0.2, 0.35
    l_left = periodic_end_momentum(MODEL, 0.0, W, T, "left")[1]
    l_right = periodic_end_momentum(MODEL, 0.0, W, T, "right")[1]
    assert l_left < 0 < l_right and l_left == pytest.approx(-l_right)
    # left stance: starts at the midline (-W/2 from the left foot) with l = l_right, ends at the midline with l_left
    c, l = MODEL.evolve(np.array([-W / 2]), np.array([l_right]), T)
    np.testing.assert_allclose(c, [-W / 2], atol=1e-12)
    np.testing.assert_allclose(l, [l_left], atol=1e-9)


@pytest.mark.parametrize("stance", ["left", "right"])
def test_deadbeat_placement_reaches_desired_momentum_in_one_step(stance):
    gait = GaitParams(max_step_m=10.0, min_width_m=-10.0, max_width_m=10.0)
    T, v = 0.35, 0.6
    rng = np.random.default_rng(1)
    stance_xy = rng.normal(size=2)
    com = stance_xy + np.array([0.03, -0.02])
    L = np.array([3.0, 15.0, 0.0])  # disturbed
    fp = plan_footstep(MODEL, gait, stance=stance, stance_xy=stance_xy, com_xy=com, L_contact=L,
                       t_left_s=0.1, next_step_s=T, speed_mps=v)
    # simulate the pendulum: rest of the step on the current contact, then a step on the new one
    c_end, l_end = MODEL.evolve(com - stance_xy, axis_momentum(L), 0.1)
    np.testing.assert_allclose(stance_xy + c_end, fp.com_end_xy, atol=1e-12)
    c_next, l_next = MODEL.evolve(stance_xy + c_end - fp.foot_xy, l_end, T)
    np.testing.assert_allclose(l_next, fp.l_des, atol=1e-9)
    other = "right" if stance == "left" else "left"
    np.testing.assert_allclose(fp.l_des, periodic_end_momentum(MODEL, v, gait.width_m, T, other))


def test_deadbeat_converges_to_the_commanded_speed():
    gait = GaitParams(max_step_m=10.0, min_width_m=-10.0, max_width_m=10.0)
    T, v = 0.35, 1.0
    stance, foot = "left", np.array([0.0, 0.1])
    com, l = np.array([0.0, 0.0]), np.zeros(2)
    for _ in range(6):
        L = np.array([-l[1], l[0], 0.0])
        fp = plan_footstep(MODEL, gait, stance=stance, stance_xy=foot, com_xy=com, L_contact=L,
                           t_left_s=T, next_step_s=T, speed_mps=v)
        c_end, l = MODEL.evolve(com - foot, l, T)
        com = foot + c_end
        foot = fp.foot_xy
        stance = "right" if stance == "left" else "left"
    # average forward speed over the last step equals v (periodic orbit: step length v T)
    assert abs(l[0] - periodic_end_momentum(MODEL, v, gait.width_m, T, "left")[0]) < 1e-6


def test_placement_is_clipped_to_reach():
    gait = GaitParams(max_step_m=0.3, min_width_m=0.12, max_width_m=0.4)
    fp = plan_footstep(MODEL, gait, stance="left", stance_xy=np.zeros(2), com_xy=np.zeros(2),
                       L_contact=np.array([0.0, 200.0, 0.0]), t_left_s=0.3, next_step_s=0.35, speed_mps=0.0)
    assert fp.foot_xy_unclipped[0] > 0.3
    assert fp.foot_xy[0] == pytest.approx(0.3)
    assert -0.4 <= fp.foot_xy[1] <= -0.12


def test_swing_reference_derivatives_and_ends():
    p0, p1, T, h = np.array([0, 0.1, 0]), np.array([0.3, 0.12, 0.0]), 0.35, 0.06
    np.testing.assert_allclose(swing_reference(p0, p1, 0.0, T, h)[0], p0, atol=1e-15)
    np.testing.assert_allclose(swing_reference(p0, p1, 1.0, T, h)[0], p1, atol=1e-15)
    assert swing_reference(p0, p1, 0.5, T, h)[0][2] == pytest.approx(h)
    for s in (0.2, 0.5, 0.77):
        ds = 1e-6
        pa, va, _ = swing_reference(p0, p1, s - ds, T, h)
        pb, vb, _ = swing_reference(p0, p1, s + ds, T, h)
        _, v, a = swing_reference(p0, p1, s, T, h)
        np.testing.assert_allclose((pb - pa) / (2 * ds * T), v, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose((vb - va) / (2 * ds * T), a, rtol=1e-5, atol=1e-6)


def test_ramp():
    assert ramp_speed(0.5, 1.0, 0.5, start_s=1.0) == 0.0
    assert ramp_speed(2.0, 1.0, 0.5, start_s=1.0) == pytest.approx(0.5)
    assert ramp_speed(9.0, 1.0, 0.5, start_s=1.0) == 1.0
