"""Every model file FAST cannot take is refused with a message naming the problem (CLI exit status 2).

The hostile files are built in the test (a two-link URDF template, and edits of the Cassie MJCF read
from ../shared/peers into a temporary folder; nothing is copied into the repository).
"""

from __future__ import annotations

import pytest

from decart_kin.cli import main
from decart_kin.errors import InvalidInput, InvalidModelFile
from decart_kin.fast import leg_from_urdf
from decart_kin.fast.model_file import MAX_MODEL_BYTES
from decart_kin.fast.peers import peers_dir

CASSIE = peers_dir() / "cassie" / "cassie_fixed.xml"
LEG = "left-hip-roll,left-hip-yaw,left-hip-pitch,left-knee,left-shin,left-tarsus,left-foot"
needs_cassie = pytest.mark.skipif(not CASSIE.is_file(), reason="../shared/peers/cassie absent")

LINK = """<link name="{n}"><inertial><origin xyz="0 0 -0.2"/><mass value="{m}"/>
<inertia ixx="{i}" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"""
JOINT = """<joint name="{n}" type="{t}"><parent link="{p}"/><child link="{c}"/><origin xyz="0 0 {z}"/>
<axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="10"/></joint>"""


def two_link(mass: str = "2", inertia: str = "0.01", knee_type: str = "revolute", head: str = "") -> str:
    return (f'{head}<robot name="leg"><link name="base"/>' + LINK.format(n="thigh", m=mass, i=inertia)
            + LINK.format(n="shin", m="1", i="0.01") + '<link name="foot"/>'
            + JOINT.format(n="hip_pitch", t="revolute", p="base", c="thigh", z="0")
            + JOINT.format(n="knee", t=knee_type, p="thigh", c="shin", z="-0.4")
            + '<joint name="ankle" type="fixed"><parent link="shin"/><child link="foot"/>'
              '<origin xyz="0 0 -0.4"/></joint></robot>')


def _urdf(tmp_path, text: str, name: str = "leg.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _fast(path, joints="hip_pitch,knee", foot="foot", hip="hip_pitch", knee="knee", springs="rigid"):
    return leg_from_urdf(path, foot, hip, joints, knee, springs=springs)


def test_the_template_itself_is_accepted(tmp_path):
    leg = _fast(_urdf(tmp_path, two_link()))
    assert leg.model.nv == 2


@pytest.mark.parametrize("kwargs, match", [
    ({"mass": "-1"}, "link 'thigh' has mass -1 kg; a body's mass must be > 0 kg"),
    ({"mass": "0"}, "link 'thigh' has mass 0 kg"),
    ({"mass": "heavy"}, "link 'thigh' has mass 'heavy'"),
    ({"inertia": "nan"}, "link 'thigh' has inertia ixx='nan'; finite numbers"),
    ({"inertia": "inf"}, "link 'thigh' has inertia ixx='inf'"),
    ({"inertia": "-5"}, "not positive semi-definite"),
    ({"knee_type": "floating"}, "leg joint 'knee' has 6 DoF"),
])
def test_bad_urdf_bodies_and_joints(tmp_path, kwargs, match):
    with pytest.raises(InvalidModelFile, match=match):
        _fast(_urdf(tmp_path, two_link(**kwargs)))


@pytest.mark.parametrize("text, match", [
    ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa">]>' + two_link(), "DOCTYPE declaration"),
    ("<robot name='x'><link", "cannot parse URDF 'leg.urdf': unclosed token"),
    ("<html><body/></html>", "root element 'html'"),
    ("not xml at all", "root element None"),
    ('<mujoco model="m"><include file="/etc/passwd"/></mujoco>', "uses <include>"),
    ('<mujoco model="m"><worldbody><body name="a"><joint name="j"', "cannot parse MJCF"),
])
def test_unreadable_or_unsafe_files(tmp_path, text, match):
    p = _urdf(tmp_path, text, "m.xml" if "mujoco" in text else "leg.urdf")
    with pytest.raises(InvalidModelFile, match=match):
        _fast(p)


def test_oversized_file(tmp_path):
    p = tmp_path / "big.urdf"
    p.write_bytes(b"<robot>" + b" " * (MAX_MODEL_BYTES + 1))
    with pytest.raises(InvalidModelFile, match=f"at most {MAX_MODEL_BYTES}"):
        _fast(p)


def test_unknown_joint_and_frame_name_the_choices(tmp_path):
    p = _urdf(tmp_path, two_link())
    with pytest.raises(InvalidInput, match="'kne' not in the model; joints: hip_pitch, knee"):
        _fast(p, joints="hip_pitch,kne", knee="kne")
    with pytest.raises(InvalidInput, match="foot frame 'toe' is not in the model; frames: .*foot"):
        _fast(p, foot="toe")


def test_cli_exit_2_on_a_bad_model_file(tmp_path, capsys):
    p = _urdf(tmp_path, two_link(mass="-1"))
    rc = main(["fast", "--urdf", str(p), "--foot-frame", "foot", "--hip-pitch-joint", "hip_pitch",
               "--leg-joints", "hip_pitch,knee", "--knee-joint", "knee", "--json"])
    err = capsys.readouterr().err
    assert rc == 2 and "mass -1 kg" in err and "Traceback" not in err


def test_a_leg_joint_without_mass_is_refused(tmp_path):
    """Both links massless (no <inertial>): the mass matrix is singular."""
    text = two_link().replace(LINK.format(n="thigh", m="2", i="0.01"), '<link name="thigh"/>').replace(
        LINK.format(n="shin", m="1", i="0.01"), '<link name="shin"/>')
    with pytest.raises(InvalidModelFile, match="joint 'hip_pitch' moves no mass"):
        _fast(_urdf(tmp_path, text))


def _cassie_edit(tmp_path, old: str, new: str):
    text = CASSIE.read_text()
    assert old in text
    p = tmp_path / "cassie_edit.xml"
    p.write_text(text.replace(old, new, 1))
    return p


@needs_cassie
def test_ball_joint_in_the_leg_is_refused():
    with pytest.raises(InvalidModelFile, match="'left-achilles-rod' is a ball joint .3 DoF.; FAST needs 1-DoF"):
        leg_from_urdf(CASSIE, "left-foot", "left-hip-pitch", LEG + ",left-achilles-rod", "left-knee")


@needs_cassie
def test_loop_that_cannot_close(tmp_path):
    # the tarsus range moved so the achilles loop cannot close with the tarsus in its range
    p = _cassie_edit(tmp_path, 'ref="58" range="50 170"', 'ref="58" range="150 170"')
    with pytest.raises(InvalidInput, match="loops of cassie_edit cannot close"):
        from decart_kin.fast import FastParams
        from decart_kin.fast._geometry import geometry_for

        geometry_for(leg_from_urdf(p, "left-foot", "left-hip-pitch", LEG, "left-knee"), FastParams())


@needs_cassie
def test_missing_actuator_range(tmp_path):
    p = _cassie_edit(tmp_path, 'joint="left-hip-pitch" gear="16" ctrlrange="-12.2 12.2"',
                     'joint="left-hip-pitch" gear="16"')
    with pytest.raises(InvalidModelFile, match="actuator 'left-hip-pitch' of joint 'left-hip-pitch' has no ctrlrange"):
        leg_from_urdf(p, "left-foot", "left-hip-pitch", LEG, "left-knee")


@needs_cassie
def test_unactuated_hip_pitch(tmp_path):
    p = _cassie_edit(tmp_path, '<motor name="left-hip-pitch" joint="left-hip-pitch" gear="16" ctrlrange="-12.2 12.2" '
                     'user="1300"/>', "")
    with pytest.raises(InvalidModelFile, match="hip pitch joint 'left-hip-pitch' has no <actuator>; actuated joints"):
        leg_from_urdf(p, "left-foot", "left-hip-pitch", LEG, "left-knee")


@needs_cassie
def test_negative_mass_in_an_mjcf(tmp_path):
    p = _cassie_edit(tmp_path, 'mass="5.52"', 'mass="-5.52"')
    with pytest.raises(InvalidModelFile, match="body 'left-hip-pitch' has mass -5.52 kg"):
        leg_from_urdf(p, "left-foot", "left-hip-pitch", LEG, "left-knee")


@needs_cassie
def test_flat_rule_that_cannot_be_achieved_names_the_joint(tmp_path):
    """Cassie's foot range narrowed so the flat foot needs an angle outside it."""
    from decart_kin.fast import FastParams
    from decart_kin.fast._geometry import geometry_for

    p = _cassie_edit(tmp_path, '<joint name="left-foot" type="hinge" range="-140 -30"',
                     '<joint name="left-foot" type="hinge" range="-95 -85"')
    leg = leg_from_urdf(p, "left-foot", "left-hip-pitch", LEG, "left-knee")
    with pytest.raises(InvalidInput, match=r"start_foot=flat: turning the foot flat at the (start|end) pose needs "
                                           r"left-foot = -?\d\.\d{4} rad .* outside its range"):
        geometry_for(leg, FastParams(start_foot="flat"))
