"""Closed-form IK/FK held against Pinocchio FK on the generated URDF (with mimic joints)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.errors import DecartError, InvalidInput, UnreachableTarget
from decart_kin.kinematics import forward_kinematics, ik_single, inverse_kinematics, joint_dict
from decart_kin.rotations import rotation_rpy, rpy_from_rotation


def _rot_err(Ra, Rb) -> float:
    import pinocchio as pin

    return float(np.linalg.norm(pin.log3(np.asarray(Ra).T @ np.asarray(Rb))))


def _q_strategy(design, margin: float = 0.02):
    """Joint vectors strictly inside the design's ranges (ankle pitch relative to the shin)."""
    parts = []
    for j in ACTUATED_JOINTS:
        r = design.joints[j]
        parts.append(st.floats(r.lower + margin, r.upper - margin))
    return st.tuples(*parts).map(np.array)


@pytest.fixture(scope="module")
def qs(design):
    rng = np.random.default_rng(1)
    lo = np.array([design.joints[j].lower for j in ACTUATED_JOINTS]) + 0.02
    hi = np.array([design.joints[j].upper for j in ACTUATED_JOINTS]) - 0.02
    return rng.uniform(lo, hi, size=(400, 6))


def test_analytic_fk_matches_pinocchio_fk_on_the_urdf(design, qs, pin_fk):
    fk = forward_kinematics(design, qs)
    for i in range(len(qs)):
        p, R = pin_fk(qs[i], "sole")
        pa, _ = pin_fk(qs[i], "ankle")
        assert np.allclose(fk.position_m[i], p, atol=1e-12)
        assert np.allclose(fk.rotation[i], R, atol=1e-12)
        assert np.allclose(fk.ankle_m[i], pa, atol=1e-12)


def test_pinocchio_counts_only_independent_joints(pin_model):
    assert pin_model.nq == 6 and pin_model.nv == 6
    assert [pin_model.names[i] for i in range(1, pin_model.njoints) if pin_model.joints[i].nq == 1] == list(
        ACTUATED_JOINTS
    )


def test_fk_undoes_ik_over_joint_space_checked_by_pinocchio(design, qs, pin_fk):
    fk = forward_kinematics(design, qs)
    res = inverse_kinematics(design, fk.position_m, fk.rpy_rad, on_unreachable="mask")
    # Every FK pose of an in-range joint vector is reachable, and IK returns that vector.
    assert res.reachable.all()
    assert np.abs(res.q - qs).max() < 1e-9
    for i in range(len(qs)):
        p, R = pin_fk(res.q[i])
        assert np.linalg.norm(p - fk.position_m[i]) < 1e-9
        assert _rot_err(R, fk.rotation[i]) < 1e-9


#: Sole targets drawn in a box around the workspace: the reachable ones must be solved exactly, the
#: others refused with a reason; at least this many of the 200 must be reachable (79 are with seed 3).
MIN_REACHABLE_TASK_SAMPLES = 50


def test_fk_undoes_ik_over_task_space_checked_by_pinocchio(design, pin_fk):
    rng = np.random.default_rng(3)
    n = 200
    p = np.stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.2, 0.2, n), -rng.uniform(0.2, 0.8, n)], -1)
    rpy = np.stack([rng.uniform(-0.4, 0.4, n), rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n)], -1)
    checked = refused = 0
    for target, r in zip(p, rpy, strict=True):
        try:
            q = inverse_kinematics(design, target, r).q
        except UnreachableTarget as exc:
            assert "out of reach" in str(exc)
            assert not inverse_kinematics(design, target, r, on_unreachable="mask").reachable
            refused += 1
            continue
        pos, R = pin_fk(q)
        assert np.linalg.norm(pos - target) < 1e-9
        assert _rot_err(R, rotation_rpy(r)) < 1e-9
        # the single-pose fast path is the same computation
        assert np.allclose(ik_single(design, *target, *r), q, atol=1e-12)
        checked += 1
    assert checked >= MIN_REACHABLE_TASK_SAMPLES, f"only {checked} of {n} targets were reachable"
    assert refused > 0  # the box also holds unreachable targets: both branches ran


@given(q=st.data())
def test_fk_undoes_ik_hypothesis_joint_space(design, pin_fk, q):
    qv = q.draw(_q_strategy(design))
    fk = forward_kinematics(design, qv)
    back = inverse_kinematics(design, fk.position_m, fk.rpy_rad).q
    p, R = pin_fk(back)
    assert np.linalg.norm(p - fk.position_m) < 1e-9
    assert _rot_err(R, fk.rotation) < 1e-9


def test_batch_shapes_broadcast(design):
    pos = np.zeros((4, 5, 3))
    pos[..., 2] = -0.6
    res = inverse_kinematics(design, pos, np.array([0.0, 0.1, 0.0]))
    assert res.q.shape == (4, 5, 6) and res.reachable.shape == (4, 5)
    one = inverse_kinematics(design, [0.0, 0.0, -0.6], [0.0, 0.1, 0.0])
    assert one.q.shape == (6,)
    assert np.allclose(res.q, one.q)


def test_leg_length_formula_matches_pinocchio(design, pin_fk):
    for j3 in np.linspace(design.joints["leg_length"].lower, 0.0, 25):
        q = np.zeros(6)
        q[3] = j3
        ankle, _ = pin_fk(q, "ankle")
        hip, _ = pin_fk(q, "hip_pitch_axis")
        expected = design.l1 + design.l3 + design.l4 * 0 + 2 * design.l2 * math.cos(j3)
        assert abs(np.linalg.norm(ankle - hip) - expected) < 1e-12
        assert abs(design.leg_length(j3) - expected) < 1e-15


@pytest.mark.parametrize("j0,j1,j2", [(0.0, 0.0, 0.0), (0.3, -0.2, 0.7), (-0.5, 0.4, -1.2)])
def test_telescopic_only_the_length_motor_moves_the_foot_along_the_leg_axis(design, pin_fk, j0, j1, j2):
    """Moving only leg_length keeps the ankle, and (foot held by the ankle motors) the sole, on the leg axis."""
    q0 = np.array([j0, j1, j2, 0.0, 0.0, 0.0])
    hip, R_hip_roll = pin_fk(q0, "hip_pitch_axis")
    ankle0, _ = pin_fk(q0, "ankle")
    axis = (ankle0 - hip) / np.linalg.norm(ankle0 - hip)
    sole_axis_dev, ankle_axis_dev = [], []
    for j3 in np.linspace(design.joints["leg_length"].lower, 0.0, 40):
        q = q0.copy()
        q[3] = j3
        a, _ = pin_fk(q, "ankle")
        d = a - hip
        ankle_axis_dev.append(np.linalg.norm(d - (d @ axis) * axis))
        # the ankle motors hold the foot parallel to the leg axis: ankle_pitch cancels the shin's -leg_length tilt
        q[ACTUATED_JOINTS.index("ankle_pitch")] = j3
        s, _ = pin_fk(q, "sole")
        d = s - hip
        sole_axis_dev.append(np.linalg.norm(d - (d @ axis) * axis))
    assert max(ankle_axis_dev) < 1e-9
    assert max(sole_axis_dev) < 1e-9


def test_joint_dict_lists_actuated_and_mimic_joints(design):
    q = inverse_kinematics(design, [0.05, 0.0, -0.6]).q
    d = joint_dict(q)
    assert set(d) == {*ACTUATED_JOINTS, "knee_upper", "knee_lower", "four_bar"}
    assert d["knee_upper"] == -d["leg_length"] and d["four_bar"] == d["leg_length"]


def test_rpy_round_trip():
    rng = np.random.default_rng(3)
    rpy = rng.uniform([-1.2, -1.5, -3], [1.2, 1.5, 3], size=(100, 3))
    assert np.allclose(rpy_from_rotation(rotation_rpy(rpy)), rpy, atol=1e-12)


# -- the published equations ------------------------------------------------------------------


def test_published_form_is_exact_where_its_assumptions_hold(design, pin_fk):
    """Eqs (1)-(6) are exact with no yaw, no hip roll, the leg stretched and the foot along the leg.

    (4) counts l4 along the leg axis, i.e. it assumes the sole on the leg axis (foot parallel to the leg).
    """
    for x in (-0.1, 0.0, 0.12):
        h = math.sqrt((design.leg_length(0.0) + design.l4) ** 2 - x * x)
        foot_pitch = math.atan2(-x, h)  # the leg's own pitch: foot parallel to the leg axis
        q = inverse_kinematics(design, [x, 0.0, -h], [0.0, foot_pitch, 0.0], form="published").q
        assert abs(q[3]) < 1e-6  # stretched
        p, _ = pin_fk(q)
        # (6) subtracts leg_length with the sign of a backward knee; stretched, that term vanishes
        assert np.linalg.norm(p - [x, 0.0, -h]) < 1e-6


def test_published_roll_pitch_pair_misses_the_leg_direction(design, pin_fk):
    """DECART.md: eqs (2)+(3) point the leg off target at simultaneous hip roll and pitch."""
    h = 0.5
    x, y = -h * math.tan(0.5) / math.cos(0.5), h * math.tan(0.5)  # exact hip roll = pitch = 0.5 rad
    target_dir = np.array([x, y, -h]) / np.linalg.norm([x, y, -h])

    def leg_dir(j1, j2):
        a, _ = pin_fk([0.0, j1, j2, 0.0, 0.0, 0.0], "ankle")
        return a / np.linalg.norm(a)

    q = inverse_kinematics(design, [x, y, -h], form="published", on_unreachable="mask").q
    published_miss = np.linalg.norm(leg_dir(q[1], q[2]) - target_dir) * design.leg_length(0.0)
    assert published_miss > 0.02  # centimetres at the foot
    j1 = math.atan(y / h)
    j2 = math.atan(-x * math.cos(j1) / h)  # the corrected pitch of DECART.md
    assert np.linalg.norm(leg_dir(j1, j2) - target_dir) < 1e-15 * 10


def test_published_form_misses_where_exact_does_not(design, pin_fk):
    # (6) as printed adds -leg_length > 0 to the ankle pitch: a toe-down foot keeps it in range
    target, rpy = np.array([0.15, 0.15, -0.55]), np.array([0.0, -0.6, 0.0])
    q_pub = inverse_kinematics(design, target, rpy, form="published").q
    q_ex = inverse_kinematics(design, target, rpy).q
    p_pub, _ = pin_fk(q_pub)
    p_ex, R_ex = pin_fk(q_ex)
    assert np.linalg.norm(p_pub - target) > 0.01
    assert np.linalg.norm(p_ex - target) < 1e-9 and _rot_err(R_ex, rotation_rpy(rpy)) < 1e-9


def test_published_ankle_pitch_sign_leaves_the_joint_range(design):
    """(6) subtracts leg_length (the sign of a backward knee): a flat foot with a bent knee needs too much."""
    with pytest.raises(UnreachableTarget, match="needs ankle_pitch = "):
        inverse_kinematics(design, [0.15, 0.15, -0.55], form="published")
    assert inverse_kinematics(design, [0.15, 0.15, -0.55]).reachable


# -- error paths -------------------------------------------------------------------------------


def test_too_far_target_names_the_reachable_range(design):
    with pytest.raises(UnreachableTarget) as e:
        inverse_kinematics(design, [0.0, 0.0, -1.0])
    msg = str(e.value)
    assert "out of reach" in msg and "0.2099 to 0.7200 m" in msg and "z=-1.0000" in msg
    assert isinstance(e.value, DecartError)


def test_too_short_target_names_the_range(design):
    with pytest.raises(UnreachableTarget, match="0.2099 to 0.7200 m"):
        inverse_kinematics(design, [0.0, 0.0, -0.15])


def _pose_with(design, **joints):
    q = np.zeros(6)
    q[3] = -0.5
    for name, v in joints.items():
        q[ACTUATED_JOINTS.index(name)] = v
    fk = forward_kinematics(design, q)
    return fk.position_m, fk.rpy_rad


@pytest.mark.parametrize(
    "joint,value,rng",
    [
        ("hip_roll", 0.55, "[-0.5000, 0.5000]"),
        ("leg_pitch", -1.7, "[-1.6000, 1.6000]"),
        ("hip_yaw", 0.8, "[-0.7000, 0.7000]"),
    ],
)
def test_joint_out_of_range_names_joint_and_range(design, joint, value, rng):
    pos, rpy = _pose_with(design, **{joint: value})
    with pytest.raises(UnreachableTarget) as e:
        inverse_kinematics(design, pos, rpy)
    assert f"needs {joint} = {value:.4f} rad, outside its range {rng} rad" in str(e.value)
    with pytest.raises(UnreachableTarget, match=f"needs {joint} = "):
        ik_single(design, *pos, *rpy)


def test_batch_error_names_first_bad_index_and_count(design):
    pos = np.tile([0.0, 0.0, -0.6], (10, 1))
    pos[[3, 7], 2] = -2.0
    with pytest.raises(UnreachableTarget) as e:
        inverse_kinematics(design, pos)
    assert e.value.index == (3,) and e.value.count == 2
    assert "batch index (3,)" in str(e.value)
    masked = inverse_kinematics(design, pos, on_unreachable="mask")
    assert masked.reachable.tolist() == [i not in (3, 7) for i in range(10)]
    assert np.isfinite(masked.q).all()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_targets_are_rejected(design, bad):
    with pytest.raises(InvalidInput, match="non-finite"):
        inverse_kinematics(design, [0.0, bad, -0.6])
    with pytest.raises(InvalidInput, match="non-finite"):
        inverse_kinematics(design, [0.0, 0.0, -0.6], [0.0, bad, 0.0])
    with pytest.raises(InvalidInput, match="non-finite"):
        ik_single(design, 0.0, 0.0, -0.6, bad)


def test_non_finite_input_is_invalid_input_everywhere(design):
    """NaN and infinities are InvalidInput (a bad argument), never UnreachableTarget; a bad MJCF variant too."""
    from app.api.errors import BadInput
    from decart_kin.mjcf import mjcf_bytes
    from decart_kin.serial import serial_fk

    for call in (lambda: forward_kinematics(design, np.array([0.0, 0.0, math.nan, 0.0, 0.0, 0.0])),
                 lambda: serial_fk(design, [0.0, math.inf, 0.0, 0.0, 0.0, 0.0]),
                 lambda: inverse_kinematics(design, [math.nan, 0.0, -0.6], on_unreachable="mask")):
        with pytest.raises(InvalidInput, match="non-finite") as e:
            call()
        assert not isinstance(e.value, UnreachableTarget)
    with pytest.raises(InvalidInput, match="variant: 'bogus'; expected 'decart' or 'serial'"):
        mjcf_bytes(design, "bogus")
    assert issubclass(BadInput, DecartError)  # the API's own refusals are the library's kind of error


def test_single_pose_errors_match_batch(design):
    with pytest.raises(UnreachableTarget, match="0.2099 to 0.7200 m"):
        ik_single(design, 0.0, 0.0, -1.0)
    pos, rpy = _pose_with(design, ankle_roll=0.7)
    with pytest.raises(UnreachableTarget, match="needs ankle_roll = 0.7000 rad"):
        ik_single(design, *pos, *rpy)


def test_published_form_unreachable_is_an_error_not_nan(design):
    with pytest.raises(UnreachableTarget):
        inverse_kinematics(design, [0.0, 0.0, -1.0], form="published")
    with pytest.raises(UnreachableTarget):
        inverse_kinematics(design, [0.0, 0.0, 0.3], form="published")  # above the hip: h <= 0


def test_bad_arguments(design):
    with pytest.raises(InvalidInput, match="form: 'fast' is not one of exact, published"):
        inverse_kinematics(design, [0, 0, -0.6], form="fast")
    with pytest.raises(InvalidInput, match=r"shape \(\.\.\., 3\)"):
        inverse_kinematics(design, [0, -0.6])
    with pytest.raises(InvalidInput, match="6 joint angles"):
        joint_dict([0.0, 1.0])
    with pytest.raises(InvalidInput, match=r"shape \(\.\.\., 6\)"):
        forward_kinematics(design, np.zeros(5))
