"""The leg guesses of the explorer's "Add a robot" form: the table's own arguments on every peer model."""

from __future__ import annotations

import pytest

from decart_kin.errors import InvalidModelFile
from decart_kin.fast.leg_guess import guess_leg
from decart_kin.fast.peers import peers_dir


def test_peer_guesses_are_the_tables_arguments(peer):
    p, s = peer
    g = guess_leg(p)
    assert (g.foot_frame, g.hip_pitch_joint, g.knee_joint) == (s.foot_frame, s.hip_pitch_joint, s.knee_joint)
    assert set(g.leg_joints) == set(s.leg_joints)


def test_cassie_guess_is_the_issues_cli():
    p = peers_dir() / "cassie" / "cassie_fixed.xml"
    if not p.is_file():
        pytest.skip("../shared/peers/cassie absent")
    g = guess_leg(p)
    assert g.foot_frame == "left-foot" and g.hip_pitch_joint == "left-hip-pitch" and g.knee_joint == "left-knee"
    assert g.leg_joints == ("left-hip-roll", "left-hip-yaw", "left-hip-pitch", "left-knee", "left-shin",
                            "left-tarsus", "left-foot")


def test_the_apps_decart_urdf(tmp_path):
    from decart_kin.design import default_design
    from decart_kin.models import design_urdf_bytes

    p = tmp_path / "decart.urdf"
    p.write_bytes(design_urdf_bytes(default_design()))
    g = guess_leg(p)
    assert g.hip_pitch_joint == "leg_pitch" and g.knee_joint == "leg_length"
    assert g.leg_joints == ("hip_yaw", "hip_roll", "leg_pitch", "leg_length", "ankle_roll", "ankle_pitch")


def test_an_unreadable_file_is_refused(tmp_path):
    p = tmp_path / "x.urdf"
    p.write_text('<!DOCTYPE r [<!ENTITY a "b">]><robot name="r"/>')
    with pytest.raises(InvalidModelFile, match="DOCTYPE"):
        guess_leg(p)
