"""Issue 25 item 9: after opening the printed ``?token=`` address, the token leaves the address bar."""

from __future__ import annotations

import threading
import time
import urllib.error
import urllib.request
from typing import Any

import pytest
import uvicorn

from app.main import create_app
from app.security import AccessPolicy

from .helpers import MARKS, free_port, wait

pytestmark = MARKS

TOKEN = "lab-token-3f9a"


def _public_server() -> tuple[uvicorn.Server, threading.Thread, str]:
    """An API-only server with a network bind's access policy (the token), listening on loopback."""
    port = free_port()
    app = create_app(scene=False, access=AccessPolicy.for_bind("0.0.0.0", token=TOKEN))
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    wait(lambda: server.started, "the token server to start", timeout_s=60)
    return server, thread, f"http://127.0.0.1:{port}"


def test_opening_the_printed_address_keeps_the_token_out_of_the_address_bar(browser: Any):
    server, thread, base = _public_server()
    pg = browser.new_page()
    try:
        pg.goto(f"{base}/?token={TOKEN}")
        pg.get_by_text("DecARt leg explorer").wait_for(timeout=15_000)
        assert TOKEN not in pg.url and "token" not in pg.url, pg.url
        assert pg.url == f"{base}/"
        # The page still works: its own requests carry the token in the cookie.
        assert pg.evaluate("fetch('/api/health').then(r => r.status)") == 200
        pg.goto(f"{base}/docs?token={TOKEN}")
        assert pg.url == f"{base}/docs"
        pg.get_by_text("/api/health").first.wait_for(timeout=15_000)  # Swagger UI read the schema
        # Without the token (no cookie) the server still refuses.
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(f"{base}/api/health", timeout=5)
        assert refused.value.code == 401
    finally:
        pg.close()
        server.should_exit = True
        deadline = time.monotonic() + 10
        while thread.is_alive() and time.monotonic() < deadline:
            time.sleep(0.1)
