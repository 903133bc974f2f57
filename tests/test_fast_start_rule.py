"""The start-pose rule (``start_foot``) on every leg: DecARt, DecARt-S and the peers (skipped without them).

``leg_tilt``: every joint but the hip pitch and the knee at its neutral value (Cassie: the passive
joints close the loops), the foot point on the ±30° targets. ``flat``: the foot also at its neutral
orientation with every joint in range, or an error naming the joint and the angle it would need.
"""

from __future__ import annotations

import numpy as np
import pytest

from decart_kin.errors import InvalidInput
from decart_kin.fast import FastParams, leg_for_design, leg_from_urdf, swing_geometry
from decart_kin.fast.loops import loop_residual
from decart_kin.fast.peers import PEERS, peer_path, peers_dir

CASSIE = peers_dir() / "cassie" / "cassie_fixed.xml"
LEGS = ["DecARt", "DecARt-S", *sorted(PEERS), "Cassie"]
#: legs whose ankle range cannot hold the foot flat at the ±30° poses (measured; the error names the joint)
FLAT_IMPOSSIBLE = {"T1"}


def _leg(name, design):
    if name in ("DecARt", "DecARt-S"):
        return leg_for_design(design, serial=name == "DecARt-S")
    if name == "Cassie":
        if not CASSIE.is_file():
            pytest.skip("../shared/peers/cassie absent")
        return leg_from_urdf(CASSIE, "left-foot", "left-hip-pitch",
                             "left-hip-roll,left-hip-yaw,left-hip-pitch,left-knee,left-shin,left-tarsus,left-foot",
                             "left-knee")
    p = peer_path(name)
    if p is None:
        pytest.skip(f"{name} absent from ../shared/peers")
    s = PEERS[name]
    return leg_from_urdf(p, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint)


def _foot(leg, q):
    import pinocchio as pin

    d = leg.model.createData()
    pin.framesForwardKinematics(leg.model, d, q)
    return d.oMf[leg.foot_frame_id]


@pytest.mark.parametrize("name", LEGS)
def test_leg_tilt_keeps_the_other_joints_neutral(name, design):
    leg = _leg(name, design)
    g = swing_geometry(leg, FastParams(start_foot="leg_tilt"))
    m = leg.model
    assert g.start_foot == "leg_tilt" and not g.foot_flat
    swing = {m.joints[leg.hip_pitch_id].idx_q, m.joints[leg.knee_id].idx_q}
    neutral = leg.neutral_q
    passive_q = {m.joints[m.getJointId(n.split("[")[0])].idx_q + k for n in leg.passive
                 for k in range(m.joints[m.getJointId(n)].nq)}
    for q, p in ((g.q_start, g.p_start), (g.q_end, g.p_end)):
        np.testing.assert_allclose(_foot(leg, q).translation, p, atol=1e-7)
        for i in range(m.nq):
            if i not in swing and i not in passive_q:
                assert q[i] == pytest.approx(neutral[i], abs=1e-9), f"{name}: q[{i}] moved"
        assert loop_residual(leg, m.createData(), q) < 1e-7
        assert np.all(q[:m.nq] >= m.lowerPositionLimit - 1e-9) or m.nq != m.nv  # in range (tree legs)


@pytest.mark.parametrize("name", LEGS)
def test_flat_holds_the_foot_flat_or_names_the_joint(name, design):
    leg = _leg(name, design)
    if name in FLAT_IMPOSSIBLE:
        with pytest.raises(InvalidInput, match=r"start_foot=flat: turning the foot flat at the (start|end) pose "
                                               r"needs \w+ = -?\d+\.\d{4} rad .* outside its range"):
            swing_geometry(leg, FastParams(start_foot="flat"))
        return
    g = swing_geometry(leg, FastParams(start_foot="flat"))
    assert g.foot_flat and g.start_foot == "flat"
    m = leg.model
    for q, p in ((g.q_start, g.p_start), (g.q_end, g.p_end)):
        M = _foot(leg, q)
        np.testing.assert_allclose(M.translation, p, atol=1e-7)
        np.testing.assert_allclose(M.rotation, g.R_foot_ref, atol=1e-6)
        assert loop_residual(leg, m.createData(), q) < 1e-7
        for j in range(1, m.njoints):
            jm = m.joints[j]
            if jm.nq == 1 and jm.idx_q >= 0:
                assert m.lowerPositionLimit[jm.idx_q] - 1e-9 <= q[jm.idx_q] <= m.upperPositionLimit[jm.idx_q] + 1e-9


@pytest.mark.parametrize("name", LEGS)
def test_both_rules_share_the_swing(name, design):
    """Same L, apex and end points under both rules (only the other joints differ)."""
    leg = _leg(name, design)
    a = swing_geometry(leg, FastParams(start_foot="leg_tilt"))
    try:
        b = swing_geometry(leg, FastParams(start_foot="flat"))
    except InvalidInput:
        assert name in FLAT_IMPOSSIBLE
        return
    assert a.swing_length_m == pytest.approx(b.swing_length_m) and a.apex_m == pytest.approx(b.apex_m)
    np.testing.assert_allclose(a.p_start, b.p_start)


@pytest.mark.parametrize("rule", ["leg_tilt", "flat"])
def test_posture_target_follows_the_rule(design, rule):
    from decart_kin.fast._simulate import PostureTarget

    leg = leg_for_design(design)
    P = FastParams(start_foot=rule)
    g = swing_geometry(leg, P)
    pt = PostureTarget(leg, g, P)
    m = leg.model
    swing = [m.joints[leg.hip_pitch_id].idx_q, m.joints[leg.knee_id].idx_q]
    others = [i for i in range(m.nq) if i not in swing]
    targets = pt.along(100, 0.002)
    if rule == "leg_tilt":
        assert targets is None and np.array_equal(pt.base, leg.neutral_q)  # constant: the neutral pose
        return
    assert targets is not None
    np.testing.assert_allclose(targets[0][others], g.q_start[others])  # the flat-foot ankle angles at lift-off
    np.testing.assert_allclose(targets[-1][others], g.q_end[others], atol=2e-3)  # ... moving to touch-down's
    np.testing.assert_allclose(targets[:, swing], np.broadcast_to(leg.neutral_q[swing], (100, 2)))
    assert not np.allclose(g.q_start[others], leg.neutral_q[others])  # the rule really moved the ankles
