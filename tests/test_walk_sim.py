"""The walking simulation on the DecARt biped: stands, walks, keeps its loops and motor limits, is deterministic."""

from __future__ import annotations

import numpy as np
import pytest

from decart_kin.walk._simulate import simulate
from decart_kin.walk.config import Push, WalkConfig


@pytest.fixture(scope="module")
def robot():
    from decart_kin.biped import decart_robot
    from decart_kin.design import default_design

    return decart_robot(default_design())


def _limits_hold(res):
    # the plant's actuator forces and the controller's commands both within each motor's limit
    assert max(res.peak_torque_ratio.values()) <= 1.0 + 1e-9
    assert max(res.extra["peak_command_ratio"].values()) <= 1.0 + 1e-9
    assert min(res.peak_torque_ratio.values()) >= 0.0
    assert len(res.peak_torque_ratio) == 12


@pytest.mark.slow
def test_stands_still_for_10_s(robot):
    res = simulate(robot, WalkConfig(speed_mps=0.0, duration_s=10.0), record=True)
    assert res.walked and res.fell_at_s is None
    com = res.extra["record"]["com"]
    drift = np.linalg.norm(com[:, :2] - com[0, :2], axis=1).max()
    assert drift <= 0.01, drift
    assert res.steps == 0
    assert res.timestep_s > 0 and res.control_hz >= 500
    _limits_hold(res)


@pytest.mark.slow
def test_walks_half_a_metre_per_second_for_20_s(robot):
    res = simulate(robot, WalkConfig(speed_mps=0.5, duration_s=20.0))
    assert res.walked, res.limited_by
    assert res.steady_speed_mps is not None and abs(res.steady_speed_mps - 0.5) <= 0.05
    assert res.distance_m > 7.0
    assert res.steps > 40
    assert res.p99_loop_residual_m <= 1e-4, res.p99_loop_residual_m
    _limits_hold(res)


def test_same_seed_same_result(robot):
    cfg = WalkConfig(speed_mps=0.5, duration_s=1.5, seed=3)
    a = simulate(robot, cfg, record=True)
    b = simulate(robot, cfg, record=True)
    np.testing.assert_array_equal(a.extra["record"]["qpos"], b.extra["record"]["qpos"])
    assert a.distance_m == b.distance_m and a.steps == b.steps and a.steps > 0
    assert a.peak_torque_ratio == b.peak_torque_ratio


def test_a_hard_push_is_a_fall_not_an_error(robot):
    cfg = WalkConfig(speed_mps=0.0, duration_s=1.5, pushes=(Push(1500.0, 0.2, "lateral", 0.2),))
    res = simulate(robot, cfg)
    assert not res.walked
    assert res.fell_at_s is not None and 0.2 < res.fell_at_s <= 1.5
    assert res.limited_by.startswith("fell")
    assert res.steady_speed_mps is None


def test_progress_frames_and_cancel(robot):
    from decart_kin.errors import Cancelled

    seen: list[float] = []
    frames: list[dict] = []
    res = simulate(robot, WalkConfig(speed_mps=0.5, duration_s=0.4), progress=seen.append, on_frame=frames.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)
    assert 10 <= len(frames) <= 14  # ~30 Hz of simulated time
    assert {"t", "torso_pos", "qpos", "com", "alip", "footsteps", "stance"} <= frames[0].keys()
    assert res.control_hz >= 500 and res.timestep_s > 0
    with pytest.raises(Cancelled):
        simulate(robot, WalkConfig(speed_mps=0.5, duration_s=0.4), cancel=lambda: True)


@pytest.mark.slow
def test_recovers_a_100_n_sagittal_push_while_walking(robot):
    cfg = WalkConfig(speed_mps=0.5, duration_s=8.0, pushes=(Push(100.0, 4.0, "sagittal", 0.2),))
    res = simulate(robot, cfg)
    assert res.walked, res.limited_by
    _limits_hold(res)
