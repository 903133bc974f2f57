"""The actuator catalogue: its figures match the peer model files they cite, and bad entries are refused."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import pytest

from decart_kin.actuators import MOTOR_LINKS, get_actuator, load_catalogue, loads_catalogue
from decart_kin.conventions import MOTORS
from decart_kin.errors import InvalidInput
from decart_kin.fast.peers import peers_dir

# catalogue name -> (peer file under shared/peers, joint) for URDF <limit effort velocity>
URDF_LIMITS = {
    "g1_hip_pitch": ("g1/g1_29dof_rev_1_0.urdf", "left_hip_pitch_joint"),
    "g1_knee": ("g1/g1_29dof_rev_1_0.urdf", "left_knee_joint"),
    "g1_ankle": ("g1/g1_29dof_rev_1_0.urdf", "left_ankle_pitch_joint"),
    "gr1t2_hip_pitch": ("gr1t2/gr1t2.urdf", "left_hip_pitch_joint"),
    "gr1t2_knee": ("gr1t2/gr1t2.urdf", "left_knee_pitch_joint"),
    "gr1t2_hip_roll": ("gr1t2/gr1t2.urdf", "left_hip_roll_joint"),
    "gr1t2_ankle": ("gr1t2/gr1t2.urdf", "left_ankle_pitch_joint"),
    "gr1t2_2025_02_hip_pitch": ("gr1t2/GR1T2_nohand_2025-02.urdf", "left_hip_pitch_joint"),
    "t1_hip_pitch": ("t1/T1_locomotion.urdf", "Left_Hip_Pitch"),
    "t1_knee": ("t1/T1_locomotion.urdf", "Left_Knee_Pitch"),
    "t1_hip_roll": ("t1/T1_locomotion.urdf", "Left_Hip_Roll"),
    "t1_ankle_pitch": ("t1/T1_locomotion.urdf", "Left_Ankle_Pitch"),
}
CASSIE = {"cassie_hip_pitch": "left-hip-pitch", "cassie_hip_roll": "left-hip-roll", "cassie_foot": "left-foot"}


@pytest.mark.parametrize("name", sorted(URDF_LIMITS))
def test_urdf_figures_match_the_peer_files(name):
    rel, joint = URDF_LIMITS[name]
    path = peers_dir() / rel
    if not path.is_file():
        pytest.skip(f"{path} not available")
    el = ET.parse(path).getroot().find(f"joint[@name='{joint}']/limit")
    a = get_actuator(name)
    assert a.torque_nm == pytest.approx(float(el.get("effort")), abs=1e-9)
    assert a.speed_radps == pytest.approx(float(el.get("velocity")), abs=1e-9)
    assert a.mass_kg is None and a.mass_source == "not public"  # URDF link masses include the motors


@pytest.mark.parametrize("name", sorted(CASSIE))
def test_cassie_figures_are_gear_times_ctrlrange_and_rpm_over_gear(name):
    path = peers_dir() / "cassie" / "cassie.xml"
    if not path.is_file():
        pytest.skip(f"{path} not available")
    m = ET.parse(path).getroot().find(f"actuator/motor[@name='{CASSIE[name]}']")
    gear = float(m.get("gear"))
    a = get_actuator(name)
    assert a.torque_nm == pytest.approx(gear * float(m.get("ctrlrange").split()[1]), abs=1e-9)
    assert a.speed_radps == pytest.approx(float(m.get("user")) * 2 * math.pi / 60 / gear, abs=1e-3)


def test_every_entry_names_its_sources_and_masses_are_known_or_marked():
    cat = load_catalogue()
    assert len(cat) >= 15
    for a in cat.values():
        assert a.torque_source and a.speed_source and a.mass_source
        assert (a.mass_kg is None) == (a.mass_source == "not public")
    assert {a.name for a in cat.values() if a.mass_kg is not None} >= {"tmotor_ak80_6", "mit_mini_cheetah"}


def test_every_motor_has_a_placement_on_a_link_above_the_knee():
    assert set(MOTOR_LINKS) == set(MOTORS)
    assert set(MOTOR_LINKS.values()) <= {"hip_yaw_link", "hip_roll_link", "hip_link"}


def test_unknown_name_lists_the_valid_names():
    with pytest.raises(InvalidInput, match="valid names: g1_hip_pitch"):
        get_actuator("no_such_motor")


@pytest.mark.parametrize(("text", "match"), [
    ("[actuators.x]\nlabel='x'\ntorque_nm=-1\ntorque_kind='peak'\ntorque_source='s'\nspeed_radps=1\n"
     "speed_kind='max'\nspeed_source='s'\nmass_source='not public'", r"torque_nm: -1 .*\[0.1, 5000\]"),
    ("[actuators.x]\nlabel='x'\ntorque_nm=1\ntorque_kind='guess'\ntorque_source='s'\nspeed_radps=1\n"
     "speed_kind='max'\nspeed_source='s'\nmass_source='not public'", "torque_kind: 'guess'; choices: peak"),
    ("[actuators.x]\nlabel='x'\ntorque_nm=1\ntorque_kind='peak'\nspeed_radps=1\n"
     "speed_kind='max'\nspeed_source='s'\nmass_source='not public'", "torque_source: a non-empty string"),
    ("[actuators.Bad-Name]\nlabel='x'", "name must be"),
    ("x = [", "not valid TOML"),
    ("schema = 1", "non-empty \\[actuators\\]"),
])
def test_bad_catalogue_entries_are_refused_with_the_reason(text, match):
    with pytest.raises(InvalidInput, match=match):
        loads_catalogue(text)


def test_oversized_catalogue_is_refused():
    with pytest.raises(InvalidInput, match="larger than"):
        loads_catalogue("#" * (300 * 1024))


# -- designs that name catalogue actuators ---------------------------------------------------------


def _with_motor(design, motor, table):
    from decart_kin.design import from_dict, to_dict

    data = to_dict(design)
    data["motors"][motor] = table
    return from_dict(data)


def test_a_design_naming_an_actuator_takes_its_figures_and_round_trips(design):
    from decart_kin.design import dumps, loads

    d = _with_motor(design, "leg_length_motor", {"actuator": "mit_mini_cheetah"})
    a = get_actuator("mit_mini_cheetah")
    m = d.motors["leg_length_motor"]
    assert (m.effort, m.velocity, m.mass, m.actuator) == (a.torque_nm, a.speed_radps, a.mass_kg, a.name)
    assert loads(dumps(d)) == d
    assert d.get("leg_length_motor.mass") == a.mass_kg
    # Designs without actuators keep their text: no mass/actuator lines under [motors.*].
    assert "actuator =" not in dumps(design) and "\nmass =" not in dumps(design)


def test_motor_mass_is_added_to_the_link_it_sits_on_in_both_legs(design):
    import pinocchio as pin

    from decart_kin.models import pinocchio_model, serial_urdf_bytes

    d = _with_motor(design, "leg_length_motor", {"actuator": "mit_mini_cheetah"})
    assert d.leg_mass_kg == pytest.approx(design.leg_mass_kg + 0.48, abs=1e-12)
    assert d.link_masses.hip_link_mass == pytest.approx(design.masses.hip_link_mass + 0.48, abs=1e-12)
    for dd in (design, d):  # the models' masses (independent of our bookkeeping) are the leg mass
        model = pinocchio_model(dd)
        assert sum(i.mass for i in model.inertias) == pytest.approx(dd.leg_mass_kg, abs=1e-9)
        serial = pin.buildModelFromXML(serial_urdf_bytes(dd).decode(), mimic=True)
        assert sum(i.mass for i in serial.inertias) == pytest.approx(dd.leg_mass_kg, abs=1e-9)
    model = pinocchio_model(d)
    hip = model.inertias[model.getJointId("leg_pitch")].mass  # hip_link hangs from leg_pitch
    assert hip == pytest.approx(design.masses.hip_link_mass + 0.48, abs=1e-9)


@pytest.mark.parametrize(("table", "match"), [
    ({"actuator": "mit_mini_cheetah", "effort": 10.0}, "differs from actuator 'mit_mini_cheetah''s 17.0"),
    ({"actuator": "g1_hip_pitch"}, "mass of actuator 'g1_hip_pitch' is not public; give leg_pitch_motor.mass"),
    ({"actuator": "nope"}, "not in the catalogue"),
    ({"effort": 100.0}, "needs effort"),
    ({"effort": 100.0, "velocity": 10.0, "mass": -1.0},
     r"leg_pitch_motor.mass: -1.0 is out of range; valid range \[0, 50\]"),
])
def test_bad_motor_tables_are_refused_naming_the_field(design, table, match):
    from decart_kin.errors import InvalidDesign

    with pytest.raises(InvalidDesign, match=match):
        _with_motor(design, "leg_pitch_motor", table)


def test_a_not_public_mass_given_explicitly_is_accepted(design):
    d = _with_motor(design, "leg_pitch_motor", {"actuator": "g1_hip_pitch", "mass": 0.0})
    assert d.motors["leg_pitch_motor"].effort == 88.0 and d.leg_mass_kg == design.leg_mass_kg
