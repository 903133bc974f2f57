"""Issue 21 item 10: the published schema states the constraints the server checks.

DELETE really removes a job; a method no route answers is 405 (with ``Allow``), before any token check.
"""

from __future__ import annotations

import dataclasses

import jsonschema
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.security import AccessPolicy
from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.fast import FastParams
from decart_kin.fast._params import CHOICES, RANGES

COARSE = {"resolution_s": 0.01, "dt_s": 0.002}


@pytest.fixture(scope="module")
def openapi():
    return create_app(scene=False).openapi()


def _body_schema(openapi, name: str) -> dict:
    """A component schema with its references resolved (for jsonschema)."""
    return {**openapi["components"]["schemas"][name], "components": openapi["components"]}


def _valid(openapi, name: str, body: dict) -> bool:
    schema = _body_schema(openapi, name)
    try:
        jsonschema.validate(body, schema, cls=jsonschema.Draft202012Validator)
    except jsonschema.ValidationError:
        return False
    return True


FK_OK = {j: 0.0 for j in ACTUATED_JOINTS} | {"leg_length": -0.6, "ankle_pitch": -0.6}
CASES = [
    ("FKRequest", "/api/fk", "post", {"joints": FK_OK}),
    ("FKRequest", "/api/fk", "post", {"joints": FK_OK | {"x-extra": 0.0}}),
    ("FKRequest", "/api/fk", "post", {"joints": {k: v for k, v in FK_OK.items() if k != "hip_yaw"}}),
    ("DesignUpdate", "/api/design", "put", {"values": {"thigh_length": 0.3}}),
    ("DesignUpdate", "/api/design", "put", {"values": {"thigh_length": 0.3}, "toml": "x = 1"}),
    ("DesignUpdate", "/api/design", "put", {"values": {"no_such_key": 0.3}}),
    ("DesignUpdate", "/api/design", "put", {"values": {"thigh_length": 40.0}}),
    ("DesignUpdate", "/api/design", "put", {}),
    ("UrdfRequest", "/api/urdf", "post", {"serial": True, "toml": "", "values": {"thigh_length": 0.3}}),
    ("UrdfRequest", "/api/urdf", "post", {"values": {"thigh_length": 0.3}, "toml": None}),
    ("FastRequest", "/api/fast", "post", {"params": {"no_such_gain": 1.0}}),
    ("FastRequest", "/api/fast", "post", {"params": {"dt_s": 1.0}}),
    ("FastRequest", "/api/fast", "post", {"params": {"springs": "soft"}}),
    ("FastRequest", "/api/fast", "post", {"params": COARSE | {"sim_substeps": 2}}),
]


@pytest.mark.parametrize("model, path, method, body", CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_the_schema_and_the_server_agree(openapi, model, path, method, body):
    """What the schema refuses, the server refuses; what it allows (here), the server takes."""
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
        r = c.request(method.upper(), path, json=body)
        if r.status_code == 202:
            c.delete(f"/api/fast/{r.json()['id']}")
    valid = _valid(openapi, model, body)
    assert (r.status_code < 300) == valid, (valid, r.status_code, r.text[:300])


def test_the_fast_params_schema_names_every_parameter_with_its_range(openapi):
    params = openapi["components"]["schemas"]["FastRequest"]["properties"]["params"]["anyOf"][0]
    assert params["additionalProperties"] is False
    assert set(params["properties"]) == {f.name for f in dataclasses.fields(FastParams)}
    for name, (lo, hi, lo_open) in RANGES.items():
        number = params["properties"][name]["anyOf"][0]
        assert number[("exclusiveMinimum" if lo_open else "minimum")] == lo
        assert number.get("maximum", float("inf")) == hi
    for name, choices in CHOICES.items():
        assert params["properties"][name]["enum"] == list(choices)


def test_a_cancelled_job_is_gone_and_a_finished_one_cannot_be_cancelled():
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
        jobs = c.app.state.explorer.jobs
        slow = c.post("/api/fast", json={"params": {"dt_s": 1e-4, "resolution_s": 1e-4, "early_stop": False}})
        job_id = slow.json()["id"]
        r = c.delete(f"/api/fast/{job_id}")
        assert r.status_code == 200 and r.json()["status"] == "cancelled"
        r = c.get(f"/api/fast/{job_id}")
        assert r.status_code == 410 and "cancelled" in r.json()["message"]
        assert c.delete(f"/api/fast/{job_id}").status_code == 200  # idempotent
        quick = c.post("/api/fast", json={"params": COARSE}).json()["id"]
        assert jobs.wait(quick, timeout_s=180)["status"] == "done"
        r = c.delete(f"/api/fast/{quick}")
        assert r.status_code == 409 and "already finished" in r.json()["message"]
        assert c.get(f"/api/fast/{quick}").json()["status"] == "done"  # left as it was


@pytest.mark.parametrize("public", [False, True])
def test_trace_is_405_with_allow_before_any_token(public):
    policy = AccessPolicy.for_bind("0.0.0.0", [], "tok") if public else AccessPolicy.for_bind("127.0.0.1")
    with TestClient(create_app(scene=False, access=policy), base_url="http://127.0.0.1") as c:
        for method in ("TRACE", "CONNECT"):
            r = c.request(method, "/api/design")
            assert r.status_code == 405, r.text[:200]
            assert r.headers["allow"] == "GET, PUT"
        assert c.request("TRACE", "/api/fast/x").headers["allow"] == "DELETE, GET"
        if public:  # every routed method still needs the token
            assert c.get("/api/design").status_code == 401
            assert c.request("PATCH", "/api/design").status_code == 401
