"""``POST /api/walk`` / ``GET /api/walk/{id}`` / ``DELETE``: the CLI's options, bounded jobs, the CLI's JSON when done.

The validation tests need no simulation; the job that runs to a result is a short walk (1 s simulated).
"""

from __future__ import annotations

import time

import pytest
from fastapi.testclient import TestClient

from app.main import create_app


@pytest.fixture()
def client():
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
        yield c


@pytest.mark.parametrize("body, words", [
    ({"speed": -1}, "--speed -1: out of range; expected 0 to 3 m/s"),
    ({"push": ["50@2:up"]}, "direction 'up'; expected sagittal or lateral"),
    ({"terrain": "rough:1"}, "terrain height: 1.0 is out of range; expected 0 to 0.1 m"),
    ({"find": "max-push", "direction": "up"}, "--direction 'up'"),
    ({"find": "max-speed", "duration": 60}, "at most 200 s"),
    ({"robot": "g2"}, "--robot 'g2'"),
    ({"seed": -1}, "--seed -1: out of range"),
])
def test_bad_options_are_422_naming_the_value(client, body: dict, words: str) -> None:
    """A bad option is a 422 whose message is the CLI's (the value and its range); nothing is queued."""
    r = client.post("/api/walk", json=body)
    assert r.status_code == 422, r.text
    assert words in r.json()["message"]
    assert client.app.state.explorer.jobs.counts()["queued"] == 0


def test_malformed_bodies_are_422(client) -> None:
    """Unknown keys, wrong types and over-long lists are refused by the body's model."""
    for body in ({"speeed": 1}, {"serial": "yes"}, {"push": ["1@1"] * 33}, {"terrain": "x" * 100}):
        assert client.post("/api/walk", json=body).status_code == 422, body


def test_unknown_walk_job_is_404(client) -> None:
    """An unknown id (or a job of another kind) is a 404 naming the id."""
    r = client.get("/api/walk/nosuchjob")
    assert r.status_code == 404 and r.json()["field"] == "id"
    assert client.delete("/api/walk/nosuchjob").status_code == 404


def test_a_short_walk_job_runs_to_the_cli_json(client) -> None:
    """202 with an id; polling shows progress; when done the result holds the CLI's --json keys."""
    r = client.post("/api/walk", json={"speed": 0.3, "duration": 1.0, "seed": 2})
    assert r.status_code == 202, r.text
    job = r.json()
    assert job["status"] in ("queued", "running") and job["kind"] == "walk"
    done = client.app.state.explorer.jobs.wait(job["id"], timeout_s=120)
    assert done["status"] == "done", done
    body = client.get(f"/api/walk/{job['id']}").json()
    assert body["progress"] == 1.0
    res = body["result"]
    for key in ("walked", "fell_at_s", "distance_m", "mean_speed_mps", "steps", "peak_torque_ratio",
                "max_loop_residual_m", "real_time_factor"):
        assert key in res
    assert res["seed"] == 2 and res["duration_s"] == 1.0 and res["robot"] == "decart"


def test_a_running_walk_job_cancelled_ends_without_a_result(client) -> None:
    """DELETE while it runs: the job reads cancelled and never gets a result."""
    job = client.post("/api/walk", json={"speed": 0.5, "duration": 60}).json()
    jobs = client.app.state.explorer.jobs
    deadline = time.time() + 60
    while jobs.get(job["id"])["status"] != "running":
        assert time.time() < deadline, "the job never started"
        time.sleep(0.01)
    r = client.delete(f"/api/walk/{job['id']}")
    assert r.status_code == 200 and r.json()["status"] == "cancelled"
    done = jobs.wait(job["id"], timeout_s=30)
    assert done["status"] == "cancelled" and done["result"] is None


def test_too_many_walk_jobs_are_429(client) -> None:
    """One client may have at most max_per_client jobs queued or running: the next is a 429 naming the cap."""
    jobs = client.app.state.explorer.jobs
    cap = jobs.limits.max_per_client
    ids = []
    try:
        for _ in range(cap):
            r = client.post("/api/walk", json={"duration": 60})
            assert r.status_code == 202
            ids.append(r.json()["id"])
        r = client.post("/api/walk", json={"duration": 60})
        assert r.status_code == 429 and r.json()["limit"] == cap
    finally:
        for i in ids:
            jobs.cancel(i)
