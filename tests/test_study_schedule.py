"""The study scheduler: one contiguous lane per worker, one batch of a lane in flight, idle workers steal."""

from __future__ import annotations

import os
import random

import pytest

from decart_kin.study.schedule import LaneScheduler, batches, lane_bounds


def test_lanes_are_contiguous_start_on_grid_rows_and_the_second_runs_backwards():
    s = LaneScheduler(list(range(64)), workers=2, batch_size=8, row=8)
    lanes = s.lanes()
    assert lanes[0] == batches(list(range(32)), 8)  # 0..31, forwards
    assert lanes[1] == batches(list(range(32, 64)), 8, reverse=True) == [list(range(k, k - 8, -1))
                                                                         for k in (63, 55, 47, 39)]
    assert not s.reverse(0) and s.reverse(1)  # the lanes start at the grid's two corners
    assert lane_bounds(20, 2, row=8) == [0, 8, 20]  # the cut moves from 10 to a row start
    assert lane_bounds(3, 4) == [0, 1, 2, 3]  # fewer points than workers: one point a lane


def test_mirrored_neighbours_are_the_forward_ones_of_the_mirrored_grid():
    from decart_kin.study import space_from_args

    s = space_from_args(vary=["leg_length_motor.velocity=8:32:4", "leg_pitch_motor.effort=60:240:5"])
    last = s.size - 1
    for i in range(s.size):
        assert s.neighbours(i, reverse=True) == tuple(-1 if j < 0 else last - j for j in s.neighbours(last - i))


def test_a_lane_hands_out_its_next_batch_only_after_the_last_finished():
    s = LaneScheduler(list(range(64)), workers=2, batch_size=8, row=8)
    first = s.take()
    assert first == [(0, list(range(0, 8))), (1, list(range(63, 55, -1)))]
    assert s.take() == []  # both workers busy
    s.done(1)
    assert s.take() == [(1, list(range(55, 47, -1)))]  # the lane that finished, with the rows after it done


def test_an_idle_worker_steals_the_back_half_of_the_longest_lane():
    s = LaneScheduler(list(range(8)), workers=2, batch_size=1)
    a, b = s.take()
    for _ in range(3):  # lane 1 (points 7..4, backwards) finishes point after point, lane 0 is still on point 0
        s.done(b[0])
        (b,) = s.take()
    s.done(b[0])
    assert b[1] == [4]
    (stolen,) = s.take()
    assert stolen[1] == [2]  # lane 0 still held 1, 2, 3: its back half (2, 3) became the idle worker's lane
    assert s.lanes() == [[[1]], [[3]]] and not s.reverse(stolen[0])  # walked like the lane it came from


@pytest.mark.parametrize("seed", range(20))
def test_every_missing_point_is_handed_out_exactly_once(seed):
    rng = random.Random(seed)
    missing = sorted(rng.sample(range(200), rng.randint(1, 150)))
    s = LaneScheduler(missing, workers=rng.randint(1, 5), batch_size=rng.randint(1, 16), row=rng.randint(1, 12))
    seen: list[int] = []
    running: list[int] = []
    while s.queued or running:
        for lane, batch in s.take():
            assert lane not in running
            running.append(lane)
            seen += batch
        assert 0 < len(running) <= s.workers
        s.done(running.pop(rng.randrange(len(running))))
    assert sorted(seen) == missing and len(seen) == len(set(seen))


def test_a_study_worker_runs_single_threaded_blas(monkeypatch):
    from threadpoolctl import threadpool_info

    from decart_kin.design import default_design, dumps
    from decart_kin.fast import FastParams
    from decart_kin.study import LocalPool
    from decart_kin.study.evaluate import PointTask, evaluate_batch

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # (a Dask run may leave them set)
        monkeypatch.delenv(var, raising=False)
    pool = LocalPool(1)
    try:
        fresh = pool.submit(threadpool_info).result(timeout=120)
        task = PointTask(0, "p0", {"leg_pitch_motor.effort": -1.0})  # invalid: no FAST, the row comes back at once
        (row,) = pool.submit(evaluate_batch, dumps(default_design()), FastParams(), [task], True).result(timeout=120)
        after = pool.submit(threadpool_info).result(timeout=120)
    finally:
        pool.close()
    assert not row["valid"] and "leg_pitch_motor.effort" in row["reason"]
    assert any(p["num_threads"] > 1 for p in fresh) or os.cpu_count() == 1  # the limit is the worker's doing
    assert after and all(p["num_threads"] == 1 for p in after)  # numpy's and scipy's OpenBLAS, one thread each


def test_the_last_batch_of_a_lane_is_split_for_an_idle_worker():
    s = LaneScheduler(list(range(12)), workers=2, batch_size=4)
    (a, first), (b, _) = s.take()  # lanes 0..5 and 11..6: batches [0-3] [4-5], [11-8] [7-6]
    assert first == [0, 1, 2, 3]
    s.done(b)
    (b2,) = s.take()
    s.done(b2[0])  # lane 1 done; lane 0 busy with [0-3], queued [4, 5]
    (stolen,) = s.take()
    assert stolen[1] == [5] and s.lanes()[0] == [[4]]
