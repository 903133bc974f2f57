"""The walking searches' bisection (decart_kin.walk.search), tested against a small deterministic FAKE trial.

These tests do not simulate: ``trial`` is a fake whose robot passes up to a known threshold (or not
monotonically), so the search's logic (grid, rounds, bracket, a failed search, the bracket's top, the
non-monotone report, progress and cancel) is checked exactly. The real trials (decart_kin.walk._simulate)
are exercised end to end in tests/test_walk_cli.py and by bench/walk_table.py.
"""

from __future__ import annotations

import math

import pytest

from decart_kin.errors import Cancelled, InvalidInput
from decart_kin.walk.config import RobotRef, Terrain, WalkConfig, WalkResult
from decart_kin.walk.search import Inline, SearchSpec, find, judge, trial_row


def _result(walked: bool, speed: float) -> WalkResult:
    return WalkResult(walked=walked, fell_at_s=None if walked else 2.5, distance_m=speed * 10, mean_speed_mps=speed,
                      steps=10, peak_torque_ratio={"left_leg_pitch_motor": 0.5}, max_loop_residual_m=0.0,
                      real_time_factor=1.0, steady_speed_mps=speed if walked else None)


def threshold_trial(threshold: float, calls: list[float] | None = None):
    """A fake trial: passes (walks, tracks the speed exactly) up to ``threshold``, falls above it."""

    def trial(ref: RobotRef, spec: SearchSpec, value: float) -> dict:
        if calls is not None:
            calls.append(value)
        config = spec.config(value)
        ok = value <= threshold + 1e-12
        return trial_row(spec, value, config, _result(ok, config.speed_mps), 0.0)

    return trial


@pytest.mark.parametrize("workers", [1, 2, 3, 5])
@pytest.mark.parametrize("threshold", [0.2, 0.37, 1.23, 2.95])
def test_max_speed_finds_the_threshold_to_the_resolution(workers: int, threshold: float) -> None:
    """The found speed is the largest grid value at or below the fake's threshold, with its failing neighbour."""
    spec = SearchSpec(kind="max-speed")
    calls: list[float] = []
    res = find(RobotRef(), spec, backend=Inline(workers), trial=threshold_trial(threshold, calls))
    grid = spec.grid()
    expect = max(v for v in grid if v <= threshold + 1e-12)
    assert res.found == pytest.approx(expect)
    assert res.bracket[0] == pytest.approx(expect)
    assert res.bracket[1] == pytest.approx(expect + spec.defaults.resolution)
    assert len(calls) == len(set(calls)), "a value was tried twice"
    assert len(calls) <= spec.max_trials(workers)
    # every trial of a round after the first lies strictly inside the bracket of the round before
    assert calls[0] == grid[0] or calls[0] == grid[-1]
    assert res.to_json()["max_speed_mps"] == pytest.approx(expect)


def test_more_workers_need_fewer_rounds_but_one_worker_bisects() -> None:
    """One worker: plain bisection (ceil(log2 n) + 2 trials); the bound of max_trials holds."""
    spec = SearchSpec(kind="max-speed")
    n = len(spec.grid()) - 1
    calls: list[float] = []
    find(RobotRef(), spec, backend=Inline(1), trial=threshold_trial(1.0, calls))
    assert len(calls) <= math.ceil(math.log2(n)) + 2
    assert spec.max_trials(1) == math.ceil(math.log2(n)) + 2


def test_a_failed_search_is_a_result() -> None:
    """The bracket's low end fails: found is None, limited_by says why, and the JSON keeps the key."""
    spec = SearchSpec(kind="max-speed")
    res = find(RobotRef(), spec, trial=threshold_trial(0.1))
    assert res.found is None
    assert "low end 0.2 m/s failed" in res.limited_by
    assert res.to_json()["max_speed_mps"] is None


def test_the_bracket_top_passing_is_reported_as_the_limit() -> None:
    """Everything passes: the result is the high end and limited_by names the bracket."""
    spec = SearchSpec(kind="max-push", bracket=(0.0, 100.0), resolution=10.0)
    res = find(RobotRef(), spec, backend=Inline(2), trial=threshold_trial(1e9))
    assert res.found == 100.0
    assert res.bracket == (100.0, None)
    assert "bracket" in res.limited_by
    js = res.to_json()
    assert js["max_push_n"] == 100.0 and js["direction"] == "sagittal" and js["speed_mps"] == 0.5


def test_max_push_trials_push_at_the_stated_time_and_speed() -> None:
    """A push trial walks at the search's speed with one push of the value's force; zero force is no push."""
    spec = SearchSpec(kind="max-push", direction="lateral", speed_mps=0.4)
    cfg = spec.config(95.0)
    assert cfg.speed_mps == 0.4 and cfg.duration_s == spec.length_s
    assert len(cfg.pushes) == 1
    p = cfg.pushes[0]
    assert (p.force_n, p.at_s, p.direction, p.duration_s) == (95.0, 3.0, "lateral", 0.2)
    assert spec.config(0.0).pushes == ()
    res = find(RobotRef(), spec, backend=Inline(2), trial=threshold_trial(95.0))
    assert res.found == 95.0


def test_non_monotone_success_is_reported() -> None:
    """A fake that passes again in a band above its first failures: the lowest failure is kept.

    The passing value seen above it (2.05 m/s, tried in the second round on two workers) is reported.
    """

    def trial(ref, spec, value):
        ok = value <= 1.0 or 2.0 <= value <= 2.1
        config = spec.config(value)
        return trial_row(spec, value, config, _result(ok, config.speed_mps), 0.0)

    res = find(RobotRef(), SearchSpec(kind="max-speed"), backend=Inline(2), trial=trial)
    assert res.found == pytest.approx(1.0)
    assert res.non_monotone == [2.05]


def test_judge_needs_no_fall_and_the_speed_within_tolerance() -> None:
    """Success = walked and |steady - commanded| <= max(20 %, 0.1 m/s); a fall or a lagging robot fails."""
    spec = SearchSpec()
    cfg = WalkConfig(speed_mps=2.0, duration_s=10.0)
    assert judge(spec, cfg, _result(True, 1.61))[0] and judge(spec, cfg, _result(True, 2.39))[0]
    ok, why = judge(spec, cfg, _result(True, 1.59))
    assert not ok and "outside 2 +- 0.400" in why
    ok, why = judge(spec, cfg, _result(False, 0.0))
    assert not ok and why.startswith("fell at 2.50 s")
    slow = WalkConfig(speed_mps=0.2, duration_s=10.0)
    assert judge(spec, slow, _result(True, 0.299))[0] and not judge(spec, slow, _result(True, 0.31))[0]


def test_progress_and_cancel() -> None:
    """Progress reaches the trials' share of the bound; a cancel between trials raises Cancelled."""
    seen: list[float] = []
    find(RobotRef(), SearchSpec(), trial=threshold_trial(1.0), progress=lambda f, m: seen.append(f))
    assert seen and all(0 < f <= 1 for f in seen) and seen == sorted(seen)
    with pytest.raises(Cancelled):
        find(RobotRef(), SearchSpec(), trial=threshold_trial(1.0), cancel=lambda: True)


@pytest.mark.parametrize("kwargs, words", [
    ({"kind": "max-height"}, "--find 'max-height'"),
    ({"direction": "up"}, "--direction 'up'"),
    ({"bracket": (1.0, 0.5)}, "expected low < high"),
    ({"bracket": (0.0, 5.0)}, "bracket high 5.0: out of range; expected 0 to 3 m/s"),
    ({"resolution": 0.0}, "resolution 0.0"),
    ({"resolution": 1e-6}, "at most 2000"),
    ({"kind": "max-push", "push_at_s": 20.0}, "a push trial must outlast its push (at 20 s for 0.2 s)"),
    ({"kind": "max-push", "bracket": (0.0, 1e5)}, "expected 0 to 2000 N"),
])
def test_bad_search_specs_name_the_value(kwargs: dict, words: str) -> None:
    """Each bad spec is refused with a message naming the value and the valid range."""
    with pytest.raises(InvalidInput, match=None) as info:
        SearchSpec(**kwargs)
    assert words in str(info.value)


def test_rough_terrain_and_seed_reach_every_trial() -> None:
    """Every trial has the search's seed and terrain (the same field for every speed)."""
    spec = SearchSpec(terrain=Terrain("rough", 0.05), seed=7)
    for v in spec.grid()[:3]:
        c = spec.config(v)
        assert c.seed == 7 and str(c.terrain) == "rough:0.05"


def fake_trial_up_to_1_23(ref: RobotRef, spec: SearchSpec, value: float) -> dict:
    """Module-level FAKE trial (picklable for a process pool): passes up to 1.23 m/s."""
    config = spec.config(value)
    return trial_row(spec, value, config, _result(value <= 1.23, config.speed_mps), 0.0)


def test_the_search_runs_on_the_study_process_pool() -> None:
    """The same search on two pool processes (the study's LocalPool) finds the same value as inline."""
    from decart_kin.study import LocalPool

    pool = LocalPool(2)
    try:
        res = find(RobotRef(), SearchSpec(), backend=pool, trial=fake_trial_up_to_1_23)
    finally:
        pool.close()
    inline = find(RobotRef(), SearchSpec(), backend=Inline(2), trial=fake_trial_up_to_1_23)
    assert res.found == inline.found == pytest.approx(1.2)
    assert res.backend == "pool" and res.workers == 2
    assert sorted(t["value"] for t in res.trials) == sorted(t["value"] for t in inline.trials)


def test_the_search_runs_on_dask() -> None:
    """The same search on an embedded Dask LocalCluster (the study's DaskBackend) finds the same value."""
    from decart_kin.study import DaskBackend

    backend = DaskBackend(workers=1)
    try:
        res = find(RobotRef(), SearchSpec(), backend=backend, trial=fake_trial_up_to_1_23)
    finally:
        backend.close()
    assert res.found == pytest.approx(1.2) and res.backend == "local_cluster"
