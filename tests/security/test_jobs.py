"""Issue 10 item 8 (and 11's cancelled-never-running): FAST jobs with limits, in killable worker processes."""

from __future__ import annotations

import time

import psutil
import pytest

from app.jobs import FINISHED, JobLimits, JobManager, JobRefused, fast_job
from decart_kin.design import default_design
from decart_kin.errors import InvalidInput
from decart_kin.fast import FastParams, fast_for_design
from decart_kin.fast._params import MAX_WORK_STEPS, check_work, fast_work

from .jobfns import Allocate, Die, Sleep

#: the parameters of the issue: hours of work at ~1.9 GB each
COSTLY = {"dt_s": 1e-5, "resolution_s": 1e-5, "t_min_s": 99.9, "t_max_s": 100.0, "sim_substeps": 100,
          "early_stop": False}


def _gone(pid: int, timeout_s: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
                time.sleep(0.01)
                continue
        except psutil.NoSuchProcess:
            return True
        time.sleep(0.01)
    return False


def _pid(path, timeout_s: float = 30.0) -> int:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and path.read_text():
            return int(path.read_text())
        time.sleep(0.01)
    raise AssertionError("the job never started")


@pytest.mark.parametrize("params", [{}, {"resolution_s": 0.005}, {"t_guess_s": 0.05, "tilt_deg": 20.0}])
def test_work_bound_holds_for_real_estimates(params):
    fp = FastParams(**params)
    work = fast_work(fp, nv=6)
    res = fast_for_design(default_design(), params=fp)
    assert 1 <= len(res.trials) <= work.max_trials
    assert sum(t.steps for t in res.trials) * fp.sim_substeps <= work.max_steps
    assert max(t.steps for t in res.trials) <= work.steps_per_trial


def test_costly_parameters_are_refused_naming_the_bound():
    with pytest.raises(InvalidInput, match=f"{MAX_WORK_STEPS:,} steps per estimate"):
        check_work(FastParams(**COSTLY))
    with pytest.raises(InvalidInput, match="MiB"):
        fast_job(default_design(), False, {"profile_dt_s": 1e-5, "dt_s": 1e-5, "resolution_s": 0.01, "t_max_s": 20.0})


def test_costly_parameters_over_the_api_are_422_naming_the_bound(client):
    r = client.post("/api/fast", json={"params": COSTLY})
    assert r.status_code == 422, r.text[:300]
    assert f"{MAX_WORK_STEPS:,}" in r.json()["message"] and "dt_s" in r.json()["message"]
    assert client.post("/api/fast", json={"params": {"dt_s": False}}).status_code == 422


def test_cancel_kills_the_worker_and_the_job_reads_cancelled_from_then_on(manager, tmp_path):
    jm = manager()
    pid_file = tmp_path / "pid"
    job_id = jm.submit("test", "sleep", Sleep(60.0, str(pid_file), alloc_mb=200))
    pid = _pid(pid_file)
    assert psutil.Process(pid).memory_info().rss > 150e6  # the worker holds the memory
    assert jm.get(job_id)["status"] == "running"
    snap = jm.cancel(job_id)
    assert snap["status"] == "cancelled"
    assert _gone(pid), "the worker process is still there after cancel"
    for _ in range(20):  # never reads as running again
        assert jm.get(job_id)["status"] == "cancelled"
        time.sleep(0.02)
    assert jm.counts()["running"] == 0


def test_cancel_over_the_api_reads_cancelled(client):
    r = client.post("/api/fast", json={"params": {"dt_s": 1e-4, "resolution_s": 1e-4, "early_stop": False}})
    assert r.status_code == 202, r.text[:300]
    job_id = r.json()["id"]
    r = client.delete(f"/api/fast/{job_id}")
    assert r.status_code == 200 and r.json()["status"] == "cancelled"
    for _ in range(10):  # never readable again as if it ran (issue 21 item 10): 410, naming the cancel
        r = client.get(f"/api/fast/{job_id}")
        assert r.status_code == 410 and "was cancelled" in r.json()["message"], r.text[:300]
        time.sleep(0.05)
    r = client.delete(f"/api/fast/{job_id}")  # DELETE is idempotent
    assert r.status_code == 200 and r.json()["status"] == "cancelled"


def test_queued_job_cancelled_never_runs(manager, tmp_path):
    jm = manager(workers=1)
    first = jm.submit("test", "a", Sleep(30.0, str(tmp_path / "a")))
    second = jm.submit("test", "b", Sleep(0.1, str(tmp_path / "b")))
    _pid(tmp_path / "a")
    assert jm.cancel(second)["status"] == "cancelled"
    jm.cancel(first)
    time.sleep(0.5)
    assert not (tmp_path / "b").exists() and jm.get(second)["status"] == "cancelled"


def test_time_limit_stops_a_runaway_job(manager, tmp_path):
    jm = manager(time_limit_s=1.0)
    job_id = jm.submit("test", "forever", Sleep(3600.0, str(tmp_path / "pid")))
    pid = _pid(tmp_path / "pid")
    snap = jm.wait(job_id, timeout_s=30.0)
    assert snap["status"] == "failed" and "time limit of 1 s" in snap["error"]
    assert _gone(pid)


def test_a_job_over_its_memory_cap_fails_alone(manager):
    jm = manager(memory_limit_bytes=2 * 1024**3)
    snap = jm.wait(jm.submit("test", "hog", Allocate(4096)), timeout_s=60.0)
    assert snap["status"] == "failed" and "out of memory" in snap["error"]
    assert jm.wait(jm.submit("test", "ok", Sleep(0.05)))["status"] == "done"  # the manager still works


def test_a_crashing_worker_fails_the_job_not_the_server(manager):
    jm = manager()
    snap = jm.wait(jm.submit("test", "crash", Die(3)), timeout_s=60.0)
    assert snap["status"] == "failed" and "exit code 3" in snap["error"]
    assert jm.wait(jm.submit("test", "ok", Sleep(0.05)))["status"] == "done"


def test_per_client_and_queue_caps_refuse_with_429(manager, tmp_path):
    jm = manager(workers=1, max_queued=3, max_per_client=2)
    ids = [jm.submit("test", "x", Sleep(30.0), client="tab:1") for _ in range(2)]
    with pytest.raises(JobRefused, match="at most 2 per client") as info:
        jm.submit("test", "x", Sleep(30.0), client="tab:1")
    assert info.value.status_code == 429 and info.value.limit == 2
    deadline = time.monotonic() + 30
    while jm.counts()["running"] < 1 and time.monotonic() < deadline:  # one runs, one waits
        time.sleep(0.01)
    ids += [jm.submit("test", "x", Sleep(30.0), client=f"tab:{k}") for k in (2, 3)]
    with pytest.raises(JobRefused, match="at most 3 may wait"):
        jm.submit("test", "x", Sleep(30.0), client="tab:4")
    for i in ids:
        jm.cancel(i)
    assert all(jm.get(i)["status"] == "cancelled" for i in ids)
    assert jm.submit("test", "x", Sleep(0.01), client="tab:1")  # room again


def test_per_client_cap_over_the_api_is_429_json():
    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.state import ExplorerState

    state = ExplorerState(jobs=JobManager(limits=JobLimits(workers=1, max_per_client=2)))
    slow = {"params": {"dt_s": 1e-4, "resolution_s": 1e-4, "early_stop": False}}
    with TestClient(create_app(scene=False, state=state), base_url="http://127.0.0.1") as c:
        ids = [c.post("/api/fast", json=slow).json()["id"] for _ in range(2)]
        r = c.post("/api/fast", json=slow)
        assert r.status_code == 429 and r.json()["limit"] == 2 and "per client" in r.json()["message"]
        for i in ids:
            assert c.delete(f"/api/fast/{i}").json()["status"] == "cancelled"


def test_job_table_is_bounded_in_every_state(manager):
    lim = dict(workers=1, max_queued=2, max_per_client=100, keep=3)
    jm = manager(**lim)
    bound = lim["workers"] + lim["max_queued"] + lim["keep"]
    refused = 0
    for _ in range(40):
        try:
            jm.submit("test", "x", Sleep(0.02))
        except JobRefused:
            refused += 1
            time.sleep(0.05)
        assert sum(jm.counts().values()) <= bound
    assert refused > 0  # the queue cap was reached
    deadline = time.monotonic() + 30
    while any(jm.counts()[s] for s in ("queued", "running")) and time.monotonic() < deadline:
        time.sleep(0.05)
    counts = jm.counts()
    assert sum(counts[s] for s in FINISHED) == lim["keep"] and sum(counts.values()) == lim["keep"]
