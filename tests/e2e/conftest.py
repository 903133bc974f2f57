"""Browser-test fixtures: ``decart serve`` on free loopback ports, one headless chromium, a tab per test."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from typing import Any

import pytest

from .helpers import ARGS, CHROMIUM, REPO, close_notices, free_port, get_json, new_session, wait


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict]:
    """The explorer server: ``base`` (FastAPI), ``explorer`` (the app's page), ``viser_port`` (viser's own port).

    viser's own port is one browsers refuse to open (:mod:`app.viser_port`): the page is only ``explorer``.
    The server's output goes to a file, never to a pipe nobody reads: a pipe is read only when the start
    fails, and reading it then waits for the (still running) server to close it, i.e. forever.
    """
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"{CHROMIUM} is missing")
    port = free_port()
    log_path = tmp_path_factory.mktemp("server") / "serve.log"
    log = log_path.open("w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "app", "serve", "--host", "127.0.0.1", "--port", str(port)],
        stdout=log, stderr=subprocess.STDOUT, text=True, cwd=REPO,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + 120  # a busy machine imports Pinocchio, MuJoCo and viser slowly
        while True:
            try:
                health = get_json(base + "/api/health")
                break
            except OSError:
                if proc.poll() is not None or time.time() > deadline:
                    raise RuntimeError(f"decart serve did not start:\n{log_path.read_text()}") from None
                time.sleep(0.2)
        yield {"base": base, "explorer": base + "/viser/", "viser_port": health["viser_port"], "log": log_path,
               "pid": proc.pid}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


@pytest.fixture(scope="session")
def playwright() -> Iterator[Any]:
    """The session's one playwright driver (a second sync one cannot run beside it)."""
    playwright_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is not installed")
    with playwright_api.sync_playwright() as p:
        yield p


@pytest.fixture(scope="session")
def browser(playwright: Any, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """One persistent headless chromium context (Debian's chromium, never a downloaded one)."""
    ctx = playwright.chromium.launch_persistent_context(
        str(tmp_path_factory.mktemp("chromium")), executable_path=CHROMIUM, headless=True, args=ARGS,
        viewport={"width": 1280, "height": 720}, accept_downloads=True,  # the screenshots in docs/ are 1280x720
    )
    try:
        yield ctx
    finally:
        ctx.close()


def open_explorer(browser: Any, server: dict, url: str | None = None) -> Any:
    """A new tab on the 3D explorer (its own session), the software-WebGL notice closed."""
    before = {s["client_id"] for s in get_json(server["base"] + "/api/scene")["sessions"]}
    pg = browser.new_page()
    pg.goto(url or server["explorer"])
    pg.wait_for_selector("canvas", timeout=30_000)
    pg.get_by_text("Drive by").wait_for(timeout=30_000)
    wait(lambda: new_session(server, before) is not None, "the tab's explorer session")
    pg.session_id = new_session(server, before)
    close_notices(pg)
    return pg


@pytest.fixture()
def page(browser: Any, server: dict) -> Iterator[Any]:
    """A new tab on the explorer page the app serves (``/viser/``, with the input fix)."""
    pg = open_explorer(browser, server)
    yield pg
    pg.close()
