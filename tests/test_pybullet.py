"""The leg in PyBullet (DIRECT mode): the design's mass, and the mimic knee held by gear constraints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from decart_kin import cli
from decart_kin.design import default_design
from decart_kin.errors import InvalidInput

p = pytest.importorskip("pybullet", reason="pybullet is a test dependency (pip install pybullet)")

from decart_kin.models import pinocchio_sole_pose, serial_pinocchio_model  # noqa: E402
from decart_kin.sim import load_pybullet  # noqa: E402

MODIFIED = {"thigh_length": 0.33, "knee_link_length": 0.1, "foot_mass": 0.8, "hip_link_mass": 3.0}


def _design_mass(design) -> float:
    m = design.masses
    return sum(getattr(m, f) for f in m.__dataclass_fields__)


@pytest.fixture()
def client():
    c = p.connect(p.DIRECT)
    yield c
    p.disconnect(c)


def _axis_distance(leg, point: str) -> float:
    """Distance [m] of a frame from the leg axis: the line through the hip-pitch axis along the hip link's -z."""
    o = np.array(leg.frame_position("hip_link"))
    R = np.array(leg.frame_rotation("hip_link")).reshape(3, 3)
    a = -R[:, 2]
    x = np.array(leg.frame_position(point)) - o
    return float(np.linalg.norm(x - (x @ a) * a))


def _position_step(leg, names, target: dict[str, float], effort: dict[str, float]) -> None:
    """Position-control the joints ``names`` (to ``target``, 0 where it has none) for one simulation step."""
    for name in names:
        p.setJointMotorControl2(
            leg.body,
            leg.joints[name],
            p.POSITION_CONTROL,
            targetPosition=target.get(name, 0.0),
            force=effort[name],
            physicsClientId=leg.client,
        )
    p.stepSimulation(physicsClientId=leg.client)


def _drive_leg_length(leg, effort: dict[str, float], seconds: float = 2.0, lo: float = -1.4):
    """Position-control the actuated joints: leg_length on a cosine ramp, the foot kept parallel to the hip link."""
    p.setGravity(0, 0, -9.81, physicsClientId=leg.client)
    dt = p.getPhysicsEngineParameters(physicsClientId=leg.client)["fixedTimeStep"]
    n = round(seconds / dt)
    worst_ankle = worst_sole = 0.0
    for k in range(n):
        s = k / n
        target = {"leg_length": lo * 0.5 * (1 - math.cos(math.pi * s))}
        q = leg.positions()
        target["ankle_pitch"] = q["leg_length"]  # the shin turns by -leg_length: this keeps the foot's attitude
        _position_step(
            leg, ("hip_yaw", "hip_roll", "leg_pitch", "ankle_roll", "leg_length", "ankle_pitch"), target, effort
        )
        worst_ankle = max(worst_ankle, _axis_distance(leg, "ankle"))
        worst_sole = max(worst_sole, _axis_distance(leg, "sole"))
    return worst_ankle, worst_sole, leg.positions()


def _efforts(design) -> dict[str, float]:
    from decart_kin.conventions import JOINT_MOTOR

    return {j: design.motors[m].effort for j, m in JOINT_MOTOR.items()}


@pytest.mark.parametrize("changes", [{}, MODIFIED], ids=["default", "modified"])
def test_pybullet_sees_the_design_mass(client, changes):
    """The frame links carry explicit zero inertials; PyBullet would give each 1 kg without (9.78 kg, not 6.78)."""
    d = default_design().with_values(changes) if changes else default_design()
    leg = load_pybullet(d, client=client)
    assert leg.total_mass() == pytest.approx(_design_mass(d), abs=1e-9)
    assert set(leg.mimic) == {"knee_upper", "knee_lower", "four_bar"} and len(leg.gears) == 3


def test_pybullet_sees_the_decart_s_mass(client):
    d = default_design()
    leg = load_pybullet(d, serial=True, client=client)
    assert leg.total_mass() == pytest.approx(_design_mass(d), abs=1e-9) and not leg.gears


def test_leg_length_alone_keeps_the_sole_on_the_leg_axis(client):
    d = default_design()
    leg = load_pybullet(d, client=client)
    ankle, sole, q = _drive_leg_length(leg, _efforts(d))
    assert q["leg_length"] < -1.35  # the range was swept
    assert ankle < 1e-3 and sole < 1e-3
    # the knee joints follow their leader as the mimic multipliers say
    assert abs(q["knee_upper"] + q["leg_length"]) < 1e-3 and abs(q["four_bar"] - q["leg_length"]) < 1e-3
    # and the sole is where Pinocchio (mimic joints resolved) puts it
    qa = [q[j] for j in ("hip_yaw", "hip_roll", "leg_pitch", "leg_length", "ankle_roll", "ankle_pitch")]
    np.testing.assert_allclose(leg.frame_position("sole"), pinocchio_sole_pose(d, qa)[0], atol=1e-3)


def test_without_gears_the_knee_collapses(client):
    """The check above can fail: with the gear constraints removed PyBullet leaves the knee joints free."""
    d = default_design()
    leg = load_pybullet(d, client=client)
    for c in leg.gears:
        p.removeConstraint(c, physicsClientId=client)
    ankle, _, _ = _drive_leg_length(leg, _efforts(d), seconds=1.0)
    assert ankle > 1e-2


def test_exported_modified_design_in_pybullet(client, tmp_path):
    out = tmp_path / "leg.urdf"
    argv = ["export", *(a for k, v in MODIFIED.items() for a in ("--set", f"{k}={v}")), "-o", str(out)]
    assert cli.main(argv) == 0
    d = default_design().with_values(MODIFIED)
    leg = load_pybullet(out, client=client)
    assert leg.total_mass() == pytest.approx(_design_mass(d), abs=1e-9)
    ankle, sole, q = _drive_leg_length(leg, _efforts(d))
    assert ankle < 1e-3 and sole < 1e-3 and q["leg_length"] < -1.35


def test_decart_s_knee_drive_matches_pinocchio(client):
    import pinocchio as pin

    d = default_design()
    leg = load_pybullet(d, serial=True, client=client)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    eff = _efforts(d)
    eff["knee"] = eff.pop("leg_length")
    for k in range(1500):
        target = {"knee": 1.2 * k / 1500}
        _position_step(leg, ("hip_yaw", "hip_roll", "leg_pitch", "knee", "ankle_roll", "ankle_pitch"), target, eff)
    q = leg.positions()
    assert q["knee"] > 1.0
    model = serial_pinocchio_model(d)
    data = model.createData()
    qa = np.array([q[j] for j in ("hip_yaw", "hip_roll", "leg_pitch", "knee", "ankle_roll", "ankle_pitch")])
    pin.framesForwardKinematics(model, data, qa)
    np.testing.assert_allclose(leg.frame_position("sole"), data.oMf[model.getFrameId("sole")].translation, atol=1e-6)


def test_bad_parameters_are_clear_errors(client, tmp_path):
    with pytest.raises(InvalidInput, match="gear_erp"):
        load_pybullet(default_design(), client=client, gear_erp=0.0)
    with pytest.raises(InvalidInput, match="time_step"):
        load_pybullet(default_design(), client=client, time_step=5.0)
    bad = tmp_path / "x.urdf"
    bad.write_text(
        "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>"
        "<child link='b'/></joint></robot>"
    )
    with pytest.raises(Exception, match="x.urdf|b"):
        load_pybullet(bad, client=client)


def test_every_loader_sees_the_design_mass(tmp_path):
    import mujoco
    import pinocchio as pin
    import yourdfpy

    from decart_kin.models import design_urdf_bytes

    d = default_design()
    data = design_urdf_bytes(d)
    path = tmp_path / "leg.urdf"
    path.write_bytes(data)
    want = _design_mass(d)
    assert pin.computeTotalMass(pin.buildModelFromXML(data.decode(), mimic=True)) == pytest.approx(want)
    assert mujoco.MjModel.from_xml_string(data.decode()).body_mass.sum() == pytest.approx(want)
    robot = yourdfpy.URDF.load(str(path), load_meshes=False).robot
    assert sum(link.inertial.mass for link in robot.links if link.inertial is not None) == pytest.approx(want)
    assert all(link.inertial is not None for link in robot.links)  # no loader has to guess a frame link's mass
