"""The REST API through FastAPI's TestClient: every route, every error path; no input gives a 5xx."""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import dumps, loads


@pytest.fixture()
def client():
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:  # a fresh server state per test
        yield c


def ik(client, **target):
    return client.post("/api/ik", json=target)


# health ---------------------------------------------------------------------------------------------


def test_health_reports_version_design_and_libraries(client):
    r = client.get("/api/health")
    assert r.status_code == 200
    body = r.json()
    assert body["status"] == "ok" and body["viser_port"] is None
    assert set(body["libraries"]) == {"rods", "serial", "fast"}
    assert len(body["design_digest"]) == 16


def test_openapi_and_landing_page_are_served(client):
    assert client.get("/docs").status_code == 200
    paths = client.get("/openapi.json").json()["paths"]
    for p in ("/api/health", "/api/ik", "/api/fk", "/api/rods", "/api/design", "/api/urdf", "/api/fast",
              "/api/fast/{job_id}"):
        assert p in paths
    page = client.get("/")
    assert page.status_code == 200 and "/docs" in page.text and "/api/urdf" in page.text
    assert client.get("/static/index.html").status_code == 200


def _texts(node, key=None):
    """Every description and summary string of an OpenAPI document."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _texts(v, k)
    elif isinstance(node, list):
        for v in node:
            yield from _texts(v)
    elif isinstance(node, str) and key in ("description", "summary"):
        yield node


def test_docs_descriptions_are_markdown_without_rest_roles(client):
    """``/docs`` renders descriptions as markdown: ``:mod:`app.viser_port``` showed literally (issue 25 item 9)."""
    texts = list(_texts(client.get("/openapi.json").json()))
    assert len(texts) > 20
    roles = [t for t in texts if re.search(r":(py:)?(mod|func|class|meth|data|attr|exc|obj|file|const):`", t)]
    assert roles == []
    health = client.get("/openapi.json").json()["paths"]["/api/health"]["get"]["description"]
    assert "(`app.viser_port`)" in health  # the role's target stays, as markdown code


def test_page_and_assets_survive_the_package_being_replaced_under_the_server(tmp_path, monkeypatch):
    """The page and its assets are served after their files are gone (issue 25 item 9).

    Reinstalling the package (the README's test command) while a server ran made the page fail with
    "internal error (RuntimeError)" until restart: the files are now read when the app is made.
    """
    import shutil

    from app import client_page, docs_offline, main

    static, assets, viser_dir = tmp_path / "static", tmp_path / "assets", tmp_path / "viser"
    shutil.copytree(main.STATIC_DIR, static)
    shutil.copytree(docs_offline.ASSETS_DIR, assets)
    viser_dir.mkdir()
    shutil.copy(client_page.CLIENT_INDEX, viser_dir / "index.html")
    monkeypatch.setattr(main, "STATIC_DIR", static)
    monkeypatch.setattr(docs_offline, "ASSETS_DIR", assets)
    monkeypatch.setattr(client_page, "CLIENT_INDEX", viser_dir / "index.html")
    client_page.client_html.cache_clear()
    try:
        app = create_app(scene=True)  # the lifespan (which starts viser) is not entered without the with block
        app.state.explorer.viser_port = 1  # as though viser ran: the page route answers
        c = TestClient(app, base_url="http://127.0.0.1")
        before = {u: c.get(u) for u in ("/", "/static/commit_inputs.js", "/static/explorer.css", "/viser/",
                                         "/docs-assets/swagger-ui-bundle.js", "/docs-assets/swagger-ui.css")}
        shutil.rmtree(static), shutil.rmtree(assets), shutil.rmtree(viser_dir)  # pip removes the old files
        for url, first in before.items():
            r = c.get(url)
            assert r.status_code == 200, (url, r.text[:200])
            assert r.content == first.content and len(r.content) > 400, url
        assert "commit_inputs.js" in c.get("/viser/").text
        assert c.get("/static/no-such.js").status_code == 404
    finally:
        client_page.client_html.cache_clear()


# IK / FK --------------------------------------------------------------------------------------------


def test_ik_reaches_the_target_and_fk_confirms(client):
    r = ik(client, x=0.05, y=-0.02, height=0.6, roll=0.05, pitch=0.1, yaw=0.1)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["fk_error_m"] < 1e-9
    assert np.allclose(body["fk"]["position_m"], [0.05, -0.02, -0.6], atol=1e-9)
    assert set(ACTUATED_JOINTS) <= set(body["joints"]) and "knee_upper" in body["joints"]
    assert len(body["q"]) == 6


def test_ik_published_form_is_available(client):
    r = ik(client, x=0.0, y=0.0, height=0.74, form="published")
    assert r.status_code == 200 and r.json()["form"] == "published"


def test_ik_out_of_reach_is_422_naming_the_reachable_range(client):
    r = ik(client, x=0.0, height=0.95)
    assert r.status_code == 422
    body = r.json()
    assert "out of reach" in body["detail"] and "reaches" in body["detail"]
    assert body["error"] == "UnreachableTarget"


@pytest.mark.parametrize(
    "payload",
    [
        '{"x": NaN, "height": 0.6}',
        '{"x": Infinity}',
        '{"x": "forward"}',
        '{"form": "approximate"}',
        "[1, 2, 3]",
        "not json",
    ],
)
def test_ik_bad_input_is_422_naming_the_field(client, payload):
    r = client.post("/api/ik", content=payload, headers={"content-type": "application/json"})
    assert r.status_code == 422
    assert "detail" in r.json()


def test_fk_undoes_ik(client):
    q = ik(client, x=0.1, y=0.03, height=0.55, pitch=-0.2).json()["q"]
    r = client.post("/api/fk", json={"joints": dict(zip(ACTUATED_JOINTS, q, strict=True))})
    assert r.status_code == 200
    assert np.allclose(r.json()["fk"]["position_m"], [0.1, 0.03, -0.55], atol=1e-9)


def test_fk_refuses_missing_unknown_and_out_of_range_joints(client):
    good = dict.fromkeys(ACTUATED_JOINTS, 0.0)
    missing = dict(good)
    missing.pop("leg_length")
    r = client.post("/api/fk", json={"joints": missing})
    assert r.status_code == 422 and r.json()["field"] == "joints" and "leg_length" in r.json()["detail"]
    r = client.post("/api/fk", json={"joints": good | {"knee": 0.1}})
    assert r.status_code == 422 and "knee" in r.json()["detail"]
    r = client.post("/api/fk", json={"joints": good | {"leg_length": 0.5}})
    assert r.status_code == 422
    body = r.json()
    assert body["field"] == "joints.leg_length" and "[-1.45, 0]" in body["detail"]
    assert client.post("/api/fk", json={"joints": "all zero"}).status_code == 422


# rods -----------------------------------------------------------------------------------------------


def test_rods_answers_with_every_rod_and_its_activity(client, design):
    from decart_kin.rods import ROD_NAMES, solve_rods

    r = client.post("/api/rods", json={"leg_length": -0.6, "ankle_roll": 0.0, "ankle_pitch": -0.3})
    assert r.status_code == 200, r.text
    body = r.json()
    assert [rod["name"] for rod in body["rods"]] == list(ROD_NAMES)
    assert {"front", "rear"} >= {rod["set"] for rod in body["rods"]}
    assert any(rod["active"] for rod in body["rods"])
    direct = solve_rods(design, -0.6, 0.0, -0.3)  # the route answers what the library computes
    assert np.allclose([rod["endpoints"] for rod in body["rods"]], direct.endpoints, atol=1e-12)
    assert body["residual"] < 1e-9 and set(body["motor_angles"]) == {"ankle_motor_a", "ankle_motor_b"}
    assert "RodsOut" in str(client.get("/openapi.json").json()["paths"]["/api/rods"]["post"]["responses"]["200"])


def test_rods_refuses_joint_values_out_of_range(client):
    r = client.post("/api/rods", json={"leg_length": 0.3})
    assert r.status_code == 422 and r.json()["field"] == "leg_length" and "rad" in r.json()["detail"]
    r = client.post("/api/rods", json={"ankle_roll": "left"})
    assert r.status_code == 422


# design ---------------------------------------------------------------------------------------------


def test_get_design_lists_values_and_valid_ranges(client):
    body = client.get("/api/design").json()
    assert body["values"]["thigh_length"] == pytest.approx(0.29)
    f = {x["key"]: x for x in body["fields"]}
    assert f["thigh_length"]["unit"] == "m" and f["thigh_length"]["lower"] < f["thigh_length"]["upper"]
    assert loads(body["toml"]).digest() == body["digest"]


def test_put_design_values_changes_the_design_everywhere(client):
    before = client.get("/api/design").json()["digest"]
    r = client.put("/api/design", json={"values": {"thigh_length": 0.31, "foot_mass": 0.6}})
    assert r.status_code == 200, r.text
    after = r.json()
    assert after["digest"] != before and after["values"]["thigh_length"] == 0.31
    assert client.get("/api/health").json()["design_digest"] == after["digest"]
    assert b"0.31" in client.get("/api/design/file").content


def test_put_design_lists_every_bad_field_and_keeps_the_previous_design(client):
    before = client.get("/api/design").json()
    r = client.put("/api/design", json={"values": {"thigh_length": 5.0, "foot_mass": -1.0, "no_such_key": 1.0}})
    assert r.status_code == 422
    r = client.put("/api/design", json={"values": {"thigh_length": 5.0, "foot_mass": -1.0}})
    assert r.status_code == 422
    body = r.json()
    assert set(body["fields"]) == {"thigh_length", "foot_mass"}
    assert any("valid range [0.05, 1]" in p for p in body["problems"])
    assert client.get("/api/design").json() == before


@pytest.mark.parametrize(
    "payload",
    [
        {},
        {"values": {"thigh_length": 0.3}, "toml": "schema = 1"},
        {"values": {"thigh_length": "long"}},
        {"values": ["thigh_length"]},
        {"toml": 42},
    ],
)
def test_put_design_malformed_bodies_are_422(client, payload):
    assert client.put("/api/design", json=payload).status_code == 422


def test_put_design_file_text_validates_it(client):
    text = dumps(loads(client.get("/api/design").json()["toml"]).with_values({"shin_mass": 0.5}))
    r = client.put("/api/design", json={"toml": text})
    assert r.status_code == 200 and r.json()["values"]["shin_mass"] == 0.5
    r = client.put("/api/design", json={"toml": "this is [not toml"})
    assert r.status_code == 422 and "TOML" in r.json()["detail"]
    r = client.put("/api/design", json={"toml": text.replace("shin_mass = 0.5", "shin_mass = 500.0")})
    assert r.status_code == 422 and r.json()["fields"] == ["shin_mass"]
    assert client.get("/api/design").json()["values"]["shin_mass"] == 0.5  # unchanged by the failures
    r = client.put("/api/design", json={"toml": "x" * 1_000_001})
    assert 400 <= r.status_code < 500


def test_design_reset_and_file_round_trip(client):
    client.put("/api/design", json={"values": {"thigh_length": 0.33}})
    r = client.post("/api/design/reset")
    assert r.status_code == 200 and r.json()["values"]["thigh_length"] == pytest.approx(0.29)
    f = client.get("/api/design/file")
    assert f.status_code == 200 and "attachment" in f.headers["content-disposition"]
    assert loads(f.text).digest() == r.json()["digest"]


# URDF -----------------------------------------------------------------------------------------------


def test_urdf_download_loads_in_pinocchio(client):
    import pinocchio as pin

    r = client.get("/api/urdf")
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/xml")
    model = pin.buildModelFromXML(r.text, mimic=True)
    assert model.nq == 6


def test_serial_urdf_download(client):
    import pinocchio as pin

    r = client.get("/api/urdf", params={"serial": "true"})
    assert r.status_code == 200
    model = pin.buildModelFromXML(r.text)
    assert "knee" in list(model.names) and "leg_length" not in list(model.names)


def test_urdf_of_a_posted_design_does_not_change_the_current_one(client):
    before = client.get("/api/urdf").content
    r = client.post("/api/urdf", json={"values": {"thigh_length": 0.35}})
    assert r.status_code == 200 and r.content != before
    assert client.get("/api/urdf").content == before
    r = client.post("/api/urdf", json={"values": {"thigh_length": 3.0}})
    assert r.status_code == 422 and r.json()["fields"] == ["thigh_length"]
    assert client.get("/api/urdf", params={"serial": "maybe"}).status_code == 422


# FAST jobs ------------------------------------------------------------------------------------------


def test_fast_job_runs_to_a_result(client):
    r = client.post("/api/fast", json={})
    assert r.status_code == 202, r.text
    job = r.json()
    assert job["status"] in ("queued", "running")
    done = client.app.state.explorer.jobs.wait(job["id"], timeout_s=60)
    assert done["status"] == "done", done
    body = client.get(f"/api/fast/{job['id']}").json()
    assert body["status"] == "done" and body["progress"] == 1.0
    assert body["result"]["fast_s"] > 0 and body["result"]["trials"]


def test_a_queued_fast_job_cancelled_never_runs():
    from app.jobs import JobManager, fast_job
    from app.state import ExplorerState
    from decart_kin.design import default_design

    state = ExplorerState(jobs=JobManager(workers=1))
    # a fine time step without early stop makes the blocker run long; it is cancelled at the end
    slow = fast_job(default_design(), False, {"dt_s": 1e-4, "resolution_s": 1e-4, "early_stop": False})
    blocker = state.jobs.submit("fast", "blocker", slow)
    try:
        with TestClient(create_app(scene=False, state=state), base_url="http://127.0.0.1") as c:
            job = c.post("/api/fast", json={"serial": True}).json()
            assert job["status"] == "queued"  # the only worker is busy
            r = c.delete(f"/api/fast/{job['id']}")
            assert r.status_code == 200 and r.json()["status"] == "cancelled"
            assert state.jobs.cancel(blocker)["status"] == "cancelled"
            done = state.jobs.wait(job["id"], timeout_s=30)
            assert done["status"] == "cancelled" and done["result"] is None
            assert done["message"] == "cancelled before it started"
    finally:
        state.jobs.shutdown()


def test_a_running_fast_job_cancelled_stops_without_a_result(client):
    # a fine time step makes the run long (tens of seconds): the cancel lands while it runs
    job = client.post("/api/fast", json={"params": {"dt_s": 1e-4, "resolution_s": 1e-4}}).json()
    jobs = client.app.state.explorer.jobs
    deadline = time.time() + 60
    while jobs.get(job["id"])["status"] != "running":
        assert time.time() < deadline, "the job never started"
        time.sleep(0.01)
    r = client.delete(f"/api/fast/{job['id']}")
    assert r.status_code == 200
    done = jobs.wait(job["id"], timeout_s=60)
    assert done["status"] == "cancelled" and done["result"] is None, done  # a finished run would be "done"


def test_fast_unknown_job_and_bad_parameters(client):
    r = client.get("/api/fast/nosuchjob")
    assert r.status_code == 404 and r.json()["field"] == "id"
    assert client.delete("/api/fast/nosuchjob").status_code == 404
    r = client.post("/api/fast", json={"params": {"no_such_gain": 1.0}})
    assert r.status_code == 422 and "no_such_gain" in r.json()["detail"]
    r = client.post("/api/fast", json={"params": {"dt_s": -1.0}})
    assert r.status_code == 422 and "dt_s" in r.json()["detail"]
    assert client.post("/api/fast", json={"serial": "sometimes"}).status_code == 422


def test_scene_lists_no_tabs_without_viser(client):
    assert client.get("/api/scene").json() == {"viser_port": None, "sessions": []}


@pytest.mark.parametrize("method,path", [
    ("post", "/api/ik"), ("post", "/api/fk"), ("post", "/api/rods"), ("put", "/api/design"),
    ("post", "/api/urdf"), ("post", "/api/fast"),
])
@pytest.mark.parametrize("payload", ["", "{", "null", '{"x": {"y": []}}', '"text"'])
def test_no_garbage_gives_a_server_error(client, method, path, payload):
    r = client.request(method, path, content=payload, headers={"content-type": "application/json"})
    assert 400 <= r.status_code < 500 or r.status_code in (200, 202), (r.status_code, r.text)


def test_the_api_docs_carry_no_rest_roles(client):
    """/docs renders descriptions as markdown: ``:mod:`app.viser_port``` showed literally."""
    text = client.get("/openapi.json").text
    assert "app.viser_port" in text  # the description is there ...
    for role in (":mod:`", ":class:`", ":func:`", ":meth:`"):
        assert role not in text, role  # ... as a code span


def test_the_client_page_is_served_from_memory_after_viser_is_reinstalled(tmp_path, monkeypatch):
    """Reinstalling the package while a server runs left the page failing ("internal error (RuntimeError)")."""
    from fastapi.testclient import TestClient

    from app import client_page
    from app.main import create_app

    page = tmp_path / "index.html"
    page.write_text("<html><head></head><body>viser</body></html>", encoding="utf-8")
    monkeypatch.setattr(client_page, "CLIENT_INDEX", page)
    client_page.client_html.cache_clear()
    try:
        with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
            assert c.get("/api/health").status_code == 200
            page.unlink()  # a reinstall removes and rewrites viser's files
            html = client_page.client_html()  # what /viser/ serves (that route needs the 3D scene running)
            assert "commit_inputs.js" in html and "viser" in html
    finally:
        client_page.client_html.cache_clear()
