"""Issue 10 item 10, viser's own port: it is one browsers refuse to open, and nothing advertises it as an address.

viser 1.1.1's websocket accepts any Origin and Host; the explorer keeps it on loopback and on a Fetch
"bad port" (:mod:`app.viser_port`). The browser half of the proof is ``tests/e2e/test_viser_port_browser.py``.
"""

from __future__ import annotations

import contextlib
import io
import os
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from app.main import create_app
from app.scene.server import ExplorerScene
from app.state import ExplorerState
from app.viser_port import BROWSER_BLOCKED_PORTS, ViserPortError, candidate_ports, port_problem
from tests.e2e.helpers import free_port

REPO = Path(__file__).resolve().parents[2]

#: The Fetch standard's bad ports (https://fetch.spec.whatwg.org/#port-blocking), copied here independently.
FETCH_BAD_PORTS = {
    0, 1, 7, 9, 11, 13, 15, 17, 19, 20, 21, 22, 23, 25, 37, 42, 43, 53, 69, 77, 79, 87, 95, 101, 102, 103, 104,
    109, 110, 111, 113, 115, 117, 119, 123, 135, 137, 139, 143, 161, 179, 389, 427, 465, 512, 513, 514, 515, 526,
    530, 531, 532, 540, 548, 554, 556, 563, 587, 601, 636, 989, 990, 993, 995, 1719, 1720, 1723, 2049, 3659,
    4045, 4190, 5060, 5061, 6000, 6566, 6665, 6666, 6667, 6668, 6669, 6679, 6697, 10080,
}


def test_candidates_are_the_unprivileged_fetch_bad_ports():
    assert set(BROWSER_BLOCKED_PORTS) == {p for p in FETCH_BAD_PORTS if p >= 1024}
    assert len(set(BROWSER_BLOCKED_PORTS)) == len(BROWSER_BLOCKED_PORTS)
    assert candidate_ports(None) == BROWSER_BLOCKED_PORTS and candidate_ports(6697) == (6697,)


@pytest.mark.parametrize("port", [8001, 8080, 6670, 65535])
def test_a_port_browsers_open_is_refused_naming_it(port):
    why = port_problem(port)
    assert why is not None and str(port) in why and "6665" in why
    with pytest.raises(ViserPortError, match=str(port)):
        create_app(scene=True, viser_port=port)


def test_viser_off_loopback_is_refused():
    with pytest.raises(ValueError, match="127.0.0.1"):
        create_app(scene=True, viser_host="0.0.0.0")


@contextlib.contextmanager
def _holding(port: int) -> Iterator[bool]:
    """Hold ``127.0.0.1:port`` listening (yields False if another live listener already holds it)."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a closed socket's TIME_WAIT is no holder
    try:
        s.bind(("127.0.0.1", port))
        s.listen()
        ours = True
    except OSError:
        ours = False
    try:
        yield ours
    finally:
        s.close()


def _quiet_start(scene: ExplorerScene) -> ExplorerScene:
    with contextlib.redirect_stdout(io.StringIO()):
        return scene.start()


def test_the_scene_skips_a_taken_port_and_stays_on_a_blocked_one():
    first = BROWSER_BLOCKED_PORTS[0]
    with _holding(first):  # taken, by us or by another explorer: either way the scene must go elsewhere
        scene = _quiet_start(ExplorerScene(ExplorerState()))
        try:
            assert scene.port != first and scene.port in BROWSER_BLOCKED_PORTS
        finally:
            scene.stop()


def test_a_given_port_that_is_taken_is_refused_not_moved():
    port = BROWSER_BLOCKED_PORTS[-1]
    with _holding(port):
        with pytest.raises(ViserPortError, match=str(port)):
            _quiet_start(ExplorerScene(ExplorerState(), port=port))


def _serve(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-m", "app", "serve", *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=120)


def test_serve_refuses_a_viser_port_browsers_would_open():
    r = _serve("--port", str(free_port()), "--viser-port", "8001")
    assert r.returncode == 2, r
    assert "--viser-port 8001" in r.stderr and "6665" in r.stderr and "Traceback" not in r.stderr


def test_serve_refuses_an_app_port_browsers_refuse():
    r = _serve("--port", "6667")
    assert r.returncode == 2 and "--port 6667" in r.stderr and "Traceback" not in r.stderr, r


def test_serve_refuses_a_given_viser_port_that_is_taken():
    port = BROWSER_BLOCKED_PORTS[-2]
    with _holding(port) as ours:
        if not ours:
            pytest.skip(f"port {port} is held by another process")
        r = _serve("--port", str(free_port()), "--viser-port", str(port))
    assert r.returncode == 2 and f"--viser-port {port}" in r.stderr and "in use" in r.stderr, r
