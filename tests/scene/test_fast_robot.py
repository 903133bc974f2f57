"""FAST tab, "Add a robot": an uploaded URDF becomes a column beside DecARt and DecARt-S; bad input names its field."""

from __future__ import annotations

import pytest

from app.scene.fast.robot import FieldRefused, column_name, parse_form
from decart_kin.design import default_design
from decart_kin.models import serial_urdf_bytes
from tests.test_fast_errors import two_link


def test_the_exported_decart_s_urdf_is_guessed_run_and_shown_as_a_column(tab, wait_for):
    from decart_kin.fast import FastParams, fast_for_urdf

    s, fast = tab.session, tab.panels.fast
    robot = fast.robot
    data = serial_urdf_bytes(default_design())
    assert robot.accept_file("decart_s.urdf", data)
    assert robot.hip.value == "leg_pitch" and robot.knee.value == "knee" and robot.foot.value == "foot"
    assert robot.leg.value.split(", ") == ["hip_yaw", "hip_roll", "leg_pitch", "knee", "ankle_roll", "ankle_pitch"]
    robot.params.value = "resolution_s=0.005"
    job = robot.add()
    assert job is not None, robot.message.content
    wait_for(lambda: robot.status == "done", timeout_s=120, what="the robot's FAST")
    s.flush()
    assert robot.name == "decart_s" and robot.status == "done"
    assert "| decart_s |" in fast.table.content.splitlines()[0]
    assert f"{robot.result.fast_s:.3f}" in fast.table.content
    assert "decart_s" in fast.chart_leg.options
    # the same FAST as the library on the same file and leg
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "decart_s.urdf"
        p.write_bytes(data)
        direct = fast_for_urdf(p, "foot", "leg_pitch", robot.leg.value.split(", "), "knee",
                               params=FastParams(resolution_s=0.005))
    assert direct.fast_s == robot.result.fast_s


def test_a_bad_file_is_refused_and_keeps_the_previous_form(tab):
    robot = tab.panels.fast.robot
    assert robot.accept_file("leg.urdf", two_link().encode())
    before = (robot.foot.value, robot.leg.value)
    assert not robot.accept_file("bad.urdf", b'<!DOCTYPE r [<!ENTITY a "b">]><robot name="r"/>')
    assert "Refused" in robot.message.content and "file:" in robot.message.content
    assert "DOCTYPE" in robot.message.content
    assert (robot.foot.value, robot.leg.value) == before
    assert not robot.accept_file("my robot.urdf", two_link().encode())
    assert "file name" in robot.message.content


@pytest.mark.parametrize("change, field, words", [
    ({"foot": "toe"}, "foot_frame", "'toe'"),
    ({"leg": "hip_pitch"}, "leg_joints", "at least two"),
    ({"leg": "hip_pitch, kne", "knee": "kne"}, "leg_joints", "'kne'"),
    ({"knee": "hip2"}, "knee_joint", "'hip2'"),
    ({"params": "foot_kp=-3"}, "params", "foot_kp"),
    ({"params": "springs"}, "params", "NAME=VALUE"),
    ({"hip": ""}, "hip_pitch_joint", ""),
])
def test_each_bad_field_is_named(change, field, words):
    form = {"foot": "foot", "hip": "hip_pitch", "leg": "hip_pitch, knee", "knee": "knee", "params": "", **change}
    with pytest.raises(FieldRefused) as e:
        parse_form("leg.urdf", two_link(), form["foot"], form["hip"], form["leg"], form["knee"], form["params"])
    assert e.value.field == field and words in str(e.value)


def test_column_names_never_clash_with_the_design_legs():
    assert column_name("DecARt.urdf") == "DecARt (file)" and column_name("g1.urdf") == "g1"
    assert column_name("a" * 64 + ".urdf") == "a" * 19 + "…"
