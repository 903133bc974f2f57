"""decart_kin.sole: the height <-> z flip, the standing pose, the reach boundary and the ankle arcs, checked by FK."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from decart_kin.conventions import ACTUATED_JOINTS, ANKLE_FRAME, SERIAL_ACTUATED_JOINTS
from decart_kin.design import FIELDS, default_design
from decart_kin.errors import InvalidDesign, InvalidInput, UnreachableTarget
from decart_kin.kinematics import forward_kinematics
from decart_kin.models import pinocchio_model, serial_pinocchio_model
from decart_kin.serial import serial_geometry
from decart_kin.sole import SoleTarget, boundary_target, serial_knee_arc, standing_pose, swing_arc


def test_the_height_is_minus_z_both_ways_and_the_ik_reaches_the_target_by_fk():
    d = default_design()
    t = SoleTarget(x=0.05, y=-0.02, height=0.62, roll=0.05, pitch=-0.1, yaw=0.02)
    assert t.xyz == (0.05, -0.02, -0.62) and np.array_equal(t.position_m, [0.05, -0.02, -0.62])
    fk = forward_kinematics(d, np.array(t.solve(d)))
    np.testing.assert_allclose(fk.position_m, t.position_m, atol=1e-9)  # the IK took z = -height
    back = SoleTarget.from_fk(fk)
    np.testing.assert_allclose([back.x, back.y, back.height, back.roll, back.pitch, back.yaw],
                               [t.x, t.y, t.height, t.roll, t.pitch, t.yaw], atol=1e-9)
    assert t.toward(back, 0.5) == SoleTarget(*(0.5 * (a + b) for a, b in zip(
        (t.x, t.y, t.height, t.roll, t.pitch, t.yaw), (back.x, back.y, back.height, back.roll, back.pitch, back.yaw),
        strict=True)))


def test_every_accepted_design_has_a_standing_pose():
    """standing_pose closes for every design the validation accepts at the ends and inside each key's range.

    Before: 6 of them had none (a leg-length range folding less than ~0.72 rad, leg-pitch or ankle-pitch
    ranges without the flat-foot angle), and a Design-tab change to one raised in Session.set_design.
    """
    d0 = default_design()
    assert standing_pose(d0)[0].height == pytest.approx(0.8 * d0.ankle_reach_m[1] + d0.l4)  # unchanged where it stood
    checked = 0
    for f in FIELDS:
        for frac in (0.0, 0.01, 0.25, 0.5, 0.75, 0.99, 1.0):
            try:
                d = d0.with_values({f.key: f.lower + frac * (f.upper - f.lower)})
            except InvalidDesign:
                continue
            target, q = standing_pose(d)
            assert all(d.joints[n].lower - 1e-9 <= v <= d.joints[n].upper + 1e-9
                       for n, v in zip(ACTUATED_JOINTS, q, strict=True))
            np.testing.assert_allclose(forward_kinematics(d, np.array(q)).position_m, target.position_m, atol=1e-7)
            checked += 1
    assert checked >= 340


def test_the_boundary_is_reachable_and_just_past_it_is_not():
    d = default_design()
    start = standing_pose(d)[0]
    goal = SoleTarget(x=0.0, y=0.0, height=5.0)  # far below any reach
    with pytest.raises(UnreachableTarget):
        goal.solve(d)
    best, q = boundary_target(d, start, goal)
    np.testing.assert_allclose(forward_kinematics(d, np.array(q)).position_m, best.position_m, atol=1e-9)
    s = (best.height - start.height) / (goal.height - start.height)  # the share of the way it went
    past = start.toward(goal, s + 2.0 ** -13)
    with pytest.raises(UnreachableTarget):
        past.solve(d)
    assert best.height > start.height
    # a start the design cannot reach: the way starts from the standing pose
    best2, _ = boundary_target(d, SoleTarget(height=9.0), goal)
    assert best2.height >= start.height - 1e-12


def _frame(model, q, frame):
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return np.array(data.oMf[model.getFrameId(frame)].translation)


def test_the_swing_arc_is_where_pinocchio_puts_the_ankle_as_the_leg_pitch_turns():
    d = default_design()
    q = np.array([0.0, 0.0, 0.2, -0.8, 0.0, 0.0])
    pts = swing_arc(d, q, n=9)
    r = d.joints["leg_pitch"]
    th = np.linspace(max(r.lower, 0.2 - 0.7), min(r.upper, 0.2 + 0.7), 9)
    model = pinocchio_model(d)
    for p, t in zip(pts, th, strict=True):
        qt = q.copy()
        qt[ACTUATED_JOINTS.index("leg_pitch")] = t
        np.testing.assert_allclose(p, _frame(model, qt, ANKLE_FRAME), atol=1e-9)
    with pytest.raises(InvalidInput, match="finite"):
        swing_arc(d, [0.0, 0.0, np.nan, 0.0, 0.0, 0.0])


def test_the_serial_knee_arc_is_where_pinocchio_puts_the_serial_ankle_as_the_knee_turns():
    d = default_design()
    g = serial_geometry(d)
    lo, hi = float(g.lower_limits[3]), float(g.upper_limits[3])
    pts = serial_knee_arc(g.upper_m, g.lower_m, lo, hi, n=7)
    model = serial_pinocchio_model(d)
    for p, k in zip(pts, np.linspace(lo, hi, 7), strict=True):
        q = np.zeros(6)
        q[SERIAL_ACTUATED_JOINTS.index("knee")] = k
        np.testing.assert_allclose(p, _frame(model, q, ANKLE_FRAME), atol=1e-9)
