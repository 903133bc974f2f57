"""Issue 10 item 10: Host and Origin checked on HTTP and on the 3D scene's websocket; a token beyond loopback."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse

from app.main import create_app
from app.security import AccessPolicy, public_address

LOCAL = "http://127.0.0.1:8000"


def _client(policy: AccessPolicy | None = None, **kw) -> TestClient:
    return TestClient(create_app(scene=False, access=policy, **kw), base_url=LOCAL, raise_server_exceptions=False)


@pytest.mark.parametrize("host", ["127.0.0.1:8000", "localhost:8000", "[::1]:8000", "LOCALHOST"])
def test_loopback_names_are_answered_without_setup(host):
    with _client() as c:
        r = c.get("/api/health", headers={"host": host})
        assert r.status_code == 200, r.text[:200]
        r = c.post("/api/design/reset", headers={"host": host})  # no Origin: a script, not a browser
        assert r.status_code == 200


@pytest.mark.parametrize("host", ["evil.example", "evil.example:8000", "127.0.0.1.evil.example", "10.0.0.5:8000", ""])
def test_foreign_host_is_refused_dns_rebinding(host):
    with _client() as c:
        r = c.get("/api/design", headers={"host": host})
        assert r.status_code == 400, (host, r.status_code)
        assert r.json()["error"] == "BadHost" and "--allow-host" in r.json()["message"]


def test_names_given_with_an_option_are_answered():
    with _client(AccessPolicy.for_bind("127.0.0.1", extra_hosts=["lab-pc.example"])) as c:
        assert c.get("/api/health", headers={"host": "lab-pc.example:8000"}).status_code == 200
        assert c.get("/api/health", headers={"host": "other.example:8000"}).status_code == 400


def test_cross_site_form_cannot_reset_the_design():
    with _client() as c:
        put = c.put("/api/design", json={"values": {"thigh_length": 0.3}}, headers={"origin": LOCAL})
        assert put.status_code == 200
        digest = put.json()["digest"]
        for origin in ("http://evil.example", "null", "http://127.0.0.1:9999", "http://localhost:8000"):
            r = c.post("/api/design/reset", headers={"origin": origin,
                                                     "content-type": "application/x-www-form-urlencoded"})
            assert r.status_code == 403 and r.json()["error"] == "ForeignOrigin", (origin, r.status_code)
        assert c.get("/api/design").json()["digest"] == digest  # unchanged
        assert c.get("/api/design", headers={"origin": "http://evil.example"}).status_code == 200  # reads: no CORS
        assert "access-control-allow-origin" not in c.get("/api/design", headers={"origin": "http://evil.example"}).headers
        assert c.post("/api/design/reset", headers={"origin": LOCAL}).status_code == 200  # the page itself


def test_public_mode_requires_the_token():
    policy = AccessPolicy.for_bind("0.0.0.0", token="s3cret-token")
    assert policy.public and policy.token == "s3cret-token"
    addr = public_address("0.0.0.0")
    assert addr in policy.hosts
    with _client(policy) as c:
        h = {"host": f"{addr}:8000"}
        r = c.get("/api/health", headers=h)
        assert r.status_code == 401 and r.json()["error"] == "TokenRequired"
        assert c.get("/api/health", headers=h | {"authorization": "Bearer wrong"}).status_code == 401
        assert c.get("/api/health", headers=h | {"authorization": "Bearer s3cret-token"}).status_code == 200
        assert c.get("/api/health", headers=h | {"x-decart-token": "s3cret-token"}).status_code == 200
        r = c.get("/?token=s3cret-token", headers=h)  # the printed address
        assert r.status_code == 200 and "decart_token=s3cret-token" in r.headers["set-cookie"]
        assert "HttpOnly" in r.headers["set-cookie"] and "SameSite=Strict" in r.headers["set-cookie"]
        c.cookies.set("decart_token", "s3cret-token")
        assert c.get("/api/health", headers=h).status_code == 200  # the page's own requests carry the cookie
        assert c.get("/api/health", headers={"host": "evil.example", "authorization": "Bearer s3cret-token"}
                     ).status_code == 400  # the token does not lift the Host check


def test_a_generated_token_when_none_is_given_and_none_on_loopback():
    a, b = AccessPolicy.for_bind("0.0.0.0"), AccessPolicy.for_bind("0.0.0.0")
    assert a.token and b.token and a.token != b.token and len(a.token) >= 24
    assert AccessPolicy.for_bind("127.0.0.1").token is None
    assert AccessPolicy.for_bind("192.0.2.10").token  # a specific non-loopback address is public too



def test_scene_websocket_is_relayed_and_checked():
    import viser

    app = create_app(scene=True)
    proto = [f"viser-v{viser.__version__}"]
    with TestClient(app, base_url=LOCAL) as c:
        page = c.get("/viser/")
        assert page.status_code == 200 and "<html" in page.text.lower()
        own = {"host": "127.0.0.1:8000", "origin": LOCAL}  # (the test client's websockets ignore base_url)
        with c.websocket_connect("/viser", subprotocols=proto, headers=own) as ws:
            first = ws.receive_bytes()  # viser's first message batch, relayed
            assert len(first) > 0
        for headers in (own | {"origin": "http://evil.example"}, own | {"host": "evil.example:8000"},
                        {"host": "127.0.0.1:8000"} | {"origin": "null"}):
            with pytest.raises(WebSocketDenialResponse) as info:
                with c.websocket_connect("/viser", subprotocols=proto, headers=headers):
                    pass
            assert info.value.status_code in (400, 403)
