"""The MJCF export: structure, masses, the design it records, assembly against the rod solver, Pinocchio, CLI."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from decart_kin import cli
from decart_kin.conventions import MOTORS
from decart_kin.design import default_design
from decart_kin.mjcf import LOOPS, build_spec, compile_model, design_from_mjcf, mjcf_bytes, motor_joints
from decart_kin.mjcf._linkage import PIVOT_MASS_KG, ROD_BODIES, ROD_MASS_KG
from decart_kin.mjcf.sim import assembled_qpos, loop_residuals
from decart_kin.models import serial_urdf_bytes
from decart_kin.urdf import build_robot, parse_urdf

ROOT = Path(__file__).resolve().parents[1]


def _random_q(rng, n):
    lo = np.array([-0.7, -0.5, -1.6, -1.45, -0.6, -1.6])
    hi = np.array([0.7, 0.5, 1.6, 0.0, 0.6, 0.6])
    return rng.uniform(lo, hi, size=(n, 6))


@pytest.fixture(scope="module")
def model():
    return compile_model(default_design())


def test_links_carry_the_urdf_masses_and_inertias(model):
    robot = build_robot(default_design())
    for link in robot.links:
        body = model.body(link.name)
        if link.inertial is None or link.inertial.mass == 0.0:  # the frame links
            assert body.mass[0] == 0.0, link.name
            continue
        assert body.mass[0] == pytest.approx(link.inertial.mass, rel=1e-6), link.name
        np.testing.assert_allclose(body.ipos, link.inertial.origin[:3, 3], atol=1e-7, err_msg=link.name)
        # the principal moments MuJoCo stores are the eigenvalues of the URDF's inertia
        np.testing.assert_allclose(
            np.sort(body.inertia), np.sort(np.linalg.eigvalsh(link.inertial.inertia)), rtol=1e-5, err_msg=link.name
        )
    # the rest is the rod linkage: 10 rods, and per channel a crank, an idler and a lever
    design_mass = sum(link.inertial.mass for link in robot.links if link.inertial is not None)
    assert design_mass == pytest.approx(sum(vars(default_design().masses).values()))
    assert model.body_mass.sum() == pytest.approx(design_mass + 10 * ROD_MASS_KG + 6 * PIVOT_MASS_KG, rel=1e-9)


def test_structure_loops_gear_and_motors(model):
    eq_names = [model.equality(i).name for i in range(model.neq)]
    assert set(LOOPS) <= set(eq_names) and len(LOOPS) == 11
    assert all(model.eq_type[model.equality(n).id] == mujoco.mjtEq.mjEQ_CONNECT for n in LOOPS)
    gear = model.equality("knee_gear")
    assert gear.type[0] == mujoco.mjtEq.mjEQ_JOINT
    np.testing.assert_allclose(gear.data[:5], [0.0, 1.0, 0.0, 0.0, 0.0])
    for rod in ROD_BODIES:
        assert model.body(rod).mass[0] > 0
    d = default_design()
    joints = motor_joints("decart")
    assert [model.actuator(i).name for i in range(model.nu)] == list(MOTORS)
    for motor in MOTORS:
        a = model.actuator(motor)
        assert model.joint(a.trnid[0]).name == joints[motor]
        np.testing.assert_allclose(a.forcerange, [-d.motors[motor].effort, d.motors[motor].effort])
        assert model.numeric(f"{motor}.velocity").data[0] == d.motors[motor].velocity
    # the ankle motors turn cranks on the hip link; the ankle joints themselves are passive
    assert model.body(model.jnt_bodyid[model.joint("ankle_motor_a").id]).parentid[0] == model.body("hip_link").id
    assert "ankle_roll" not in joints.values()


def test_records_its_design_and_reloads_byte_identically(tmp_path):
    d = default_design().with_values({"thigh_length": 0.3, "ankle_motor_a.effort": 40.0})
    data = mjcf_bytes(d)
    assert data.startswith(b"<mujoco") and b"<!-- decart-design" in data
    assert design_from_mjcf(data) == d
    out, again = tmp_path / "leg.xml", tmp_path / "again.xml"
    assert (
        cli.main(
            [
                "export",
                "--set",
                "thigh_length=0.3",
                "--set",
                "ankle_motor_a.effort=40",
                "--format",
                "mjcf",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    assert out.read_bytes() == data
    assert cli.main(["export", "--design", str(out), "--format", "mjcf", "-o", str(again)]) == 0
    assert again.read_bytes() == data
    assert compile_model(d).actuator("ankle_motor_a").forcerange[1] == 40.0


def test_assembled_poses_close_every_loop_to_rounding(model):
    """MuJoCo's FK of the model at the closed-form pose puts every loop's two sites together.

    The spec as built closes to 1e-15 m: its geometry is the rod solver's. The XML has
    6 significant digits (MuJoCo's writer), which leaves < 1e-6 m.
    """
    d = default_design()
    exact = build_spec(d).compile()
    rng = np.random.default_rng(3)
    for m, tol in ((exact, 1e-12), (model, 1e-6)):
        data = mujoco.MjData(m)
        worst = 0.0
        for q in _random_q(rng, 100):
            data.qpos[:] = assembled_qpos(m, d, q)
            mujoco.mj_forward(m, data)
            r = loop_residuals(m, data)
            worst = max(worst, r.worst_m, r.gear)
        assert worst < tol


def test_wrong_q_is_a_clear_error(model):
    from decart_kin.errors import InvalidInput

    with pytest.raises(InvalidInput, match="expected 6 angles"):
        assembled_qpos(model, default_design(), [0.0, 0.0])
    with pytest.raises(InvalidInput, match="unknown joints"):
        assembled_qpos(model, default_design(), {"knee": 0.1})


def test_serial_mjcf_is_the_decart_s_urdf_tree():
    d = default_design()
    m = compile_model(d, "serial")
    robot = parse_urdf(serial_urdf_bytes(d)).robot
    assert m.neq == 0 and m.nq == 6
    masses = {link.name: link.inertial.mass for link in robot.links if link.inertial is not None}
    for name, mass in masses.items():
        assert m.body(name).mass[0] == pytest.approx(mass, rel=1e-6)
    assert m.body_mass.sum() == pytest.approx(sum(masses.values()))
    assert m.joint(m.actuator("leg_length_motor").trnid[0]).name == "knee"
    assert isinstance(robot, yourdfpy.Robot)


def _pin_q(pmodel, mjmodel, qpos):
    q = pin.neutral(pmodel)
    for jid in range(1, pmodel.njoints):
        name, j = pmodel.names[jid], pmodel.joints[jid]
        names = [name.removeprefix("Composite_")]
        if name.startswith("Composite_"):
            names.append(names[0].removesuffix("_u1") + "_u2")
        for k, n in enumerate(names):
            q[j.idx_q + k] = qpos[mjmodel.jnt_qposadr[mjmodel.joint(n).id]]
    return q


def test_pinocchio_reads_the_mjcf_with_its_loop_constraints(tmp_path, model):
    """Pinocchio's MJCF parser: the same mass, the 11 connects as point constraints, closed at assembled poses."""
    path = tmp_path / "leg.xml"
    path.write_bytes(mjcf_bytes(default_design()))
    pmodel, points, frames = pin.buildModelAndConstraintsFromMJCF(str(path))
    assert pmodel.nq == model.nq and len(points) == len(LOOPS) and len(frames) == 0
    pdata = pmodel.createData()
    assert pin.computeTotalMass(pmodel) == pytest.approx(model.body_mass.sum(), rel=1e-9)
    rng = np.random.default_rng(5)
    d = default_design()
    worst = 0.0
    for qa in _random_q(rng, 20):
        qpos = assembled_qpos(model, d, qa)
        pin.forwardKinematics(pmodel, pdata, _pin_q(pmodel, model, qpos))
        for c in points:
            p1 = pdata.oMi[c.joint1_id] * c.joint1_placement
            p2 = pdata.oMi[c.joint2_id] * c.joint2_placement
            worst = max(worst, float(np.linalg.norm(p1.translation - p2.translation)))
    assert worst < 1e-6
    # an open loop is seen: move one rod off its assembled angle
    qpos = assembled_qpos(model, d, [0, 0, 0, -0.5, 0, 0])
    qpos[model.jnt_qposadr[model.joint("thigh_front_a_hinge").id]] += 0.05
    pin.forwardKinematics(pmodel, pdata, _pin_q(pmodel, model, qpos))
    gaps = [
        np.linalg.norm(
            (pdata.oMi[c.joint1_id] * c.joint1_placement).translation
            - (pdata.oMi[c.joint2_id] * c.joint2_placement).translation
        )
        for c in points
    ]
    assert max(gaps) > 1e-3


def test_cli_serial_and_bad_format(tmp_path):
    out = tmp_path / "leg_s.xml"
    assert cli.main(["export", "--format", "mjcf", "--serial", "-o", str(out)]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 6 and m.neq == 0
    r = subprocess.run(
        [sys.executable, "-m", "decart_kin.cli", "export", "--format", "sdf"], capture_output=True, text=True, cwd=ROOT
    )
    assert r.returncode == 2 and "invalid choice: 'sdf'" in r.stderr
