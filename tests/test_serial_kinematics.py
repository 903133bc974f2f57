"""DecARt-S closed-form IK/FK against Pinocchio FK on the serial URDF (decart_kin.models.serial_urdf_bytes)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from decart_kin.conventions import SERIAL_ACTUATED_JOINTS
from decart_kin.design import default_design
from decart_kin.errors import InvalidInput, UnreachableTarget
from decart_kin.models import serial_urdf_bytes
from decart_kin.serial import (
    serial_fk,
    serial_geometry,
    serial_ik,
    serial_ik_reachable,
    serial_inverse_kinematics,
    serial_joint_dict,
)

DESIGN = default_design()
GEOM = serial_geometry(DESIGN)
LO, HI = GEOM.lower_limits, GEOM.upper_limits


@pytest.fixture(scope="module")
def spin():
    """Pinocchio FK of the serial URDF: q -> (sole position, sole rotation, ankle position)."""
    import pinocchio as pin

    model = pin.buildModelFromXML(serial_urdf_bytes(DESIGN).decode())
    assert [model.names[j] for j in range(1, model.njoints)] == list(SERIAL_ACTUATED_JOINTS)
    data = model.createData()
    sole, ankle = model.getFrameId("sole"), model.getFrameId("ankle")

    def fk(q):
        pin.framesForwardKinematics(model, data, np.asarray(q, float))
        return (np.array(data.oMf[sole].translation), np.array(data.oMf[sole].rotation),
                np.array(data.oMf[ankle].translation))

    return fk


def _margin(k: int) -> tuple[float, float]:
    return float(LO[k]) + 1e-6, float(HI[k]) - 1e-6


joint_vectors = st.tuples(*(st.floats(*_margin(k)) for k in range(6))).map(np.array)


def test_geometry_comes_from_the_serial_urdf_and_matches_the_design():
    d = DESIGN
    # the merged thigh (hip_link + thigh) ends at the knee; the merged shin (knee_link + shin) at the ankle
    assert np.allclose(GEOM.upper_m, [0, 0, -(d.l1 + d.l2)], atol=1e-12)
    assert np.allclose(GEOM.lower_m, [0, 0, -(d.l3 + d.l2)], atol=1e-12)
    assert np.allclose(GEOM.sole_m, [0, 0, -d.l4], atol=1e-12)
    assert GEOM.joints == SERIAL_ACTUATED_JOINTS
    assert LO[3] == 0.0 and HI[3] > 2.0  # the knee bends one way only
    assert GEOM.ankle_reach_m == pytest.approx(d.ankle_reach_m, abs=1e-9)  # the same reach as DecARt


def test_positive_knee_puts_the_knee_ahead_of_the_hip_ankle_line():
    fk = serial_fk(DESIGN, [0, 0, 0, 1.0, 0, 0])
    assert fk.ankle_m[0] < 0  # the shin's lower end moved backward: the knee is ahead of the line


@given(joint_vectors)
def test_fk_matches_pinocchio(q):
    import pinocchio as pin

    model = pin.buildModelFromXML(serial_urdf_bytes(DESIGN).decode())
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    M = data.oMf[model.getFrameId("sole")]
    fk = serial_fk(DESIGN, q)
    assert np.abs(fk.position_m - M.translation).max() < 1e-12
    assert np.abs(fk.rotation - M.rotation).max() < 1e-12


@given(joint_vectors)
def test_ik_reaches_pinocchio_targets_to_1e_9(spin, q):
    p, R, _ = spin(q)
    from decart_kin.rotations import rpy_from_rotation

    rpy = rpy_from_rotation(R)
    q_ik = serial_ik(DESIGN, p, rpy)
    assert q_ik.shape == (6,) and np.all(np.isfinite(q_ik))
    assert np.all(q_ik >= LO) and np.all(q_ik <= HI)
    p2, R2, _ = spin(q_ik)
    assert np.linalg.norm(p2 - p) < 1e-9
    assert np.abs(R2 - R).max() < 1e-9


#: At least this many of the 200 drawn sole targets must be reachable (101 are with seed 5).
MIN_REACHABLE_TASK_SAMPLES = 60


def test_ik_of_drawn_sole_targets_is_exact_or_says_why(spin):
    from decart_kin.rotations import rotation_rpy

    rng = np.random.default_rng(5)
    n = 200
    p = np.stack([rng.uniform(-0.35, 0.35, n), rng.uniform(-0.25, 0.25, n), -rng.uniform(0.25, 0.76, n)], -1)
    rpy = np.stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.4, 0.4, n), rng.uniform(-0.5, 0.5, n)], -1)
    checked = refused = 0
    for target, r in zip(p, rpy, strict=True):
        try:
            q = serial_ik(DESIGN, target, r)
        except UnreachableTarget as exc:
            assert "DecARt-S target" in str(exc) and "out of reach" in str(exc)
            _, ok = serial_ik_reachable(DESIGN, target, r)
            assert not ok
            refused += 1
            continue
        pos, R, _ = spin(q)
        assert np.linalg.norm(pos - target) < 1e-9
        assert np.abs(R - rotation_rpy(r)).max() < 1e-9
        checked += 1
    assert checked >= MIN_REACHABLE_TASK_SAMPLES, f"only {checked} of {n} targets were reachable"
    assert refused > 0


def test_serial_inverse_kinematics_mirrors_the_decart_call():
    from decart_kin.kinematics import IKResult

    far = np.array([[0.0, 0.0, -0.6], [0.0, 0.0, -3.0]])
    res = serial_inverse_kinematics(DESIGN, far, on_unreachable="mask")
    assert isinstance(res, IKResult) and res.form == "exact"
    assert res.reachable.tolist() == [True, False]
    assert np.all(np.isfinite(res.q)) and not res.q.flags.writeable
    assert np.array_equal(res.q[0], serial_ik(DESIGN, far[0]))
    with pytest.raises(UnreachableTarget, match="batch index \\(1,\\)"):
        serial_inverse_kinematics(DESIGN, far)
    with pytest.raises(InvalidInput, match="on_unreachable"):
        serial_inverse_kinematics(DESIGN, far, on_unreachable="ignore")  # type: ignore[arg-type]


def test_batch_is_the_same_as_one_by_one(spin):
    rng = np.random.default_rng(7)
    q = rng.uniform(LO + 1e-3, HI - 1e-3, size=(4, 5, 6))
    fk = serial_fk(DESIGN, q)
    q_ik = serial_ik(DESIGN, fk.position_m, fk.rpy_rad)
    assert q_ik.shape == (4, 5, 6)
    for i in range(4):
        for j in range(5):
            assert np.allclose(q_ik[i, j], serial_ik(DESIGN, fk.position_m[i, j], fk.rpy_rad[i, j]), atol=1e-12)
            assert np.linalg.norm(spin(q_ik[i, j])[0] - fk.position_m[i, j]) < 1e-9


def test_flat_foot_default_and_stretched_leg(spin):
    q = serial_ik(DESIGN, [0.0, 0.0, -0.77])  # stretched: knee exactly 0
    assert np.allclose(q, 0.0, atol=1e-7)
    q = serial_ik(DESIGN, [0.1, 0.0, -0.55])
    _, R, _ = spin(q)
    assert np.allclose(R, np.eye(3), atol=1e-9)
    assert q[3] > 0.5  # the serial leg bends its knee to shorten


def test_too_far_and_too_close_name_the_distance_and_the_range():
    with pytest.raises(UnreachableTarget, match=r"distance of 0\.8500 m, the serial leg reaches 0\.2099 to 0\.7200 m"):
        serial_ik(DESIGN, [0.0, 0.0, -0.90])
    with pytest.raises(UnreachableTarget, match=r"reaches 0\.2099 to 0\.7200 m"):
        serial_ik(DESIGN, [0.0, 0.0, -0.15])
    with pytest.raises(UnreachableTarget, match=r"z=-0\.9000 m"):
        serial_ik(DESIGN, [0.0, 0.0, -0.90])


def test_joint_out_of_range_is_named():
    with pytest.raises(UnreachableTarget, match=r"hip_yaw = 1\.0000 rad, outside its range \[-0\.7000, 0\.7000\]"):
        serial_ik(DESIGN, [0.0, 0.0, -0.6], [0.0, 0.0, 1.0])


def test_impossible_orientation_is_named():
    with pytest.raises(UnreachableTarget, match="cannot give this foot orientation"):
        serial_ik(DESIGN, [0.0, 0.0, -0.6], [1.4, 0.0, 0.0])


def test_batch_error_names_the_first_bad_target_and_the_count():
    targets = np.array([[0.0, 0.0, -0.6], [0.0, 0.0, -0.95], [0.0, 0.0, -0.99]])
    with pytest.raises(UnreachableTarget, match=r"batch index \(1,\), 2 unreachable in all") as ei:
        serial_ik(DESIGN, targets)
    assert ei.value.index == (1,) and ei.value.count == 2
    q, ok = serial_ik_reachable(DESIGN, targets)
    assert ok.tolist() == [True, False, False]
    assert np.all(np.isfinite(q)) and np.all(q >= LO) and np.all(q <= HI)


@pytest.mark.parametrize("bad, err, match", [
    ([0.0, 0.0], InvalidInput, r"shape \(\.\.\., 3\)"),
    ([np.nan, 0.0, -0.6], InvalidInput, "non-finite"),
    ([np.inf, 0.0, -0.6], InvalidInput, "non-finite"),
])
def test_bad_input(bad, err, match):
    with pytest.raises(err, match=match):
        serial_ik(DESIGN, bad)
    with pytest.raises(InvalidInput, match=r"shape \(\.\.\., 6\)"):
        serial_fk(DESIGN, [0.0] * 5)
    with pytest.raises(InvalidInput, match="6 joint angles"):
        serial_joint_dict([0.0] * 5)


def test_joint_dict_names_the_serial_joints():
    assert list(serial_joint_dict(np.arange(6.0))) == list(SERIAL_ACTUATED_JOINTS)


def test_twin_swing_follows_one_sole_path_on_both_legs():
    from decart_kin.kinematics import forward_kinematics
    from decart_kin.twin_swing import twin_swing

    tw = twin_swing(DESIGN, duration_s=1.0, samples=41)
    assert np.all(np.diff(tw.t_s) > 0) and tw.t_s[-1] == pytest.approx(1.0)
    assert np.abs(forward_kinematics(DESIGN, tw.q_decart).position_m - tw.sole_m).max() < 1e-9
    assert np.abs(serial_fk(DESIGN, tw.q_serial).position_m - tw.sole_m).max() < 1e-9
    assert tw.sole_m[0, 0] < 0 < tw.sole_m[-1, 0]  # from behind to ahead
    assert np.all(np.isfinite(tw.qd_decart)) and np.all(np.isfinite(tw.qd_serial))
    # DecARt swings with the pitch motor alone from end to end; DecARt-S's knee bends and stretches again
    assert tw.q_decart[0, 2] == pytest.approx(-tw.q_decart[-1, 2], abs=1e-9)
    assert tw.q_serial[:, 3].max() - tw.q_serial[0, 3] > 0.8
    assert tw.peak_speed_serial_radps["knee"] > tw.peak_speed_decart_radps["leg_length"]


@pytest.mark.parametrize("kwargs, match", [
    ({"duration_s": 0.0}, "duration_s"), ({"samples": 2}, "samples"), ({"tilt_deg": 90.0}, "tilt_deg"),
    ({"length_factor": 1.2}, "length_factor"), ({"samples": 10.5}, "samples"),
])
def test_twin_swing_refuses_bad_parameters_with_the_range(kwargs, match):
    from decart_kin.twin_swing import twin_swing

    with pytest.raises(InvalidInput, match=rf"{match}=.*(valid range|integer in)"):
        twin_swing(DESIGN, **kwargs)
