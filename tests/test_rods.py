"""The ankle rod linkage: loop closure, inverse/forward, Jacobian, loads, claims, errors, CLI contract."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from decart_kin import rods
from decart_kin.cli import main
from decart_kin.design import FIELD_MAP, default_design, dumps, loads
from decart_kin.errors import DecartError, InvalidDesign, InvalidInput, UnreachableTarget

D = default_design()
WR = rods.working_range(D)
K_LO, K_HI = WR["leg_length"]
R_LO, R_HI = WR["ankle_roll"]
P_LO, P_HI = WR["ankle_pitch"]

knee = st.floats(K_LO, K_HI)
roll = st.floats(R_LO, R_HI)
pitch = st.floats(P_LO, P_HI)
poses = st.lists(st.tuples(knee, roll, pitch), min_size=1, max_size=64)


def _batch(ps):
    a = np.array(ps, dtype=float)
    return a[:, 0], a[:, 1], a[:, 2]


def _dense_sweep(n_knee=301, roll=0.0, pitch=0.0):
    j3 = np.linspace(K_HI, K_LO, n_knee)  # stretched -> crouched
    return j3, rods.solve_rods(D, j3, roll, pitch)


# ---------------------------------------------------------------------------
# loop closure and the round trip


@settings(max_examples=60, deadline=None)
@given(poses)
def test_loop_closure_residual_within_1e_9(ps):
    j3, r, p = _batch(ps)
    s = rods.solve_rods(D, j3, r, p)
    assert s.residual.shape == j3.shape
    assert np.all(np.isfinite(s.residual))
    assert s.residual.max() <= 1e-9
    # the end points themselves: each rod's length is its nominal length, pushrods included
    lengths = np.linalg.norm(s.endpoints[..., 1, :] - s.endpoints[..., 0, :], axis=-1)
    rho = D.l2 + D.rods.pushrod_length_over_shin
    assert np.allclose(lengths[:, [4, 9]], rho, atol=1e-9, rtol=0)
    assert np.allclose(lengths[:, [0, 1, 5, 6]], D.l2, atol=1e-9, rtol=0)


@settings(max_examples=60, deadline=None)
@given(poses)
def test_inverse_then_forward_round_trip(ps):
    j3, r, p = _batch(ps)
    m = rods.solve_rods(D, j3, r, p).motor_angles
    f = rods.forward_rods(D, j3, m[:, 0], m[:, 1])
    assert np.abs(f.ankle_roll - r).max() <= 1e-9
    assert np.abs(f.ankle_pitch - p).max() <= 1e-9
    assert f.residual.max() <= 1e-9


def test_batch_shapes_broadcast():
    j3 = np.linspace(K_LO, K_HI, 4)[:, None]
    p = np.linspace(P_LO, P_HI, 3)[None, :]
    s = rods.solve_rods(D, j3, 0.1, p)
    assert s.motor_angles.shape == (4, 3, 2)
    assert s.endpoints.shape == (4, 3, rods.N_RODS, 2, 3)
    one = rods.solve_rods(D, float(j3[2, 0]), 0.1, float(p[0, 1]))
    assert one.motor_angles.shape == (2,)
    assert np.allclose(one.motor_angles, s.motor_angles[2, 1], atol=1e-15)
    assert np.allclose(rods.inverse_motor_angles(D, j3, 0.1, p), s.motor_angles, atol=0)


def test_reference_pose_has_zero_motor_angles_and_knee_turns_motors_one_to_one():
    s = rods.solve_rods(D, 0.0, 0.0, 0.0)
    assert np.allclose(s.motor_angles, 0.0, atol=1e-12)
    j3 = np.linspace(K_LO, K_HI, 7)
    m = rods.solve_rods(D, j3, 0.3, -0.2).motor_angles
    assert np.allclose(m - m[-1], -(j3 - j3[-1])[:, None], atol=1e-12)  # parallelograms: motor = lever - knee


def test_endpoints_are_in_the_hip_link_frame():
    s = rods.solve_rods(D, -0.8, 0.0, 0.0)
    pv = s.pivots
    assert np.allclose(pv["leg_length_axis"], [0, 0, -D.l1])
    assert np.isclose(pv["ankle"][2], -D.leg_length(-0.8))
    assert np.allclose(pv["ankle"][:2], 0.0, atol=1e-15)
    # the thigh rods start on a circle of the crank radius about the motor, in the channel planes
    e = s.endpoints
    for c, name in ((0, "motor_a"), (1, "motor_b")):
        assert np.isclose(np.linalg.norm(e[5 * c, 0] - pv[name]), D.rods.thigh_crank_radius)
        assert np.isclose(e[5 * c, 0, 1], (1 - 2 * c) * D.rods.lateral_offset)
    # a pushrod ends on the foot ball joint
    assert np.allclose(e[4, 1], pv["ball_a"]) and np.allclose(e[9, 1], pv["ball_b"])


# ---------------------------------------------------------------------------
# Jacobian and statics


@settings(max_examples=30, deadline=None)
@given(poses)
def test_jacobian_matches_finite_differences(ps):
    j3, r, p = _batch(ps)
    h = 1e-6
    r = np.clip(r, R_LO + h, R_HI - h)
    p = np.clip(p, P_LO + h, P_HI - h)
    jac = rods.rod_jacobian(D, j3, r, p)

    def m(dr=0.0, dp=0.0, dk=0.0):
        return rods.inverse_motor_angles(D, np.clip(j3 + dk, K_LO, K_HI), r + dr, p + dp)

    fd_r = (m(dr=h) - m(dr=-h)) / (2 * h)
    fd_p = (m(dp=h) - m(dp=-h)) / (2 * h)
    assert np.abs(jac.motor_per_ankle[..., 0] - fd_r).max() < 1e-6
    assert np.abs(jac.motor_per_ankle[..., 1] - fd_p).max() < 1e-6
    eye = np.einsum("...ij,...jk->...ik", jac.motor_per_ankle, jac.ankle_per_motor)
    assert np.allclose(eye, np.eye(2), atol=1e-9)
    inside = (j3 > K_LO + h) & (j3 < K_HI - h)
    fd_k = (m(dk=h) - m(dk=-h))[inside] / (2 * h)
    assert np.allclose(fd_k, jac.motor_per_knee[inside], atol=1e-6)


def test_statics_pair_forces_and_pushrods_balance_the_motor_torque():
    s = rods.solve_rods(D, -0.6, 0.25, -0.9, ankle_torque=(3.0, 20.0))
    jac = rods.rod_jacobian(D, -0.6, 0.25, -0.9)
    # virtual work: ankle torque = J^T motor torque
    assert np.allclose(jac.motor_per_ankle.T @ s.motor_torque, [3.0, 20.0], atol=1e-9)
    # each front/rear pair carries the whole channel torque: sum of f_i * s_i = -tau_m
    for c in range(2):
        for k0 in (0, 2):
            tot = 0.0
            for k in (k0, k0 + 1):
                i = 5 * c + k
                a, b = s.endpoints[i]
                pivot = s.pivots[("motor_" if k0 == 0 else "idler_") + "ab"[c]]
                arm, e = a - pivot, (b - a) / np.linalg.norm(b - a)
                tot += s.axial_force[i] * np.cross(arm, e)[1]
            assert np.isclose(tot, -s.motor_torque[c], rtol=1e-9, atol=1e-9)
            # and the shares sum to one
            assert np.isclose(s.load_share[5 * c + k0] + s.load_share[5 * c + k0 + 1], 1.0)
    assert np.isclose(s.load_share[4] + s.load_share[9], 1.0)
    # one more pair check: shares equal the squared moment arms normalised (the spring model)
    ms = s.dead_centre_margin[[0, 1]]
    assert np.isclose(s.load_share[0] / s.load_share[1], (np.sin(ms[0]) / np.sin(ms[1])) ** 2)


# ---------------------------------------------------------------------------
# the published claims


def test_active_set_switches_between_stretched_and_crouched():
    for r, p in ((0.0, 0.0), (0.3, -0.5), (-0.5, -1.4), (0.0, 0.5)):
        j3, s = _dense_sweep(roll=r, pitch=p)
        for stage in ("thigh", "knee"):
            sets = s.active_set(stage)  # (n, 2)
            for c in range(2):
                assert len(set(sets[:, c])) == 2, (r, p, stage, c)
    # at the neutral ankle the front set works stretched and the rear set crouched
    j3, s = _dense_sweep()
    assert set(s.active_set("thigh")[0]) == {"front"} and set(s.active_set("knee")[0]) == {"front"}
    assert set(s.active_set("thigh")[-1]) == {"rear"} and set(s.active_set("knee")[-1]) == {"rear"}


def _set_margins(s):
    fr = np.array([x == "front" for x in rods.ROD_SETS])
    return s.dead_centre_margin[..., fr].min(-1), s.dead_centre_margin[..., ~fr].min(-1)


def test_never_both_sets_within_5_degrees_of_a_dead_centre():
    j3 = np.linspace(K_LO, K_HI, 241)[:, None, None]
    r = np.linspace(R_LO, R_HI, 9)[None, :, None]
    p = np.linspace(P_LO, P_HI, 45)[None, None, :]
    s = rods.solve_rods(D, j3, r, p)
    front, rear = _set_margins(s)
    worst = np.maximum(front, rear).min()
    assert worst >= math.radians(5.0), math.degrees(worst)
    # and each set does come close on its own somewhere (the other one carries the load there)
    assert front.min() < math.radians(5.0) and rear.min() < math.radians(5.0)
    # a rod at a dead centre is never the active one of its pair
    pair = np.array([st_ != "pushrod" for st_ in rods.ROD_STAGES])
    dead = s.dead_centre_margin[..., pair] < math.radians(5.0)
    assert not np.any(dead & s.active[..., pair])


def test_compacted_knee_keeps_the_ankle_range_and_torque():
    p = np.linspace(P_LO, P_HI, 61)
    r = np.linspace(R_LO, R_HI, 13)[:, None]
    jac = rods.rod_jacobian(D, K_LO, r, p)
    assert math.degrees(P_HI - P_LO) >= 100 and math.degrees(R_HI - R_LO) >= 60
    assert jac.max_pitch_torque[r[:, 0] == 0.0].min() > 20.0  # N·m, pure pitch at zero roll
    assert jac.max_roll_torque.min() > 15.0  # N·m anywhere in the box
    # the pushrod stage lies in the shin: the compacted knee serves the ankle like the stretched one
    jac0 = rods.rod_jacobian(D, K_HI, r, p)
    assert np.allclose(jac.max_pitch_torque, jac0.max_pitch_torque)


# ---------------------------------------------------------------------------
# errors


@pytest.mark.parametrize(
    ("args", "exc", "words"),
    [
        ((K_LO - 0.1, 0.0, 0.0), InvalidInput, ["leg_length_angle", "valid range"]),
        ((0.1, 0.0, 0.0), InvalidInput, ["leg_length_angle", "0.1"]),
        ((-0.5, 1.0, 0.0), InvalidInput, ["ankle_roll", "1", "valid range"]),
        ((-0.5, 0.0, -2.0), InvalidInput, ["ankle_pitch", "-2", "valid range"]),
        ((-0.5, 0.0, 2.0), InvalidInput, ["ankle_pitch", "2"]),
        ((-0.5, float("nan"), 0.0), InvalidInput, ["ankle_roll", "non-finite"]),
    ],
)
def test_out_of_range_poses_raise_naming_value_and_range(args, exc, words):
    with pytest.raises(exc) as info:
        rods.solve_rods(D, *args)
    for w in words:
        assert w in str(info.value)


def test_pitch_inside_the_joint_range_but_beyond_the_rods_is_unreachable():
    # the default joint range is the rods' range; widen the joint to see the rods' own limit
    wide = D.with_values({"ankle_pitch.lower": -2.4, "ankle_pitch.upper": 1.2})
    with pytest.raises(UnreachableTarget) as info:
        rods.solve_rods(wide, -0.5, 0.0, -2.0)
    for w in ("ankle_pitch", "-2", "joint range", "rods serve"):
        assert w in str(info.value)


def test_batch_error_names_the_index():
    wide = D.with_values({"ankle_pitch.lower": -2.4, "ankle_pitch.upper": 1.2})
    p = np.zeros(5)
    p[3] = 1.0
    with pytest.raises(UnreachableTarget, match=r"batch index \(3,\)"):
        rods.solve_rods(wide, -0.3, 0.0, p)


def test_forward_out_of_reach_raises():
    with pytest.raises(UnreachableTarget, match="ankle_motor_a"):
        rods.forward_rods(D, -0.5, 2.5, -2.5)
    with pytest.raises(InvalidInput, match="leg_length_angle"):
        rods.forward_rods(D, 0.5, 0.0, 0.0)


def test_design_rejects_loops_that_cannot_close_and_says_where():
    with pytest.raises(InvalidDesign) as info:
        D.with_values({"rods.pushrod_length_over_shin": 0.1})
    msg = str(info.value)
    assert "pushrod loop a" in msg and "ankle_pitch" in msg and "ankle_roll" in msg
    with pytest.raises(InvalidDesign) as info:
        g = D.rods
        D.with_values({"rods.knee_front_phase": g.thigh_front_phase, "rods.knee_rear_phase": g.thigh_rear_phase})
    assert "both within 5 deg" in str(info.value) and "leg_length" in str(info.value)
    # several problems at once
    with pytest.raises(InvalidDesign) as info:
        D.with_values({"rods.lever_radius": -1.0, "rods.foot_x": 9.0})
    assert len(info.value.problems) == 2


def test_rod_keys_are_design_fields_and_round_trip():
    assert "rods.pushrod_length_over_shin" in FIELD_MAP
    d2 = D.with_values({"rods.lever_radius": 0.062})
    assert d2.get("rods.lever_radius") == 0.062
    assert loads(dumps(d2)) == d2
    assert "[rods]" in dumps(D) and "lever_radius = 0.06  # [m]" in dumps(D)
    # a longer shin keeps the rods valid (the pushrod is given relative to the shin)
    d3 = D.with_values({"thigh_length": 0.33})
    assert rods.solve_rods(d3, -1.0, 0.0, 0.0).residual <= 1e-9


def test_design_without_rods_section_is_a_clear_error():
    text = dumps(D).split("[rods]")[0]
    d = loads(text)
    assert d.rods is None
    with pytest.raises(InvalidDesign, match="no \\[rods\\] section"):
        rods.solve_rods(d, 0.0, 0.0, 0.0)


# ---------------------------------------------------------------------------
# CLI contract


def _cli_json(capsys, *args):
    code = main(["rods", *args, "--json"])
    out = capsys.readouterr().out
    assert code == 0
    return json.loads(out)


def test_cli_json_contract(capsys):
    out = _cli_json(capsys, "--leg-length-angle", "-0.7", "--ankle-roll", "0.1", "--ankle-pitch", "-0.3")
    assert set(out["motor_angles"]) == {"ankle_motor_a", "ankle_motor_b"}
    assert all(isinstance(v, float) for v in out["motor_angles"].values())
    assert isinstance(out["residual"], float) and out["residual"] <= 1e-9
    assert len(out["rods"]) == rods.N_RODS
    for r in out["rods"]:
        assert set(r) >= {"name", "set", "active", "load_share", "transmission_angle_rad", "dead_centre_margin_rad"}
        assert r["set"] in ("front", "rear") and isinstance(r["active"], bool)
        assert 0.0 <= r["load_share"] <= 1.0
        assert 0.0 <= r["dead_centre_margin_rad"] <= r["transmission_angle_rad"] + 1e-12 or r["stage"] == "pushrod"
        ends = np.array(r["endpoints"])
        assert ends.shape == (2, 3) and np.all(np.isfinite(ends))
    lib = rods.solve_rods(D, -0.7, 0.1, -0.3)
    assert np.allclose(list(out["motor_angles"].values()), lib.motor_angles, atol=1e-15)
    assert out["frame"] == "hip_link"


def test_cli_knee_sweep_shows_the_claims(capsys):
    seen = []
    for a in np.linspace(0.0, K_LO, 15):
        out = _cli_json(capsys, "--leg-length-angle", repr(float(a)), "--ankle-roll", "0", "--ankle-pitch", "0")
        assert out["residual"] <= 1e-9
        front = min(r["dead_centre_margin_rad"] for r in out["rods"] if r["set"] == "front")
        rear = min(r["dead_centre_margin_rad"] for r in out["rods"] if r["set"] == "rear")
        assert max(front, rear) >= math.radians(5.0)
        seen.append(tuple(r["active"] for r in out["rods"]))
    assert seen[0] != seen[-1]


def test_cli_out_of_range_exits_2_with_message(capsys):
    code = main(["rods", "--leg-length-angle", "-2", "--ankle-roll", "0", "--ankle-pitch", "0", "--json"])
    cap = capsys.readouterr()
    assert code == 2 and cap.out == ""
    assert "leg_length_angle" in cap.err and "valid range" in cap.err


def test_cli_table(capsys):
    assert main(["rods", "--leg-length-angle", "-1.2", "--ankle-roll", "-0.2", "--ankle-pitch", "-1.0"]) == 0
    out = capsys.readouterr().out
    assert "ankle_motor_a" in out and "thigh_front_a" in out and "residual" in out


def test_to_dict_index_errors():
    s = rods.solve_rods(D, [0.0, -1.0], 0.0, 0.0)
    assert s.to_dict(1)["leg_length_angle"] == -1.0
    with pytest.raises(DecartError):
        s.to_dict()
    with pytest.raises(DecartError):
        s.to_dict(5)
