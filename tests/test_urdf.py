"""The generated URDF: committed file up to date, loads in Pinocchio and yourdfpy, mimic knee, frames."""

from __future__ import annotations

import numpy as np
import pytest
import yourdfpy

from decart_kin.conventions import ACTUATED_JOINTS, MIMIC_JOINTS
from decart_kin.errors import InvalidDesign
from decart_kin.urdf import build_robot, design_from_urdf, urdf_bytes
from tests.conftest import REPO


def test_committed_urdf_is_regenerated_byte_for_byte(design):
    committed = (REPO / "urdf" / "decart.urdf").read_bytes()
    assert urdf_bytes(build_robot(design), design) == committed, "run: decart urdf -o urdf/decart.urdf"


def test_cli_writes_the_same_bytes(tmp_path, design):
    from decart_kin.cli import main

    out = tmp_path / "x.urdf"
    assert main(["urdf", "-o", str(out)]) == 0
    assert out.read_bytes() == urdf_bytes(build_robot(design), design)


def test_yourdfpy_sees_mimic_knee_and_actuated_joints(urdf_path):
    u = yourdfpy.URDF.load(str(urdf_path), load_meshes=False)
    assert u.actuated_joint_names == list(ACTUATED_JOINTS)
    for name, (leader, k) in MIMIC_JOINTS.items():
        j = u.joint_map[name]
        assert j.mimic is not None and j.mimic.joint == leader and j.mimic.multiplier == k


def test_pinocchio_and_yourdfpy_agree_on_the_sole(design, urdf_path, pin_fk):
    u = yourdfpy.URDF.load(str(urdf_path), load_meshes=False)
    q = np.array([0.2, -0.1, 0.4, -0.9, 0.1, -0.5])
    u.update_cfg(q)
    T = u.get_transform("sole", "hip_mount")
    p, R = pin_fk(q)
    assert np.allclose(T[:3, 3], p, atol=1e-12) and np.allclose(T[:3, :3], R, atol=1e-12)


def test_knee_link_stays_parallel_and_shin_mirrors_thigh(pin_model):
    import pinocchio as pin

    data = pin_model.createData()
    q = np.array([0.0, 0.0, 0.0, -0.8, 0.0, 0.0])
    pin.framesForwardKinematics(pin_model, data, q)
    R = {n: data.oMf[pin_model.getFrameId(n)].rotation for n in ("hip_link", "thigh", "knee_link", "shin")}
    assert np.allclose(R["knee_link"], R["hip_link"], atol=1e-12)
    ang = lambda M: np.arctan2(M[0, 2], M[0, 0])  # noqa: E731 - pitch of a rotation about y
    assert np.isclose(ang(R["thigh"]), -0.8) and np.isclose(ang(R["shin"]), 0.8)
    # forward-facing knee: the knee is ahead of the leg axis
    assert data.oMf[pin_model.getFrameId("knee_link")].translation[0] > 0.2


def test_frames_and_limits(design, pin_model):
    for f in ("hip_pitch_axis", "ankle", "sole"):
        assert pin_model.existFrame(f)
    for i, j in enumerate(ACTUATED_JOINTS):
        assert pin_model.lowerPositionLimit[i] == design.joints[j].lower
        assert pin_model.upperPositionLimit[i] == design.joints[j].upper
    assert pin_model.effortLimit[2] == design.motors["leg_pitch_motor"].effort
    assert pin_model.velocityLimit[3] == design.motors["leg_length_motor"].velocity


def test_masses_match_the_design(design, pin_model):
    total = sum(pin_model.inertias[i].mass for i in range(pin_model.njoints))
    expected = sum(v for k, v in design.values().items() if k.endswith("_mass"))
    assert abs(total - expected) < 1e-12


def test_design_is_recoverable_from_the_urdf(design, urdf_path):
    assert design_from_urdf(urdf_path.read_bytes()) == design
    changed = design.with_values({"thigh_length": 0.31})
    assert design_from_urdf(urdf_bytes(build_robot(changed), changed)) == changed
    with pytest.raises(InvalidDesign, match="no 'decart-design' comment"):
        design_from_urdf(b"<robot name='x'/>")
