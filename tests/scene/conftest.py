"""A tab's explorer on a real viser server (no browser): the session and the panels the server builds."""

from __future__ import annotations

import contextlib
import io
import time
from collections.abc import Callable, Iterator

import pytest

from app.scene.panels import Panels, build_panels
from app.scene.server import Tab
from app.scene.session import Session
from app.state import ExplorerState
from tests.e2e.helpers import free_port


@pytest.fixture()
def viser_server() -> Iterator:
    import viser

    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture()
def tab(viser_server) -> Iterator[Tab]:
    state = ExplorerState()
    session = Session(viser_server, state)
    panels: Panels = build_panels(session)
    try:
        yield Tab(session, panels)
    finally:
        session.close()
        state.jobs.shutdown()


def _wait_for(pred: Callable[[], object], timeout_s: float = 30.0, what: str = "the condition") -> None:
    deadline = time.time() + timeout_s
    while not pred():
        assert time.time() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


@pytest.fixture()
def wait_for() -> Callable[..., None]:
    """``wait_for(pred, timeout_s=30, what=...)``: poll ``pred`` until it is true (fails after the timeout)."""
    return _wait_for
