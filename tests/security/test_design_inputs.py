"""Issue 10 items 1-4: design PUTs that used to poison the server, names that broke exports, huge bodies.

Every hostile input is built here. After each refusal the server must still answer its read routes
with the previous design (a refused PUT never replaces the design).
"""

from __future__ import annotations

import pytest

from decart_kin.design import default_design, dumps, loads
from decart_kin.urdf import design_from_urdf

BASE = dumps(default_design())

HOSTILE_TOML = {
    "top-level non-table key": "foo = 1\n" + BASE,
    "array of tables in an extra section": BASE + "\n[extra]\nx = 1\n[[extra.items]]\na = 1\n[[extra.items]]\na = 2\n",
    "top-level array of tables": BASE + "\n[[runs]]\na = 1\n",
    "datetime in an extra table": BASE + "\n[extra]\nwhen = 1979-05-27T07:32:00Z\n",
    "5,000-level dotted key": BASE + "\n[deep]\n" + ".".join(["k"] * 5000) + " = 1\n",
    "5,000 nested arrays": BASE + "\n[deep]\nx = " + "[" * 5000 + "]" * 5000 + "\n",
    "newline in an extra key": BASE + '\n[extra]\n"a\\nb" = 1\n',
    "'--' in an extra string": BASE + '\n[extra]\nnote = "a -- b"\n',
}


def _read_routes_ok(client, digest: str) -> None:
    for path in ("/api/health", "/api/design", "/api/design/file", "/api/urdf"):
        r = client.get(path)
        assert r.status_code == 200, (path, r.status_code, r.text[:300])
    assert client.get("/api/health").json()["design_digest"] == digest
    assert client.get("/api/design").json()["digest"] == digest


@pytest.mark.parametrize("case", sorted(HOSTILE_TOML))
def test_hostile_design_file_is_refused_and_the_server_keeps_serving(client, case):
    before = client.get("/api/design").json()["digest"]
    r = client.put("/api/design", json={"toml": HOSTILE_TOML[case]})
    assert r.status_code == 422, (case, r.status_code, r.text[:300])
    body = r.json()
    assert body["error"] == "InvalidDesign" and body["problems"], body
    _read_routes_ok(client, before)
    # the same text posted for a URDF is refused too, and stores nothing
    r = client.post("/api/urdf", json={"toml": HOSTILE_TOML[case]})
    assert r.status_code == 422, (case, r.status_code, r.text[:300])
    _read_routes_ok(client, before)


def test_lone_surrogate_json_is_a_422_in_json(client):
    before = client.get("/api/design").json()["digest"]
    for raw in (b'{"toml": "\\ud800"}', b'{"values": {"\\ud800": 1.0}}', b'{"toml": "name = \\"\\udfff\\""}'):
        r = client.put("/api/design", content=raw, headers={"content-type": "application/json"})
        assert r.status_code == 422, (raw, r.status_code, r.text[:300])
        assert r.headers["content-type"].startswith("application/json")
        assert r.json()["message"]
    _read_routes_ok(client, before)


@pytest.mark.parametrize("name", ["a\x00b", "a--b", "a\nb", "a\rb", "", "x" * 65, "a b", 'a"b'])
def test_unsafe_names_are_refused_naming_the_safe_set(client, name):
    text = BASE.replace('name = "decart_leg"', "name = " + __import__("json").dumps(name))
    assert text != BASE
    before = client.get("/api/design").json()["digest"]
    r = client.put("/api/design", json={"toml": text})
    assert r.status_code == 422, (name, r.status_code, r.text[:300])
    assert "name" in r.json()["fields"]
    if name:
        assert "letters, digits" in r.json()["message"]
    _read_routes_ok(client, before)


@pytest.mark.parametrize("name", ["my-leg.v2", "leg_3", "A.b-c_d"])
def test_safe_names_round_trip_through_every_export(client, name):
    text = BASE.replace('name = "decart_leg"', f'name = "{name}"')
    r = client.put("/api/design", json={"toml": text})
    assert r.status_code == 200, r.text[:300]
    digest = r.json()["digest"]
    assert loads(client.get("/api/design/file").text).digest() == digest
    assert design_from_urdf(client.get("/api/urdf").content).digest() == digest
    assert loads(client.get("/api/design").json()["toml"]).name == name


def test_a_50_mb_body_is_413_naming_the_limit_without_echo(client):
    from app.limits import MAX_BODY_BYTES

    payload = b'{"toml": "' + b"a" * 50_000_000 + b'"}'
    r = client.put("/api/design", content=payload, headers={"content-type": "application/json"})
    assert r.status_code == 413
    body = r.json()
    assert body["limit"] == MAX_BODY_BYTES and str(MAX_BODY_BYTES) in body["message"]
    assert len(r.content) < 2000

    def chunks():  # no Content-Length: the limit holds for a streamed body too
        for _ in range(60):
            yield b"a" * 1_000_000

    r = client.put("/api/design", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413 and r.json()["limit"] == MAX_BODY_BYTES


def test_validation_errors_do_not_echo_large_inputs(client):
    big = "x" * 1_500_000  # above the design-file length limit, below the body limit
    r = client.put("/api/design", json={"toml": big})
    assert r.status_code == 422 and len(r.content) < 5000, (r.status_code, len(r.content))
    r = client.post("/api/ik", json={"x": big})
    assert r.status_code == 422 and len(r.content) < 5000, (r.status_code, len(r.content))
    r = client.put("/api/design", json={"values": {"thigh_length": [1.0] * 100_000}})
    assert r.status_code == 422 and len(r.content) < 5000, (r.status_code, len(r.content))
