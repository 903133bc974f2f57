"""DecARt-S, the serial twin: the URDF -> URDF conversion keeps masses, inertia, motors and the stretched sole."""

from __future__ import annotations

import io
import math
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from hypothesis import given, settings
from hypothesis import strategies as st

from decart_kin import cli
from decart_kin import conventions as C
from decart_kin.conventions import KNEE_JOINT, SERIAL_ACTUATED_JOINTS
from decart_kin.design import default_design
from decart_kin.errors import InvalidInput, NotADecartLeg
from decart_kin.models import design_urdf_bytes, serial_pinocchio_model, serial_urdf_bytes, serial_urdf_path
from decart_kin.urdf import convert_serial_bytes, design_from_urdf, merge_inertials, parse_urdf, to_serial, urdf_bytes

ROOT = Path(__file__).resolve().parents[1]
DECART = ROOT / "urdf" / "decart.urdf"
DECART_S = ROOT / "urdf" / "decart_s.urdf"


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> tuple[Path, Path]:
    """(DecARt URDF, DecARt-S URDF made from it by the CLI) of the committed file."""
    out = tmp_path_factory.mktemp("serial") / "decart_s.urdf"
    assert cli.main(["convert-serial", str(DECART), "-o", str(out)]) == 0
    return DECART, out


@pytest.fixture(scope="module")
def models(files):
    par = pin.buildModelFromUrdf(str(files[0]), mimic=True)
    ser = pin.buildModelFromUrdf(str(files[1]))
    return par, ser


def _spatial_inertia_at_zero(model) -> np.ndarray:
    """The whole leg's 6x6 spatial inertia in the base frame (about the hip point) at q = 0."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    total = pin.Inertia.Zero()
    for i in range(1, model.njoints):
        total = total + data.oMi[i].act(model.inertias[i])
    return total.matrix()


def _frame(model, name: str, q=None) -> np.ndarray:
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model) if q is None else q)
    return np.array(data.oMf[model.getFrameId(name)].translation)


# -- the committed file --------------------------------------------------------


def test_committed_serial_urdf_is_up_to_date(files):
    hint = "run: decart convert-serial urdf/decart.urdf -o urdf/decart_s.urdf"
    assert files[1].read_bytes() == DECART_S.read_bytes(), hint


def test_conversion_is_deterministic_and_matches_the_cached_bytes():
    data = design_urdf_bytes(default_design())
    first, design = convert_serial_bytes(data)
    assert convert_serial_bytes(data)[0] == first
    assert design == default_design()
    assert serial_urdf_bytes(default_design()) == first
    assert serial_urdf_path(default_design()).read_bytes() == first


def test_serial_output_records_the_design(files):
    assert design_from_urdf(files[1].read_bytes()) == design_from_urdf(files[0].read_bytes())


# -- structure -----------------------------------------------------------------


def test_no_mimic_knee_joint_and_names(files):
    text = files[1].read_text()
    assert "<mimic" not in text
    urdf = parse_urdf(files[1])
    jm = urdf.joint_map
    assert all(j.mimic is None for j in urdf.robot.joints)
    actuated = [j.name for j in urdf.robot.joints if j.type != "fixed"]
    assert actuated == list(SERIAL_ACTUATED_JOINTS)
    assert jm[KNEE_JOINT].type == "revolute"
    assert (jm[KNEE_JOINT].parent, jm[KNEE_JOINT].child) == ("thigh", "shin")
    for gone in ("leg_length", "knee_upper", "knee_lower", "four_bar"):
        assert gone not in jm
    assert "parallel_bar" not in urdf.link_map and "hip_link" not in urdf.link_map
    visuals = [v.name for link in urdf.robot.links for v in link.visuals]
    assert not any(n.startswith("knee_gear") or n.startswith("parallel_bar") for n in visuals)
    assert "knee_plate" in visuals and "thigh_body" in visuals and "shin_body" in visuals
    for frame in (C.HIP_PITCH_FRAME, C.ANKLE_FRAME, C.SOLE_FRAME):
        assert frame in urdf.link_map


def test_dof_counts(models):
    par, ser = models
    assert (par.nq, par.nv) == (6, 6)  # mimic joints follow leg_length
    assert (ser.nq, ser.nv) == (6, 6)
    assert list(ser.names[1:]) == list(SERIAL_ACTUATED_JOINTS)
    assert pin.buildModelFromUrdf(str(DECART)).nq == 9  # mimic not resolved: 6 + 3 joints
    assert serial_pinocchio_model(default_design()).nq == 6


def test_same_motor_limits(models):
    par, ser = models

    def limits(model, joint):
        i = model.joints[model.getJointId(joint)].idx_v
        return model.effortLimit[i], model.velocityLimit[i]

    for joint in SERIAL_ACTUATED_JOINTS:
        source = "leg_length" if joint == KNEE_JOINT else joint
        assert limits(ser, joint) == limits(par, source), joint
    design = default_design()
    motor = design.motors["leg_length_motor"]
    assert limits(ser, KNEE_JOINT) == (motor.effort, motor.velocity)


# -- mass and inertia ----------------------------------------------------------


def test_total_mass_unchanged(models, files):
    par, ser = models
    assert abs(pin.computeTotalMass(ser) - pin.computeTotalMass(par)) < 1e-12
    design = default_design()
    expected = sum(getattr(design.masses, f) for f in design.masses.__dataclass_fields__)
    assert abs(pin.computeTotalMass(ser) - expected) < 1e-12
    urdf_masses = [
        sum(link.inertial.mass for link in parse_urdf(f).robot.links if link.inertial is not None) for f in files
    ]
    assert abs(urdf_masses[0] - urdf_masses[1]) < 1e-12


def test_whole_leg_inertia_about_the_hip_unchanged_stretched(models):
    par, ser = models
    Y_par, Y_ser = _spatial_inertia_at_zero(par), _spatial_inertia_at_zero(ser)
    assert np.max(np.abs(Y_par - Y_ser)) < 1e-9
    assert np.max(np.abs(Y_par[3:, 3:])) > 0.1  # not trivially zero: about 0.58 kg·m² about x and y
    # The joint-space inertia of the hip joints (the whole leg swung about the hip) agrees too.
    M_par = pin.crba(par, par.createData(), pin.neutral(par))
    M_ser = pin.crba(ser, ser.createData(), pin.neutral(ser))
    assert np.max(np.abs(M_par[:3, :3] - M_ser[:3, :3])) < 1e-9
    # ... while the knee differs from the leg-length joint (it swings the shin only).
    assert abs(M_par[3, 3] - M_ser[3, 3]) > 1e-3


def test_merged_links_compose_with_the_parallel_axis_theorem():
    urdf = parse_urdf(DECART)
    serial = to_serial(urdf)
    design = default_design()
    m = design.masses
    thigh, shin = serial.link_map["thigh"].inertial, serial.link_map["shin"].inertial
    assert thigh.mass == pytest.approx(m.hip_link_mass + m.thigh_mass, abs=1e-12)
    assert shin.mass == pytest.approx(m.knee_link_mass + m.shin_mass + m.parallel_bar_mass, abs=1e-12)
    # Centre of mass of the hip/thigh in the hip_link frame, by hand.
    l1, l2, d = design.l1, design.l2, design.geometry.parallel_bar_offset
    com = (m.hip_link_mass * np.array([-d / 2, 0, -l1 / 2]) + m.thigh_mass * np.array([0, 0, -l1 - l2 / 2])) / (
        m.hip_link_mass + m.thigh_mass
    )
    np.testing.assert_allclose(thigh.origin[:3, 3], com, atol=1e-15)
    # The input is not modified.
    assert "four_bar" in urdf.joint_map and urdf.link_map["thigh"].inertial.mass == m.thigh_mass


_angles = st.floats(-math.pi, math.pi, allow_nan=False)
_coords = st.floats(-0.5, 0.5, allow_nan=False)
_part = st.tuples(
    st.floats(0.01, 5.0),
    st.tuples(_coords, _coords, _coords),
    st.tuples(_angles, _angles, _angles),
    st.tuples(st.floats(1e-4, 0.1), st.floats(1e-4, 0.1), st.floats(1e-4, 0.1)),
    st.tuples(_coords, _coords, _coords),
    st.tuples(_angles, _angles, _angles),
)


@settings(max_examples=40, deadline=None)
@given(st.lists(_part, min_size=1, max_size=4))
def test_merge_inertials_matches_pinocchio_spatial_sum(parts):
    import trimesh.transformations as tra

    items, expected = [], pin.Inertia.Zero()
    for mass, link_xyz, link_rpy, diag, com_xyz, com_rpy in parts:
        T_link = tra.euler_matrix(*link_rpy)
        T_link[:3, 3] = link_xyz
        T_com = tra.euler_matrix(*com_rpy)
        T_com[:3, 3] = com_xyz
        inertial = yourdfpy.Inertial(origin=T_com, mass=mass, inertia=np.diag(diag))
        items.append((T_link, inertial))
        R = T_com[:3, :3]
        in_link = pin.Inertia(mass, np.array(com_xyz), R @ np.diag(diag) @ R.T)
        expected = expected + pin.SE3(T_link[:3, :3], T_link[:3, 3]).act(in_link)
    merged = merge_inertials(items)
    got = pin.Inertia(merged.mass, merged.origin[:3, 3], merged.inertia)
    np.testing.assert_allclose(got.matrix(), expected.matrix(), atol=1e-10)
    assert merge_inertials([(np.eye(4), None)]) is None


# -- kinematics ----------------------------------------------------------------


def test_same_sole_ankle_and_hip_frames_stretched(models):
    par, ser = models
    for frame in (C.SOLE_FRAME, C.ANKLE_FRAME, C.HIP_PITCH_FRAME):
        np.testing.assert_allclose(_frame(ser, frame), _frame(par, frame), atol=1e-12)
    design = default_design()
    np.testing.assert_allclose(_frame(ser, C.SOLE_FRAME), [0, 0, -(design.leg_length(0.0) + design.l4)], atol=1e-12)


def test_knee_range_reaches_the_same_leg_lengths(models, files):
    par, ser = models
    jm_par, jm_ser = parse_urdf(files[0]).joint_map, parse_urdf(files[1]).joint_map
    lo, hi = jm_ser[KNEE_JOINT].limit.lower, jm_ser[KNEE_JOINT].limit.upper
    assert lo == 0.0 and 2.0 < hi < math.pi  # stretched at 0; about 2.55 rad, not 2 x 1.45 rad

    def reach(model, joint, angle):
        q = pin.neutral(model)
        q[model.joints[model.getJointId(joint)].idx_q] = angle
        return float(np.linalg.norm(_frame(model, C.ANKLE_FRAME, q) - _frame(model, C.HIP_PITCH_FRAME, q)))

    leg = jm_par["leg_length"].limit
    assert reach(ser, KNEE_JOINT, lo) == pytest.approx(reach(par, "leg_length", leg.upper), abs=1e-12)
    assert reach(ser, KNEE_JOINT, hi) == pytest.approx(reach(par, "leg_length", leg.lower), abs=1e-12)
    design = default_design()
    assert reach(ser, KNEE_JOINT, hi) == pytest.approx(design.ankle_reach_m[0], abs=1e-12)


def test_knee_bends_forward_like_decart(models):
    """At mid-range both knees lie ahead (+x) of the hip-ankle line."""
    par, ser = models

    def knee_ahead(model, joint, angle, knee_frame):
        q = pin.neutral(model)
        q[model.joints[model.getJointId(joint)].idx_q] = angle
        data = model.createData()
        pin.framesForwardKinematics(model, data, q)
        hip = _frame(model, C.HIP_PITCH_FRAME, q)
        ankle = _frame(model, C.ANKLE_FRAME, q)
        knee = np.array(data.oMi[model.getJointId(knee_frame)].translation)
        line = (ankle - hip) / np.linalg.norm(ankle - hip)
        off = (knee - hip) - line * float((knee - hip) @ line)
        return off[0]

    assert knee_ahead(ser, KNEE_JOINT, 1.0, KNEE_JOINT) > 0.01
    par_full = pin.buildModelFromUrdf(str(DECART))  # mimic not resolved: set the knee joints by hand
    q = pin.neutral(par_full)
    for name, k in (("leg_length", 1.0), ("knee_upper", -1.0), ("knee_lower", -1.0), ("four_bar", 1.0)):
        q[par_full.joints[par_full.getJointId(name)].idx_q] = -0.5 * k
    data = par_full.createData()
    pin.framesForwardKinematics(par_full, data, q)
    knee = np.array(data.oMi[par_full.getJointId("knee_upper")].translation)
    assert knee[0] > 0.01  # the ankle stays on the leg axis (x = 0), the knee is ahead of it


# -- other readers -------------------------------------------------------------


def test_loads_in_yourdfpy_with_scene_graph(files):
    for f in files:
        urdf = yourdfpy.URDF.load(str(f), build_scene_graph=True, load_meshes=False)
        expected = C.ACTUATED_JOINTS if f == files[0] else SERIAL_ACTUATED_JOINTS  # yourdfpy drives mimic joints
        assert list(urdf.actuated_joint_names) == list(expected)
        urdf.update_cfg(np.zeros(len(urdf.actuated_joint_names)))
        np.testing.assert_allclose(urdf.get_transform("sole")[:3, 3], [0, 0, -0.77], atol=1e-12)


def test_mujoco_reads_both(files):
    """MuJoCo turns each <mimic> into a joint equality constraint (polycoef [offset, multiplier, 0, 0, 0])."""
    par = mujoco.MjModel.from_xml_path(str(files[0]))
    ser = mujoco.MjModel.from_xml_path(str(files[1]))
    assert (par.nq, par.neq) == (9, 3)
    assert all(t == mujoco.mjtEq.mjEQ_JOINT for t in par.eq_type)
    coefs = sorted(tuple(par.eq_data[i][:2]) for i in range(par.neq))
    assert coefs == [(0.0, -1.0), (0.0, -1.0), (0.0, 1.0)]
    assert (ser.nq, ser.neq) == (6, 0)
    assert abs(float(ser.body_mass.sum()) - float(par.body_mass.sum())) < 1e-12
    knee = mujoco.mj_name2id(ser, mujoco.mjtObj.mjOBJ_JOINT, KNEE_JOINT)
    assert ser.jnt_range[knee][0] == 0.0 and ser.jnt_range[knee][1] > 2.0
    # Stretched pose: the foot body (the sole frame is fused into it) sits at the same place.
    for model in (par, ser):
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        foot = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "foot")
        np.testing.assert_allclose(data.xpos[foot], [0, 0, -0.72], atol=1e-12)


# -- edited URDFs and errors ---------------------------------------------------


def test_edited_urdf_converts_and_records_no_stale_design():
    urdf = parse_urdf(DECART)
    urdf.link_map["shin"].inertial.mass = 0.9
    edited = urdf_bytes(urdf, design_from_urdf(DECART.read_bytes()))  # keeps the old (now stale) comment
    out, design = convert_serial_bytes(edited)
    assert design is None and b"decart-design" not in out
    ser = pin.buildModelFromXML(out.decode())
    par = pin.buildModelFromXML(edited.decode(), mimic=True)
    assert pin.computeTotalMass(ser) == pytest.approx(pin.computeTotalMass(par), abs=1e-12)
    assert pin.computeTotalMass(ser) == pytest.approx(6.78 + 0.45, abs=1e-12)


def test_urdf_without_four_bar_still_converts():
    urdf = parse_urdf(DECART)
    urdf.robot.joints = [j for j in urdf.robot.joints if j.name != "four_bar"]
    urdf.robot.links = [link for link in urdf.robot.links if link.name != "parallel_bar"]
    serial = to_serial(yourdfpy.URDF(robot=urdf.robot, build_scene_graph=False, load_meshes=False))
    assert KNEE_JOINT in serial.joint_map


def test_not_a_decart_leg_names_what_is_missing(tmp_path, capsys):
    two_link = (
        b'<robot name="arm"><link name="base"/><link name="a"/>'
        b'<joint name="j" type="revolute"><parent link="base"/><child link="a"/>'
        b'<limit effort="1" velocity="1" lower="-1" upper="1"/></joint></robot>'
    )
    with pytest.raises(NotADecartLeg) as exc:
        to_serial(parse_urdf(two_link))
    msg = str(exc.value)
    for name in ("leg_length", "knee_upper", "knee_lower", "hip_link", "shin"):
        assert name in msg
    path = tmp_path / "arm.urdf"
    path.write_bytes(two_link)
    assert cli.main(["convert-serial", str(path), "-o", str(tmp_path / "out.urdf")]) == 2
    assert "knee_lower" in capsys.readouterr().err
    assert not (tmp_path / "out.urdf").exists()


def test_missing_knee_mimic_is_reported():
    urdf = parse_urdf(DECART)
    urdf.joint_map["knee_lower"].mimic = None
    with pytest.raises(NotADecartLeg, match="knee_lower.*mimic"):
        to_serial(urdf)


def test_malformed_file(tmp_path, capsys):
    bad = tmp_path / "bad.urdf"
    bad.write_bytes(b"<robot name='x'><link name='a'></robot>")
    with pytest.raises(InvalidInput, match="not well-formed"):
        parse_urdf(bad)
    assert cli.main(["convert-serial", str(bad), "-o", str(tmp_path / "o.urdf")]) == 2
    assert "bad.urdf" in capsys.readouterr().err
    with pytest.raises(InvalidInput, match="expected <robot>"):
        parse_urdf(b"<html/>")


@pytest.mark.parametrize(
    "doc",
    [
        b'<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY xxe SYSTEM "file://{secret}">]>'
        b'<robot name="r"><link name="a">&xxe;</link></robot>',
        b'<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY xxe SYSTEM "file://{secret}">]><robot name="&xxe;"/>',
        b'<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]>'
        b'<robot name="&b;"/>',
        b'<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY % p SYSTEM "http://127.0.0.1:9/x.dtd"> %p;]><robot name="r"/>',
    ],
)
def test_entities_are_not_resolved(doc, tmp_path, capsys):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOPSECRET")
    path = tmp_path / "evil.urdf"
    path.write_bytes(doc.replace(b"{secret}", str(secret).encode()))
    with pytest.raises(InvalidInput) as exc:
        parse_urdf(path)
    assert "TOPSECRET" not in str(exc.value)
    out = tmp_path / "out.urdf"
    assert cli.main(["convert-serial", str(path), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert "TOPSECRET" not in captured.err + captured.out and not out.exists()


def test_meshes_are_not_loaded(tmp_path):
    """A mesh path pointing outside the file's folder is kept as text, never opened."""
    urdf = parse_urdf(DECART)
    urdf.link_map["foot"].visuals[0].geometry = yourdfpy.Geometry(mesh=yourdfpy.Mesh(filename="/etc/passwd"))
    text = urdf_bytes(urdf)
    serial = to_serial(parse_urdf(io.BytesIO(text).read()))
    assert serial.link_map["foot"].visuals[0].geometry.mesh.filename == "/etc/passwd"
    assert serial.scene is None
