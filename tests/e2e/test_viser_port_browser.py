"""Issue 10 item 10 in real chromium: a foreign page cannot reach viser's own port; the explorer's relay works.

viser 1.1.1's websocket accepts any Origin and Host. The explorer puts it on a port browsers refuse
(:mod:`app.viser_port`). Here a page served under a foreign name (``evil.test``, resolved to 127.0.0.1 as a
DNS-rebinding attacker arranges) tries, from its own origin, ``about:blank`` and a ``data:`` page:

- the websocket to the explorer's real viser port: refused by the browser (``net::ERR_UNSAFE_PORT``);
- the same to a stock viser on an ordinary port (the situation before the fix): it opens; so the probe can tell;
- the relay ``/viser`` from that page: refused by the app (foreign Origin, or foreign Host when rebound).

And the explorer page (``/viser/``) still draws the scene through the relay.
"""

from __future__ import annotations

import contextlib
import io
import threading
import time
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest

from app.viser_port import BROWSER_BLOCKED_PORTS

from .conftest import open_explorer
from .helpers import ARGS, CHROMIUM, MARKS, SHOTS, free_port

pytestmark = MARKS

PROBE = """async ([url, proto]) => await new Promise(done => {
  let ws;
  try { ws = new WebSocket(url, proto); } catch (e) { done("throws " + e.name); return; }
  ws.onopen = () => { done("open"); ws.close(); };
  ws.onerror = () => done("refused");
  setTimeout(() => done("timeout"), 15000);
})"""
FETCH = """async (url) => { try { await fetch(url, {mode: "no-cors"}); return "fetched"; }
                          catch (e) { return "refused"; } }"""
ATTACKER_PAGE = b"<!doctype html><title>some other site</title><h1>Some other site</h1><pre id=log></pre>"


@contextlib.contextmanager
def _attacker_site() -> Iterator[int]:
    """A plain web page on a free loopback port (any page of any site would do)."""
    class Page(BaseHTTPRequestHandler):
        def do_GET(self) -> None:  # noqa: N802 (http.server's name)
            self.send_response(200)
            self.send_header("content-type", "text/html")
            self.end_headers()
            self.wfile.write(ATTACKER_PAGE)

        def log_message(self, *args: Any) -> None:
            pass

    httpd = ThreadingHTTPServer(("127.0.0.1", free_port()), Page)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        yield httpd.server_address[1]
    finally:
        httpd.shutdown()
        httpd.server_close()


@contextlib.contextmanager
def _stock_viser_on_an_ordinary_port() -> Iterator[int]:
    import viser

    with contextlib.redirect_stdout(io.StringIO()):
        v = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        yield v.get_port()
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            v.stop()


@pytest.fixture()
def rebinding_browser(playwright: Any, tmp_path) -> Iterator[Any]:
    """A chromium in which ``evil.test`` resolves to 127.0.0.1 (what a DNS-rebinding attacker arranges)."""
    ctx = playwright.chromium.launch_persistent_context(
        str(tmp_path / "chromium"), executable_path=CHROMIUM, headless=True,
        args=[*ARGS, "--host-resolver-rules=MAP evil.test 127.0.0.1"], viewport={"width": 900, "height": 560})
    try:
        yield ctx
    finally:
        ctx.close()


def _reason(console: list[str], url: str) -> str:
    """The browser's own words on why ``url`` failed (its console line), or "" when it said nothing."""
    said = [c for c in console if url.rstrip("/") + "/" in c or url in c
            or (url.startswith("http") and c.startswith("Failed to load resource"))]  # fetch names no URL
    return said[-1].rsplit(": ", 1)[-1] if said else ""


def test_a_foreign_page_cannot_open_viser_but_the_explorer_relay_works(rebinding_browser, server):
    import viser

    proto = f"viser-v{viser.__version__}"
    viser_port = server["viser_port"]
    app_port = int(server["base"].rsplit(":", 1)[1])
    assert viser_port in BROWSER_BLOCKED_PORTS
    with _attacker_site() as site, _stock_viser_on_an_ordinary_port() as stock:
        pg = rebinding_browser.new_page()
        console: list[str] = []
        pg.on("console", lambda m: console.append(m.text))
        lines: list[str] = []

        def probe(url: str) -> tuple[str, str]:
            console.clear()
            how = pg.evaluate(FETCH, url) if url.startswith("http") else pg.evaluate(PROBE, [url, proto])
            time.sleep(0.2)  # the console line arrives after the error event
            return how, _reason(console, url)

        for start in (f"http://evil.test:{site}/", "about:blank", "data:text/html,<title>data page</title>"):
            pg.goto(start)
            where = pg.evaluate("location.origin")
            got = {
                "viser's port": probe(f"ws://127.0.0.1:{viser_port}"),
                "viser's port via localhost": probe(f"ws://localhost:{viser_port}"),
                "viser's port, rebound name": probe(f"ws://evil.test:{viser_port}"),
                "viser's port over HTTP": probe(f"http://127.0.0.1:{viser_port}/"),
                "the relay /viser": probe(f"ws://127.0.0.1:{app_port}/viser"),
                "the relay, rebound name": probe(f"ws://evil.test:{app_port}/viser"),
                "control: stock viser, ordinary port": probe(f"ws://127.0.0.1:{stock}"),
            }
            lines.append(f"from {start.split(',')[0]} (origin {where}):")
            lines += [f"  {k:37s} {v[0]:8s} {v[1]}" for k, v in got.items()]
            for what in ("viser's port", "viser's port via localhost", "viser's port, rebound name",
                         "viser's port over HTTP"):
                # refused by the port rule every standards browser applies, not by a permission a user can grant
                assert got[what] == ("refused", "net::ERR_UNSAFE_PORT"), f"from {where}, {what}: {got[what]}"
            for what in ("the relay /viser", "the relay, rebound name"):
                assert got[what][0] == "refused", f"from {where}, {what}: {got[what]}"
            if where.startswith("http"):
                # the probe can tell: from this very page a websocket server on a port browsers open (what viser
                # listened on before) is hijacked; from about:blank/data: chromium's local-network-access check
                # (a permission prompt, chromium only) stops the control too
                assert got["control: stock viser, ordinary port"] == ("open", ""), f"from {where}: {got}"
                assert "403" in got["the relay /viser"][1] and "400" in got["the relay, rebound name"][1], got
        pg.goto(f"http://evil.test:{site}/")
        pg.evaluate("t => { document.getElementById('log').textContent = t; }", "\n".join(lines))
        pg.screenshot(path=str(SHOTS / "viser_port_refused.png"), full_page=True)
        pg.close()
    # the explorer's page reaches the same viser through the relay and draws the scene
    tab = open_explorer(rebinding_browser, server)
    try:
        assert tab.evaluate("location.port") == str(app_port)
        assert tab.locator("canvas").first.is_visible()
    finally:
        tab.close()
