"""Warm-start hints (``hint_s``) give the cold search's FAST, status, limit and trials (FAST has no start point)."""

from __future__ import annotations

import numpy as np
import pytest

from decart_kin.errors import InvalidInput
from decart_kin.fast import FastParams, fast_for_design
from decart_kin.study.evaluate import predict

# Coarse parameters keep the test fast; the search logic is the same at any resolution.
P = FastParams(dt_s=0.002, resolution_s=0.004)


@pytest.mark.parametrize("changes", [{}, {"leg_length_motor.velocity": 10.0}, {"leg_pitch_motor.effort": 240.0}])
@pytest.mark.parametrize("serial", [False, True])
def test_hint_gives_the_cold_result(design, changes, serial):
    d = design.with_values(changes) if changes else design
    cold = fast_for_design(d, serial=serial, params=P)
    assert cold.status == "ok"
    counts = []
    for hint in (cold.fast_s, cold.fast_s + 0.004, cold.fast_s - 0.02, 0.03, 1.5):
        warm = fast_for_design(d, serial=serial, params=P, hint_s=hint)
        assert warm.fast_s == cold.fast_s
        assert warm.status == cold.status
        assert {k: v for k, v in warm.limiting.to_dict().items() if k != "trial_duration_s"} == \
            {k: v for k, v in cold.limiting.to_dict().items() if k != "trial_duration_s"}
        # The same passing trial; proxsuite's warm start from the previous trial of the runner moves the
        # states by ~1e-10 (the stored joint angles are rounded to 1e-7 rad), so compare to 1e-6 rad.
        assert warm.trajectory.duration_s == cold.trajectory.duration_s
        assert np.allclose(warm.trajectory.q_rad, cold.trajectory.q_rad, atol=1e-6, rtol=0)
        counts.append([(t.duration_s, t.passed) for t in warm.trials])
    # the same durations tried with the same verdicts, whatever the hint
    assert all(c == [(t.duration_s, t.passed) for t in cold.trials] for c in counts)


def test_hint_at_the_bounds_keeps_the_status(design):
    p = P.replace(t_max_s=0.05, t_guess_s=0.03)
    cold = fast_for_design(design, params=p)
    warm = fast_for_design(design, params=p, hint_s=0.04)
    assert cold.status == warm.status == "no_passing_duration" and warm.fast_s is None


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_hint_is_refused(design, bad):
    with pytest.raises(InvalidInput, match="hint_s"):
        fast_for_design(design, params=P, hint_s=bad)


def test_predict_uses_the_plane_then_the_line_then_a_neighbour():
    assert predict(0.2, 0.3, 0.25, None) == pytest.approx(0.25)
    assert predict(0.2, None, None, 0.25) == pytest.approx(0.15)
    assert predict(None, 0.3, None, None) == 0.3
    assert predict(None, None, None, None) is None
    assert predict(0.01, 0.01, 0.5, None) == 0.01  # a negative plane falls back to the left neighbour


def test_grid_neighbours_stay_inside_the_grid():
    from decart_kin.study import space_from_args

    s = space_from_args(vary=["leg_length_motor.velocity=8:32:3", "leg_pitch_motor.effort=60:240:3"])
    pts = s.points()
    # point 8 is (32, 240): left (32, 150), up (20, 240), diag (20, 150), left2 (32, 60), up2 (8, 240), diag2 (8, 150)
    assert s.neighbours(8) == (7, 5, 4, 6, 2, 1)
    assert pts[5]["leg_length_motor.velocity"] == 20.0 and pts[5]["leg_pitch_motor.effort"] == 240.0
    assert s.neighbours(3) == (-1, 0, -1, -1, -1, -1)  # first column: no left, no diagonal
    assert s.neighbours(0) == (-1,) * 6
    assert space_from_args(sample=["thigh_mass=0.2:1.5"], n=4).neighbours(2) == (-1,) * 6
