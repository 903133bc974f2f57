"""``decart export``: modified designs out as URDF (DecARt or DecARt-S), recorded so they can be reloaded."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from decart_kin import cli
from decart_kin.conventions import KNEE_JOINT
from decart_kin.design import FIELDS, default_design, load
from decart_kin.urdf import convert_serial_bytes, design_from_urdf

ROOT = Path(__file__).resolve().parents[1]


def run(*argv: str) -> int:
    return cli.main(list(argv))


def _effort(model, joint: str) -> float:
    return float(model.effortLimit[model.joints[model.getJointId(joint)].idx_v])


def _sole_z(model) -> float:
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    return float(data.oMf[model.getFrameId("sole")].translation[2])


def test_list_shows_every_key_unit_range_and_value(capsys):
    assert run("export", "--list", "--set", "thigh_length=0.3") == 0
    out = capsys.readouterr().out
    lines = {line.split()[0]: line for line in out.splitlines() if line and not line.startswith("#")}
    design = default_design()
    for f in FIELDS:
        assert f.key in lines, f.key
        line = lines[f.key]
        assert f" {f.unit} " in line and f"[{f.lower:g}, {f.upper:g}]" in line
        expected = 0.3 if f.key == "thigh_length" else design.get(f.key)
        assert f" {expected!r} " in line


def test_list_json(capsys):
    assert run("export", "--list", "--json") == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["key"] for r in rows] == [f.key for f in FIELDS]
    row = next(r for r in rows if r["key"] == "leg_pitch_motor.effort")
    assert row["unit"] == "N·m" and row["value"] == default_design().motors["leg_pitch_motor"].effort


def test_set_changes_are_visible_in_the_urdf(tmp_path):
    out = tmp_path / "leg.urdf"
    assert run("export", "--set", "thigh_length=0.30", "--set", "leg_pitch_motor.effort=150", "-o", str(out)) == 0
    model = pin.buildModelFromUrdf(str(out), mimic=True)
    assert model.nq == 6
    assert _effort(model, "leg_pitch") == 150.0
    d = default_design()
    assert _sole_z(model) == pytest.approx(-(d.l1 + 2 * 0.30 + d.l3 + d.l4), abs=1e-12)
    assert 'effort="150.0"' in out.read_text()
    recorded = design_from_urdf(out.read_bytes())
    assert recorded.l2 == 0.30 and recorded.motors["leg_pitch_motor"].effort == 150.0


def test_serial_export_records_the_design_and_matches_convert_serial(tmp_path):
    par, ser = tmp_path / "leg.urdf", tmp_path / "leg_s.urdf"
    assert run("export", "--set", "shin_mass=0.7", "-o", str(par)) == 0
    assert run("export", "--set", "shin_mass=0.7", "--serial", "-o", str(ser)) == 0
    assert ser.read_bytes() == convert_serial_bytes(par)[0]
    assert design_from_urdf(ser.read_bytes()).masses.shin_mass == 0.7
    model = pin.buildModelFromUrdf(str(ser))
    assert model.nq == 6 and KNEE_JOINT in list(model.names)
    assert pin.computeTotalMass(model) == pytest.approx(
        pin.computeTotalMass(pin.buildModelFromUrdf(str(par), mimic=True)), abs=1e-12
    )


@pytest.mark.parametrize("serial", [False, True])
def test_export_load_export_is_byte_identical(tmp_path, serial):
    flag = ["--serial"] if serial else []
    a, b, c = tmp_path / "a.urdf", tmp_path / "b.urdf", tmp_path / "c.urdf"
    toml = tmp_path / "a.toml"
    args = ["--set", "thigh_length=0.31", "--set", "ankle_pitch.lower=-2.0", "--set", "foot_mass=0.6"]
    assert run("export", *args, *flag, "-o", str(a), "--design-out", str(toml)) == 0
    assert run("export", "--design", str(a), *flag, "-o", str(b)) == 0
    assert a.read_bytes() == b.read_bytes()
    assert run("export", "--design", str(toml), *flag, "-o", str(c)) == 0
    assert c.read_bytes() == a.read_bytes()
    assert load(toml).l2 == 0.31


def test_default_export_equals_committed_urdfs(tmp_path):
    a, s = tmp_path / "a.urdf", tmp_path / "s.urdf"
    assert run("export", "-o", str(a)) == 0 and run("export", "--serial", "-o", str(s)) == 0
    hint = "regenerate: decart urdf -o urdf/decart.urdf && decart convert-serial urdf/decart.urdf -o urdf/decart_s.urdf"
    assert a.read_bytes() == (ROOT / "urdf" / "decart.urdf").read_bytes(), hint
    assert s.read_bytes() == (ROOT / "urdf" / "decart_s.urdf").read_bytes(), hint


@pytest.mark.parametrize(
    ("setting", "expected"),
    [
        ("thigh_lenght=0.3", ["thigh_lenght: unknown key", "thigh_length", "decart export --list"]),
        ("thigh_length=abc", ["thigh_length: 'abc' is not a number", "[0.05, 1] m"]),
        ("thigh_length=nan", ["not a finite number", "[0.05, 1] m"]),
        ("thigh_length=2.5", ["thigh_length: 2.5 is out of range", "[0.05, 1] m"]),
        ("leg_pitch_motor.effort=0", ["leg_pitch_motor.effort: 0.0 is out of range", "[0.1, 5000] N·m"]),
        ("thigh_length", ["expected KEY=VALUE"]),
    ],
)
def test_bad_set_is_rejected_with_the_valid_range(tmp_path, capsys, setting, expected):
    out = tmp_path / "x.urdf"
    assert run("export", "--set", setting, "-o", str(out)) == 2
    err = capsys.readouterr().err
    for text in expected:
        assert text in err
    assert not out.exists()


def test_every_bad_set_is_reported_at_once(capsys):
    assert run("export", "--set", "foo=1", "--set", "foot_mass=-1", "--list") == 2
    err = capsys.readouterr().err
    assert "foo: unknown key" in err and "foot_mass: -1.0 is out of range" in err


def test_cross_field_check_is_reported(capsys, tmp_path):
    args = ["--set", "hip_link_length=0", "--set", "knee_link_length=0", "--set", "leg_length.lower=-1.55"]
    assert run("export", *args, "--set", "thigh_length=0.05", "-o", str(tmp_path / "x.urdf")) == 2
    assert "leg_length.lower" in (err := capsys.readouterr().err) and "folds the leg" in err


def test_bad_design_files(tmp_path, capsys):
    plain = tmp_path / "plain.urdf"
    plain.write_bytes(b'<?xml version="1.0"?><robot name="r"><link name="a"/></robot>')
    assert run("export", "--design", str(plain), "-o", str(tmp_path / "o.urdf")) == 2
    assert "decart-design" in capsys.readouterr().err
    assert run("export", "--design", str(tmp_path / "missing.toml"), "-o", str(tmp_path / "o.urdf")) == 2
    assert "cannot read" in capsys.readouterr().err
    broken = tmp_path / "broken.toml"
    broken.write_text("[geometry\n")
    assert run("export", "--design", str(broken), "-o", str(tmp_path / "o.urdf")) == 2
    assert "not valid TOML" in capsys.readouterr().err


def test_cli_entry_point_writes_a_pinocchio_model(tmp_path):
    """The installed console script, as an external check would drive it."""
    out = tmp_path / "leg_s.urdf"
    proc = subprocess.run(
        [sys.executable, "-m", "decart_kin.cli", "export", "--serial", "--set", "leg_length_motor.effort=200",
         "-o", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    model = pin.buildModelFromUrdf(str(out))
    assert _effort(model, KNEE_JOINT) == 200.0
    np.testing.assert_array_equal(model.lowerPositionLimit[3], 0.0)


def test_unwritable_output_is_an_error_naming_the_path(tmp_path, capsys):
    target = tmp_path / "no" / "such" / "dir" / "x.urdf"
    assert run("export", "-o", str(target)) == 2
    assert str(target) in capsys.readouterr().err
    assert run("convert-serial", str(ROOT / "urdf" / "decart.urdf"), "-o", str(target)) == 2
    assert "cannot write" in capsys.readouterr().err
