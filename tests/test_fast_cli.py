"""``decart fast`` CLI contract: JSON keys, --serial, --urdf, errors (exit 2), no pass (exit 1), --plot."""

from __future__ import annotations

import json

import pytest

from decart_kin.cli import main
from decart_kin.fast.peers import peer_path

KEYS = ("fast_s", "swing_length_m", "apex_m", "walking_velocity_mps", "limiting", "parameters", "trials")


def _run(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def test_json_contract(capsys):
    rc, out, _ = _run(capsys, ["fast", "--json"])
    assert rc == 0
    d = json.loads(out)
    for k in KEYS:
        assert k in d
    assert d["fast_s"] > 0 and d["walking_velocity_mps"] == pytest.approx(d["swing_length_m"] / d["fast_s"])
    assert d["limiting"]["joint"]
    t = d["trials"][0]
    for k in ("duration_s", "passed", "worst_velocity_error_mps", "worst_position_error_m", "t_s", "v_ref_mps",
              "v_mps"):
        assert k in t


def test_serial_json(capsys):
    pytest.importorskip("decart_kin.serial")
    _, out_d, _ = _run(capsys, ["fast", "--json"])
    rc, out, _ = _run(capsys, ["fast", "--serial", "--json"])
    assert rc == 0
    d, s = json.loads(out_d), json.loads(out)
    assert s["leg"] == "DecARt-S" and s["model"]["knee_joint"] == "knee"
    assert s["fast_s"] > d["fast_s"]


def test_table_and_progress(capsys, tmp_path):
    png = tmp_path / "v.png"
    rc, out, err = _run(capsys, ["fast", "--plot", str(png)])
    assert rc == 0
    assert "FAST" in out and "limiting" in out
    assert "100%" in err  # the progress bar
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_param_override(capsys):
    rc, out, _ = _run(capsys, ["fast", "--json", "--param", "foot_kp=400", "--param", "early_stop=false"])
    assert rc == 0
    p = json.loads(out)["parameters"]
    assert p["foot_kp"] == 400.0 and p["early_stop"] is False


@pytest.mark.parametrize(
    "argv, match",
    [
        (["fast", "--param", "nope=1"], "unknown parameter 'nope'; valid: length_factor"),
        (["fast", "--param", "dt_s=abc"], "dt_s='abc': expected a number"),
            (["fast", "--param", "start_foot=tilted"], "start_foot='tilted': choices leg_tilt, flat"),
            (["fast", "--param", "springs=soft"], "springs='soft': choices rigid, compliant"),
            (["fast", "--param", "early_stop=maybe"], "early_stop='maybe': expected true or false"),
            (["fast", "--param", "start_foot"], "expected NAME=VALUE"),
        (["fast", "--param", "dt_s=1"], "dt_s"),
        (["fast", "--foot-frame", "x"], "only apply with --urdf"),
        (["fast", "--urdf", "x.urdf"], "needs --foot-frame"),
        (["fast", "--urdf", "x.urdf", "--serial", "--foot-frame", "a"], "cannot be combined"),
        (["fast", "--urdf", "/nonexistent.urdf", "--foot-frame", "a", "--hip-pitch-joint", "b", "--leg-joints", "b,c"],
         "does not exist"),
        (["fast", "--plot", "out.jpg"], "must end in .png"),
    ],
)
def test_errors_exit_2(capsys, argv, match):
    rc, _, err = _run(capsys, argv)
    assert rc == 2
    assert match in err


def test_no_passing_duration_exit_1(capsys):
    rc, out, err = _run(capsys, ["fast", "--json", "--param", "t_max_s=0.05", "--param", "t_guess_s=0.03"])
    assert rc == 1
    d = json.loads(out)
    assert d["fast_s"] is None and d["status"] == "no_passing_duration"
    assert "no swing duration" in err


def test_urdf_peers(capsys, peer):
    path, s = peer
    argv = ["fast", "--urdf", str(path), "--foot-frame", s.foot_frame, "--hip-pitch-joint", s.hip_pitch_joint,
            "--leg-joints", ",".join(s.leg_joints), "--json"]
    rc, out, _ = _run(capsys, argv)
    assert rc == 0
    d = json.loads(out)
    assert d["model"]["knee_joint"] == s.knee_joint  # guessed from the names
    assert d["fast_s"] > 0 and d["elapsed_s"] > 0  # the time itself is a benchmark figure (bench/fast_table.py)


def test_urdf_missing_joint_lists_names(capsys):
    path = peer_path("G1")
    if path is None:
        pytest.skip("G1 absent from ../shared/peers")
    rc, _, err = _run(capsys, ["fast", "--urdf", str(path), "--foot-frame", "left_ankle_roll_link",
                               "--hip-pitch-joint", "left_hip_pitch_joint", "--leg-joints",
                               "left_hip_pitch_joint,left_knee_joint,bogus", "--json"])
    assert rc == 2 and "bogus" in err and "left_ankle_pitch_joint" in err
