"""Helpers of the browser tests: the server's view of a tab, waiting, finding viser's inputs."""

from __future__ import annotations

import json
import math
import os
import socket
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"
REPO = Path(__file__).resolve().parents[2]
SHOTS = REPO / "docs" / "screenshots"
ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync",
]
#: Marks for every browser test module.
MARKS = [
    pytest.mark.e2e,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} is missing (apt-get install -y chromium)"),
]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get_json(url: str) -> Any:
    """GET a JSON document."""
    with urllib.request.urlopen(url, timeout=5) as r:
        return json.loads(r.read())


def new_session(server: dict, before: set) -> int | None:
    """The client id of a tab that opened since ``before`` (a set of ids), if any."""
    ids = [s["client_id"] for s in get_json(server["base"] + "/api/scene")["sessions"] if s["client_id"] not in before]
    return ids[0] if ids else None


def session_of(server: dict, page: Any) -> dict:
    """The server's view of ``page``'s tab (``GET /api/scene``)."""
    return next(s for s in get_json(server["base"] + "/api/scene")["sessions"] if s["client_id"] == page.session_id)


def wait(fn: Callable[[], Any], what: str, timeout_s: float = 20.0, poll_s: float = 0.1) -> Any:
    """Poll ``fn`` every ``poll_s`` until it returns something true; fail naming ``what`` after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = fn()
        if value:
            return value
        time.sleep(poll_s)
    raise AssertionError(f"timed out waiting for {what}")


def wait_session(server: dict, page: Any, pred: Callable[[dict], Any], what: str, timeout_s: float = 20.0) -> dict:
    """Poll the server's view of this tab until ``pred(session)`` holds."""
    def check() -> dict | None:
        s = session_of(server, page)
        return s if pred(s) else None

    return wait(check, what, timeout_s)


def close_notices(pg: Any, timeout_s: float = 5.0) -> None:
    """Close viser's notifications (e.g. the software-WebGL notice) until none is left, for a clean screenshot.

    A notice can slide in after the first look (the WebGL check runs once the canvas draws), so this
    looks again until the page shows none (at most ``timeout_s``).
    """
    deadline = time.monotonic() + timeout_s
    time.sleep(0.5)
    while True:
        for b in pg.locator("button.mantine-Notification-closeButton, .mantine-Notification-root button").all():
            try:
                b.click(timeout=1000)
            except Exception:
                pass
        time.sleep(0.4)  # the close animation
        if not pg.locator(".mantine-Notification-root").filter(visible=True).count() or time.monotonic() > deadline:
            return


def number_box(pg: Any, label: str) -> Any:
    """The number box beside the viser slider labelled ``label`` (labels point at the slider's id)."""
    uid = pg.locator("label", has_text=label).first.get_attribute("for")
    row = pg.locator(f"[id='{uid}']").locator(
        "xpath=ancestor::*[.//input[contains(@class,'mantine-NumberInput-input')]][1]"
    )
    return row.locator("input.mantine-NumberInput-input").first


def slider_thumb(pg: Any, label: str) -> Any:
    """The thumb (role=slider, with aria-valuenow/min/max) of the viser slider labelled ``label``."""
    uid = pg.locator("label", has_text=label).first.get_attribute("for")
    return pg.locator(f"[id='{uid}']").locator("[role='slider']").first


def type_into(box: Any, text: str) -> None:
    """Select the box's text and type ``text`` key by key, as a person does (no Enter)."""
    box.click()
    box.press("Control+a")
    box.press_sequentially(text, delay=60)


def visible_text(pg: Any, text: str) -> Any:
    """The first visible element containing ``text``."""
    return pg.get_by_text(text).filter(visible=True).first


def canvas(pg: Any) -> bytes:
    """A screenshot of the 3D canvas."""
    return pg.locator("canvas").first.screenshot()


FOV_RAD = math.radians(75.0)  #: viser's default vertical field of view (the explorer keeps it)


def screen_point(world: Any, position: Any, look_at: Any, box: dict) -> tuple[float, float]:
    """Pixel of a world point [m] for a pinhole camera at ``position`` looking at ``look_at`` (z up).

    ``box`` is the canvas's bounding box (x, y, width, height) [px]; the field of view is :data:`FOV_RAD`.
    """
    p, la = np.asarray(position, float), np.asarray(look_at, float)
    f = (la - p) / np.linalg.norm(la - p)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    v = np.asarray(world, float) - p
    t = math.tan(FOV_RAD / 2)
    ndc = ((v @ r) / ((v @ f) * t * box["width"] / box["height"]), (v @ u) / ((v @ f) * t))
    return box["x"] + (ndc[0] + 1) / 2 * box["width"], box["y"] + (1 - ndc[1]) / 2 * box["height"]
