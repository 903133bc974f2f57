"""Issue 13 item 11 on issue 10 item 8's guarantees: FAST jobs on a pool of pre-started, reused workers.

The pool must give what a cold search in this process gives, keep a killed, timed-out or crashed job's
worker from taking the pool down (the next job runs, on a fresh worker), keep every cap, and free a
cancelled job's memory (its process is gone). No wall-clock asserts: only what happened.
"""

from __future__ import annotations

import time
from pathlib import Path

import psutil
import pytest

from app.jobs import FINISHED, JobManager, JobRefused, fast_job
from decart_kin.design import default_design
from decart_kin.fast import fast_for_design
from tests.e2e.helpers import wait
from tests.security.jobfns import Allocate, Die, Sleep, SleepOnce


def _until(pred, what: str):
    return wait(pred, what, timeout_s=60.0, poll_s=0.01)


def _gone(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() == psutil.STATUS_ZOMBIE  # exited; only its entry waits for a reap
    except psutil.NoSuchProcess:
        return True


def _pid_of(jm: JobManager, fn: Sleep) -> int:
    """Run ``fn`` to the end; the pid of the worker that ran it."""
    snap = jm.wait(jm.submit("test", "sleep", fn), timeout_s=60.0)
    assert snap is not None and snap["status"] == "done", snap
    return int(Path(fn.pid_file).read_text())


def test_live_fast_jobs_on_the_pool_equal_a_cold_search_here(manager):
    """Warm-started jobs (each leg from the previous design's FAST) give this process's cold search."""
    jm = manager()
    hints: dict[bool, float | None] = {False: None, True: None}
    base = default_design()
    for k, mass in enumerate((0.5, 0.58, 0.66)):
        design = base.with_values({"thigh_mass": mass})
        ids = {serial: jm.submit("fast", str(serial), fast_job(design, serial, hint_s=hints[serial]))
               for serial in (False, True)}
        for serial, job_id in ids.items():
            snap = jm.wait(job_id, timeout_s=120.0)
            assert snap is not None and snap["status"] == "done", snap
            got = snap["result"]
            cold = fast_for_design(design, serial=serial)
            assert got.design_digest == design.digest() and got.serial == serial
            assert got.result.fast_s == cold.fast_s and got.result.status == cold.status
            assert got.result.limiting == cold.limiting
            if k:  # warm: fewer or as many trials as the cold search, each with the same verdict
                assert len(got.result.trials) <= len(cold.trials)
            assert got.compute_s > 0 and set(snap["timing"]) >= {"dispatch_s", "compute_s", "delivery_s"}
            hints[serial] = got.result.fast_s
    assert len(jm.worker_pids()) == 2


def test_workers_are_reused_between_jobs(manager, tmp_path):
    jm = manager(workers=1)
    pids = [_pid_of(jm, Sleep(0.0, str(tmp_path / f"p{k}"))) for k in range(3)]
    assert len(set(pids)) == 1, pids  # one process served all three: no start, no imports per job
    assert jm.worker_pids() == pids[:1]


def test_one_process_per_job_when_reuse_is_off(manager, tmp_path):
    jm = manager(workers=1, reuse_workers=False)
    pids = [_pid_of(jm, Sleep(0.0, str(tmp_path / f"p{k}"))) for k in range(3)]
    assert len(set(pids)) == 3, pids
    assert all(_until(lambda p=p: _gone(p), "the one-job worker to end") for p in pids)


def test_prestart_starts_the_workers_before_any_job(manager):
    jm = manager(workers=2)
    assert jm.worker_pids() == []
    jm.prestart()
    pids = _until(lambda: len(jm.worker_pids()) == 2 and jm.worker_pids(), "two started workers")
    assert all(psutil.Process(p).is_running() for p in pids)
    assert sum(jm.counts().values()) == 0


def test_a_cancelled_job_frees_its_worker_and_the_pool_replaces_it(manager, tmp_path):
    jm = manager(workers=1)
    pid_file = tmp_path / "pid"
    job_id = jm.submit("test", "hold", Sleep(60.0, str(pid_file), alloc_mb=200))
    pid = int(_until(lambda: pid_file.exists() and pid_file.read_text(), "the job to start"))
    assert psutil.Process(pid).memory_info().rss > 150e6  # the worker holds the memory
    snap = jm.cancel(job_id)
    assert snap is not None and snap["status"] == "cancelled"
    _until(lambda: _gone(pid), "the cancelled job's worker to end")  # so its memory is the system's again
    new = _until(lambda: [p for p in jm.worker_pids() if p != pid], "a replacement worker")
    assert jm.get(job_id)["status"] == "cancelled"
    assert _pid_of(jm, Sleep(0.0, str(tmp_path / "next"))) == new[0]  # the next job runs on the replacement


def test_a_timed_out_job_does_not_take_the_pool_down(manager, tmp_path):
    jm = manager(workers=1, time_limit_s=1.0)
    job_id = jm.submit("test", "forever", Sleep(3600.0, str(tmp_path / "pid")))
    pid = int(_until(lambda: (tmp_path / "pid").exists() and (tmp_path / "pid").read_text(), "the job to start"))
    snap = jm.wait(job_id, timeout_s=60.0)
    assert snap["status"] == "failed" and "time limit of 1 s" in snap["error"]
    _until(lambda: _gone(pid), "the timed-out worker to end")
    assert _pid_of(jm, Sleep(0.0, str(tmp_path / "next"))) != pid


@pytest.mark.parametrize("bad", [Die(3), Allocate(4096)], ids=["crash", "out-of-memory"])
def test_a_crashed_or_starved_worker_is_replaced_and_the_next_job_runs(manager, tmp_path, bad):
    jm = manager(workers=1, memory_limit_bytes=2 * 1024**3)
    before = _pid_of(jm, Sleep(0.0, str(tmp_path / "before")))
    snap = jm.wait(jm.submit("test", "bad", bad), timeout_s=60.0)
    assert snap["status"] == "failed" and ("exit code 3" in snap["error"] or "out of memory" in snap["error"])
    _until(lambda: _gone(before), "the failed job's worker to end")
    assert _pid_of(jm, Sleep(0.0, str(tmp_path / "after"))) != before


def test_a_job_marked_retire_worker_gets_a_fresh_worker_after_it(manager, tmp_path):
    jm = manager(workers=1)
    first = _pid_of(jm, SleepOnce(0.0, str(tmp_path / "a")))
    second = _pid_of(jm, Sleep(0.0, str(tmp_path / "b")))
    third = _pid_of(jm, Sleep(0.0, str(tmp_path / "c")))
    assert first != second == third


def test_a_worker_past_its_memory_bound_is_replaced(manager, tmp_path):
    jm = manager(workers=1, recycle_rss_bytes=1)  # every worker is past 1 byte after its job
    a = _pid_of(jm, Sleep(0.0, str(tmp_path / "a")))
    b = _pid_of(jm, Sleep(0.0, str(tmp_path / "b")))
    assert a != b
    _until(lambda: _gone(a), "the recycled worker to end")


def test_cancelling_while_the_worker_starts_leaves_a_worker_for_the_next_job(manager, tmp_path):
    jm = manager(workers=1)
    job_id = jm.submit("test", "x", Sleep(30.0, str(tmp_path / "never")))
    jm.cancel(job_id)  # usually before its worker is up: the job never runs, the pool goes on
    assert jm.get(job_id)["status"] == "cancelled"
    _pid_of(jm, Sleep(0.0, str(tmp_path / "next")))
    assert jm.counts()["running"] == 0 and len(jm.worker_pids()) == 1


def _live_children(parent: psutil.Process) -> set[int]:
    return {c.pid for c in parent.children() if c.status() != psutil.STATUS_ZOMBIE}


def test_many_cancels_keep_the_caps_the_table_bound_and_no_stray_processes(manager, tmp_path):
    lim = dict(workers=2, max_queued=3, max_per_client=2, keep=5)
    jm = manager(**lim)
    jm.prestart()
    first = _until(lambda: len(jm.worker_pids()) == 2 and jm.worker_pids(), "two started workers")
    fork_server = psutil.Process(first[0]).parent()  # every worker is forked by it
    before = _live_children(fork_server) - set(first)  # other tests' workers, not this pool's
    bound = lim["workers"] + lim["max_queued"] + lim["keep"]
    refused = 0
    for k in range(20):
        ids = []
        for c in range(6):  # 2 run, 3 wait, the sixth is refused (queue full)
            try:
                ids.append(jm.submit("test", "x", Sleep(5.0), client=f"tab:{c % 3}"))
            except JobRefused:
                refused += 1
        assert sum(jm.counts().values()) <= bound
        time.sleep(0.02 * (k % 3))  # some are cancelled while queued, some while running
        for job_id in ids:
            assert jm.cancel(job_id)["status"] == "cancelled"
    assert refused > 0
    pids = _until(lambda: len(jm.worker_pids()) == 2 and jm.worker_pids(), "the pool back at two workers")
    assert _pid_of(jm, Sleep(0.0, str(tmp_path / "after"))) in pids
    _until(lambda: _live_children(fork_server) - before == set(jm.worker_pids()),
           "every killed worker to end (only the pool's two left)")
    counts = jm.counts()
    assert counts["queued"] == counts["running"] == 0 and sum(counts[s] for s in FINISHED) == lim["keep"]


def test_a_design_travels_to_the_worker_as_its_fields_and_is_checked_by_digest():
    import dataclasses
    import pickle

    from app.jobs import design_fields, design_from_fields
    from decart_kin.errors import InvalidInput

    for design in (default_design(), default_design().with_values({"thigh_mass": 0.71, "thigh_length": 0.31})):
        fields = pickle.loads(pickle.dumps(design_fields(design)))
        back = design_from_fields(fields, design.digest())
        assert back == design and back.digest() == design.digest()
    geometry = dict(fields)["geometry"]
    tampered = tuple((k, dataclasses.replace(geometry, thigh_length=0.32) if k == "geometry" else v) for k, v in fields)
    with pytest.raises(InvalidInput, match="digest differs"):
        design_from_fields(tampered, design.digest())
