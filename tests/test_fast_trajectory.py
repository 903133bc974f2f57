"""The FAST result carries the FAST trial's joint trajectory, and it reproduces the foot path (Pinocchio FK)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from decart_kin.fast import FastParams, fast_for_design
from decart_kin.fast._search import MAX_TRAJECTORY_SAMPLES


def _model(design, serial: bool):
    import pinocchio as pin

    if serial:
        from decart_kin.models import serial_urdf_bytes

        return pin.buildModelFromXML(serial_urdf_bytes(design).decode())
    from decart_kin.models import pinocchio_model

    return pinocchio_model(design)


@pytest.mark.parametrize("serial", [False, True], ids=["DecARt", "DecARt-S"])
def test_trajectory_reproduces_the_foot_path(design, serial):
    import pinocchio as pin

    if serial:
        pytest.importorskip("decart_kin.serial")
    res = fast_for_design(design, serial=serial)
    traj = res.trajectory
    assert res.status == "ok" and traj is not None
    assert traj.duration_s == pytest.approx(res.fast_s)
    fastest = min((t for t in res.trials if t.passed), key=lambda t: t.duration_s)
    assert traj.duration_s == fastest.duration_s
    t = np.asarray(traj.t_s)
    q = np.asarray(traj.q_rad)
    assert 2 <= len(t) <= MAX_TRAJECTORY_SAMPLES and q.shape == (len(t), 6)
    assert np.all(np.diff(t) > 0) and t[0] == 0.0 and t[-1] == pytest.approx(res.fast_s)
    assert set(t) <= set(fastest.t_s)  # at the velocity profiles' times
    model = _model(design, serial)
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].idx_q >= 0
             and "Mimic" not in model.joints[j].shortname()]
    assert list(traj.joints) == names == list(res.model.joints)
    data = model.createData()
    fid = model.getFrameId(traj.foot_frame)

    def foot(qi):
        pin.framesForwardKinematics(model, data, qi)
        return np.array(data.oMf[fid].translation)

    tol = 0.03 * res.swing_length_m
    start, end = np.asarray(traj.p_start_m), np.asarray(traj.p_end_m)
    assert np.linalg.norm(foot(q[0]) - start) < 1e-6  # the trial starts exactly at the start pose
    assert np.linalg.norm(foot(q[-1]) - end) <= tol
    assert np.linalg.norm(foot(q[-1]) - start) > 0.5 * res.swing_length_m  # it really moved
    # in between the foot follows the swing: never farther from the start-end chord than the apex + tolerance
    path = np.array([foot(qi) for qi in q])
    assert np.max(path[:, 2]) - min(start[2], end[2]) <= res.apex_m + tol
    assert np.all(np.isfinite(q))


def test_trajectory_is_small_and_in_the_json(design):
    res = fast_for_design(design, params=FastParams(profile_dt_s=0.001))  # ~200 profile samples
    d = res.to_dict()
    text = json.dumps(d, allow_nan=False)
    traj = json.loads(text)["trajectory"]
    assert len(traj["t_s"]) <= MAX_TRAJECTORY_SAMPLES < len(min(
        (t for t in res.trials if t.passed), key=lambda t: t.duration_s).t_s)
    assert traj["t_s"][-1] == pytest.approx(res.fast_s)
    assert len(json.dumps(traj)) < 10_000
    assert "q_rad" not in d["trials"][0]  # the per-trial records stay as they were


def test_no_trajectory_without_a_passing_trial(design):
    res = fast_for_design(design, params=FastParams(t_min_s=0.02, t_max_s=0.05, t_guess_s=0.03))
    assert res.trajectory is None and res.to_dict()["trajectory"] is None
