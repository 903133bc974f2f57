"""The design file: loading, validation that reports every bad field, round trips."""

from __future__ import annotations

import math

import pytest

from decart_kin.design import FIELD_MAP, FIELDS, default_design, dumps, from_dict, load, loads, to_dict
from decart_kin.errors import InvalidDesign
from tests.conftest import REPO


def test_default_design_is_the_documented_leg(design):
    # a ~35 kg humanoid's leg: stretched hip-pitch-axis-to-ankle 0.72 m
    assert math.isclose(design.leg_length(0.0), 0.72, abs_tol=1e-12)
    assert 5.0 < sum(v for k, v in design.values().items() if k.endswith("_mass")) < 9.0
    for m in design.motors.values():
        assert m.source, "every actuator figure names its source"


def test_repo_design_file_is_the_packaged_default():
    assert load(REPO / "urdf" / "decart.toml") == default_design()


def test_dumps_loads_round_trip(design):
    text = dumps(design)
    assert loads(text) == design
    assert dumps(loads(text)) == text


def test_every_field_has_unit_and_range(design):
    values = design.values()
    assert set(values) == set(FIELD_MAP)
    for f in FIELDS:
        assert f.unit in {"m", "kg", "rad", "N·m", "rad/s"}
        assert f.lower <= values[f.key] <= f.upper, f.key


def test_one_error_lists_every_bad_field(design):
    data = to_dict(design)
    data["geometry"]["thigh_length"] = -0.1
    data["masses"]["foot_mass"] = "heavy"
    data["motors"]["leg_pitch_motor"]["effort"] = 1e9
    data["joints"]["hip_roll"] = {"lower": 0.4, "upper": 0.2}
    del data["geometry"]["ankle_height"]
    data["geometry"]["shoe_size"] = 42
    with pytest.raises(InvalidDesign) as e:
        from_dict(data, source="bad.toml")
    probs = "\n".join(e.value.problems)
    assert len(e.value.problems) == 6
    assert "thigh_length: -0.1 is out of range; valid range [0.05, 1] m" in probs
    assert "foot_mass: 'heavy' is not a number" in probs
    assert "leg_pitch_motor.effort: 1000000000.0 is out of range; valid range [0.1, 5000] N·m" in probs
    assert "hip_roll.lower: 0.4 must be below hip_roll.upper = 0.2" in probs
    assert "ankle_height: missing from [geometry]" in probs
    assert "geometry.shoe_size: unknown field" in probs
    assert str(e.value).startswith("bad.toml: 6 invalid field(s)")


def test_nan_and_bool_are_not_numbers(design):
    data = to_dict(design)
    data["geometry"]["thigh_length"] = float("nan")
    data["geometry"]["knee_link_length"] = True
    with pytest.raises(InvalidDesign) as e:
        from_dict(data)
    assert len(e.value.problems) == 2


def test_leg_that_folds_through_the_hip_is_rejected(design):
    with pytest.raises(InvalidDesign, match="leg_length.lower: .* folds the leg"):
        design.with_values({"hip_link_length": 0.0, "knee_link_length": 0.0, "leg_length.lower": -1.55})


def test_with_values_changes_only_what_was_asked(design):
    d2 = design.with_values({"thigh_length": 0.30, "leg_pitch_motor.effort": 150})
    assert d2.l2 == 0.30 and d2.motors["leg_pitch_motor"].effort == 150.0
    changed = {k for k, v in d2.values().items() if v != design.values()[k]}
    assert changed == {"thigh_length", "leg_pitch_motor.effort"}
    assert d2.digest() != design.digest() and hash(d2) != hash(design)


def test_a_motor_edited_by_hand_keeps_no_stale_source_note(design):
    before = design.motors["leg_pitch_motor"]
    assert "88 N·m" in before.source  # the shipped note states the shipped figures
    d2 = design.with_values({"leg_pitch_motor.effort": 120})
    src = d2.motors["leg_pitch_motor"].source
    assert "88 N·m" not in src and "effort 120 N·m" in src and "velocity 32 rad/s" in src, src
    assert "Unitree G1 hip pitch" in src  # where the figures started from
    assert d2.motors["ankle_motor_a"].source == design.motors["ankle_motor_a"].source  # untouched motors keep theirs
    assert design.with_values({"thigh_length": 0.3}).motors["leg_pitch_motor"].source == before.source
    assert design.with_values({"leg_pitch_motor.effort": before.effort}).digest() == design.digest()  # no change


def test_with_values_rejects_unknown_and_out_of_range(design):
    with pytest.raises(InvalidDesign, match="thigh_lenght: unknown key"):
        design.with_values({"thigh_lenght": 0.3})
    with pytest.raises(InvalidDesign, match=r"ankle_motor_a.velocity: 0.0 is out of range; valid range \[0.1, 500\]"):
        design.with_values({"ankle_motor_a.velocity": 0.0})


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(InvalidDesign, match="cannot read"):
        load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry\nthigh_length = ")
    with pytest.raises(InvalidDesign, match="not valid TOML"):
        load(bad)
