"""simulate()'s live hook: a push, a speed change and a stop given while the walk runs, as the Walk tab gives them."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("mujoco")

from decart_kin.walk import simulate  # noqa: E402
from decart_kin.walk.config import Push, WalkConfig  # noqa: E402
from decart_kin.walk.live import LiveInput  # noqa: E402


@pytest.fixture(scope="module")
def robot():
    from decart_kin.biped import decart_robot
    from decart_kin.design import default_design

    return decart_robot(default_design())


def test_a_live_push_reaches_the_plant_within_100_ms_and_lasts_its_duration(robot):
    asked: list[float] = []

    def live(t: float) -> LiveInput | None:
        if t >= 0.6 and not asked:
            asked.append(t)
            return LiveInput(push=Push(force_n=50.0, at_s=0.0, direction="lateral", duration_s=0.2))
        return None

    frames: list[dict] = []
    simulate(robot, WalkConfig(speed_mps=0.0, duration_s=1.0), on_frame=frames.append, live=live,
             frame_period_s=0.01)
    t_ask = asked[0]
    pushed = [f for f in frames if np.linalg.norm(f["push"]) > 0]
    assert pushed, "no frame showed the push"
    first = pushed[0]
    assert first["t"] - t_ask <= 0.1
    assert first["push_started_s"] == pytest.approx(t_ask)
    np.testing.assert_allclose(first["push"], [0.0, 50.0, 0.0])  # lateral +: to the left, on the torso
    assert pushed[-1]["t"] <= t_ask + 0.2 + 0.011  # ends after its 200 ms
    assert any(f["t"] > t_ask + 0.25 for f in frames) and not any(
        np.linalg.norm(f["push"]) > 0 for f in frames if f["t"] > t_ask + 0.22)
    # the frames carry what the tab draws: feet on the ground carry the robot's weight
    f = frames[-1]
    fz = sum(force[2] for _p, force in f["contact_forces"])
    assert 250.0 < fz < 450.0  # about 35 kg x 9.81 m/s^2 standing still
    assert len(f["motor_tau"]) == len(f["motor_effort"]) == 12 and f["loop_residual_m"] < 1e-3


def test_a_live_speed_change_ramps_and_a_live_stop_ends_the_run_as_stopped_not_a_fall(robot):
    def live(t: float) -> LiveInput | None:
        if abs(t - 0.8) < 5e-4:
            return LiveInput(speed_mps=0.6)
        if t >= 1.2:
            return LiveInput(stop=True)
        return None

    frames: list[dict] = []
    res = simulate(robot, WalkConfig(speed_mps=0.2, duration_s=3.0), on_frame=frames.append, live=live,
                   frame_period_s=0.02)
    assert res.walked and res.limited_by == "stopped by the user" and res.fell_at_s is None
    assert res.extra["simulated_s"] == pytest.approx(1.2, abs=0.003)
    assert math.isfinite(res.distance_m)
    cmd = np.array([(f["t"], f["speed_cmd"]) for f in frames])
    after = cmd[cmd[:, 0] > 0.8]
    assert after[0, 1] < 0.6 - 0.1  # no jump to the new speed ...
    assert np.all(np.diff(after[:, 1]) >= -1e-12) and after[-1, 1] > cmd[cmd[:, 0] <= 0.8][-1, 1]  # ... a ramp up
    with pytest.raises(Exception, match="live speed"):
        LiveInput(speed_mps=-1.0)
