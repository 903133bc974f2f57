"""FAST search and public API: consistency of the verdicts, limits matter, DecARt-S vs DecARt, errors, cancel."""

from __future__ import annotations

import json
import math
import threading

import pytest

from decart_kin.errors import Cancelled, InvalidInput
from decart_kin.fast import FastParams, FastResult, fast_for_design, fast_for_urdf, first_non_monotone, run_trial
from decart_kin.fast.peers import PEERS, peer_path


@pytest.fixture(scope="module")
def decart(design) -> FastResult:
    return fast_for_design(design)


def test_fast_is_the_shortest_passing_duration(decart):
    assert decart.status == "ok"
    r = decart.parameters.resolution_s
    by_T = {round(t.duration_s / r): t for t in decart.trials}
    n = round(decart.fast_s / r)
    assert by_T[n].passed and not by_T[n - 1].passed  # the bisection ended on adjacent grid points
    assert first_non_monotone(decart.trials) is None
    assert decart.walking_velocity_mps == pytest.approx(decart.swing_length_m / decart.fast_s)
    # the passing trial meets both criteria
    t = by_T[n]
    assert t.end_error_m <= 0.03 * decart.swing_length_m
    assert t.worst_velocity_error_mps <= 0.1
    assert not by_T[n - 1].passed and by_T[n - 1].reason


def test_limiting_factor_is_named(decart):
    lim = decart.limiting
    assert lim.kind in ("torque", "velocity")
    assert lim.joint in decart.model.joints
    assert lim.first_s is not None and lim.first_s >= 0


def test_raised_limits_are_faster(design, decart):
    x10 = fast_for_design(design, params=FastParams(torque_limit_scale=10.0, velocity_limit_scale=10.0))
    assert x10.fast_s < decart.fast_s
    free = fast_for_design(design, params=FastParams(torque_limit_scale=math.inf, velocity_limit_scale=math.inf,
                                                     t_guess_s=0.05))
    assert free.fast_s <= x10.fast_s
    assert free.parameters.to_dict()["torque_limit_scale"] == "inf"
    json.dumps(free.to_dict(), allow_nan=False)


def test_lower_limits_are_slower(design, decart):
    weak = fast_for_design(design, params=FastParams(torque_limit_scale=0.5))
    assert weak.fast_s > decart.fast_s


def test_serial_twin_is_slower(design, decart):
    pytest.importorskip("decart_kin.serial")
    s = fast_for_design(design, serial=True)
    assert s.status == "ok"
    assert s.swing_length_m == pytest.approx(decart.swing_length_m, rel=1e-6)
    assert s.fast_s > decart.fast_s


def test_result_json_has_no_nan_and_the_contract_keys(decart):
    d = decart.to_dict()
    text = json.dumps(d, allow_nan=False)
    for key in ("fast_s", "swing_length_m", "apex_m", "walking_velocity_mps", "limiting", "parameters", "trials"):
        assert key in d
    assert json.loads(text)["parameters"]["dt_s"] == 0.001
    for t in d["trials"]:
        assert len(t["t_s"]) == len(t["v_ref_mps"]) == len(t["v_mps"]) >= 1
        for k in ("duration_s", "passed", "worst_velocity_error_mps", "worst_position_error_m"):
            assert k in t


def test_no_passing_duration_is_a_clear_result(design):
    res = fast_for_design(design, params=FastParams(t_min_s=0.02, t_max_s=0.05, t_guess_s=0.03))
    assert res.status == "no_passing_duration"
    assert res.fast_s is None and res.walking_velocity_mps is None
    assert "no swing duration" in res.message
    d = res.to_dict()
    json.dumps(d, allow_nan=False)
    assert all(not t["passed"] for t in d["trials"])


def test_lower_bound_passes(design):
    res = fast_for_design(design, params=FastParams(torque_limit_scale=math.inf, velocity_limit_scale=math.inf,
                                                    t_min_s=0.3, t_guess_s=0.3))
    assert res.status == "at_lower_bound" and res.fast_s == pytest.approx(0.3)


def test_progress_and_cancel(design):
    calls = []
    fast_for_design(design, progress=lambda f, m: calls.append((f, m)))
    assert calls and calls[-1][0] == 1.0
    assert all(0.0 <= f <= 1.0 for f, _ in calls)
    ev = threading.Event()
    ev.set()
    with pytest.raises(Cancelled):
        fast_for_design(design, cancel=ev)
    n = []

    def cancel_later():  # a callable cancel, hit inside a trial
        n.append(1)
        return len(n) > 3

    with pytest.raises(Cancelled):
        fast_for_design(design, cancel=cancel_later)


def test_early_stop_does_not_change_the_verdicts(design, decart):
    from decart_kin.fast import leg_for_design, swing_geometry

    leg = leg_for_design(design)
    g = swing_geometry(leg)
    for T in (decart.fast_s - 0.001, decart.fast_s):
        a = run_trial(leg, g, T, FastParams(early_stop=True))
        b = run_trial(leg, g, T, FastParams(early_stop=False))
        assert a.passed == b.passed
        assert b.steps == round(T / 0.001)


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"dt_s": 0.0}, "dt_s"),
        ({"tilt_deg": 100.0}, "tilt_deg"),
        ({"length_factor": 1.5}, "length_factor"),
        ({"t_min_s": 1.0, "t_max_s": 0.5}, "t_min_s"),
        ({"posture": "nope"}, "posture"),
        ({"sim_substeps": 0}, "sim_substeps"),
        ({"foot_kp": float("nan")}, "foot_kp"),
        ({"resolution_s": 0.0001}, "resolution_s"),
    ],
)
def test_bad_params(changes, match):
    with pytest.raises(InvalidInput, match=match):
        FastParams(**changes)


def test_params_must_be_fastparams(design):
    with pytest.raises(InvalidInput, match="FastParams"):
        fast_for_design(design, params={"dt_s": 0.001})


def _g1():
    p = peer_path("G1")
    if p is None:
        pytest.skip("G1 absent from ../shared/peers")
    return p, PEERS["G1"]


def test_urdf_errors_list_the_names():
    p, s = _g1()
    with pytest.raises(InvalidInput, match="frames: .*left_ankle_roll_link"):
        fast_for_urdf(p, "no_such_frame", s.hip_pitch_joint, s.leg_joints)
    with pytest.raises(InvalidInput, match="joints: .*left_knee_joint"):
        fast_for_urdf(p, s.foot_frame, s.hip_pitch_joint, [*s.leg_joints[:-1], "no_such_joint"])
    with pytest.raises(InvalidInput, match="must be one of the leg joints"):
        fast_for_urdf(p, s.foot_frame, "right_hip_pitch_joint", s.leg_joints)
    with pytest.raises(InvalidInput, match="knee"):
        fast_for_urdf(p, s.foot_frame, s.hip_pitch_joint, [j for j in s.leg_joints if "knee" not in j])
    with pytest.raises(InvalidInput, match="does not exist"):
        fast_for_urdf(p.parent / "missing.urdf", s.foot_frame, s.hip_pitch_joint, s.leg_joints)


def test_peer_models_pass(peer):
    path, s = peer
    res = fast_for_urdf(path, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint)
    assert res.status == "ok" and 0.05 < res.fast_s < 2.0
    assert res.elapsed_s > 0  # the time itself is a benchmark figure (bench/fast_table.py, estimate_s)


def test_pass_fail_is_monotone_around_fast(design, decart):
    """A trial at every millisecond from FAST - 30 ms to FAST + 40 ms: fails below, passes from FAST on."""
    import numpy as np

    from decart_kin.fast import leg_for_design, scan

    Ts = np.round(np.arange(decart.fast_s - 0.030, decart.fast_s + 0.0405, 0.001), 6)
    trials = scan(leg_for_design(design), Ts)
    assert first_non_monotone(trials) is None
    first = min(t.duration_s for t in trials if t.passed)
    assert first == pytest.approx(decart.fast_s)


def test_reference_loop_gives_the_same_verdicts(design, decart):
    from decart_kin.fast import leg_for_design, swing_geometry
    from decart_kin.fast.reference import ReferenceRunner

    leg = leg_for_design(design)
    g = swing_geometry(leg)
    P = FastParams()
    for T in (decart.fast_s - 0.001, decart.fast_s):
        a = run_trial(leg, g, T, P)
        b = ReferenceRunner(leg, g, P).run(T)
        assert a.passed == b.passed
        if a.passed:
            assert a.end_error_m == pytest.approx(b.end_error_m, abs=1e-6)
            assert a.worst_velocity_error_mps == pytest.approx(b.worst_velocity_error_mps, abs=1e-6)


def test_progress_never_goes_back(design):
    seen = []
    fast_for_design(design, serial=False, params=FastParams(t_guess_s=1.0), progress=lambda f, m: seen.append(f))
    assert seen == sorted(seen) and seen[-1] == 1.0
