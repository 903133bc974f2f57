"""Issue 10 item 10, the command: ``decart serve --host 0.0.0.0`` prints the real address and needs the token.

Traffic goes to 127.0.0.1 only (a server bound to every interface answers there too).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from app.security import public_address
from app.viser_port import BROWSER_BLOCKED_PORTS
from tests.e2e.helpers import free_port

REPO = Path(__file__).resolve().parents[2]


def _serve(*args: str) -> tuple[subprocess.Popen, str]:
    port = free_port()
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, "-m", "app", "serve", "--port", str(port), *args],
                            cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 120
    out = []
    while time.time() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        out.append(line)
        if "open http" in line:
            return proc, "".join(out)
    proc.kill()
    raise AssertionError("decart serve did not start:\n" + "".join(out))


@pytest.fixture()
def served():
    procs: list[subprocess.Popen] = []

    def start(*args: str) -> tuple[int, str]:
        proc, out = _serve(*args)
        procs.append(proc)
        return int(proc.args[proc.args.index("--port") + 1]), out

    yield start
    for p in procs:
        p.terminate()
        try:
            p.wait(15)
        except subprocess.TimeoutExpired:
            p.kill()


def test_public_mode_prints_the_real_address_and_requires_the_token(served):
    port, out = served("--host", "0.0.0.0", "--token", "lab-token-123")
    url = re.search(r"open (http://\S+)", out).group(1)
    assert url == f"http://{public_address('0.0.0.0')}:{port}/?token=lab-token-123", out
    if public_address("0.0.0.0") != "127.0.0.1":  # the machine has an outward address: it is the one printed
        assert "127.0.0.1:" not in url
    local = f"http://127.0.0.1:{port}"
    assert httpx.get(local + "/api/health").status_code == 401
    assert httpx.get(local + "/api/health", headers={"authorization": "Bearer lab-token-123"}).status_code == 200
    r = httpx.post(local + "/api/design/reset", headers={"authorization": "Bearer lab-token-123",
                                                         "origin": "http://evil.example"})
    assert r.status_code == 403


def test_loopback_mode_needs_no_setup_and_checks_host(served):
    port, out = served("--host", "127.0.0.1")
    assert f"open http://127.0.0.1:{port}/ " in out and "token" not in out.split("open", 1)[1].split()[0]
    local = f"http://127.0.0.1:{port}"
    assert httpx.get(local + "/api/health").status_code == 200
    assert httpx.get(local + "/api/health", headers={"host": "rebound.evil.example"}).status_code == 400
    assert httpx.get(local + "/viser/").status_code == 200
    viser_port = httpx.get(local + "/api/health").json()["viser_port"]
    assert viser_port in BROWSER_BLOCKED_PORTS  # browsers refuse it: the relay is the only way in
    assert f":{viser_port}" not in out and str(viser_port) not in out  # and it is not advertised as an address
