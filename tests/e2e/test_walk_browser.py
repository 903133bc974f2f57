"""The Walk tab in chromium: a person starts a walk, sees the biped advance, pushes it, reads the result, stops it.

The server's view of the tab (``GET /api/scene``, its ``walk`` object) is what the tab draws: the
torso position and simulated time of the newest frame, the push as the simulation saw it.
"""

from __future__ import annotations

import os
import time

import pytest

from .conftest import open_explorer
from .helpers import MARKS, SHOTS, close_notices, number_box, session_of, type_into, visible_text, wait, wait_session

pytestmark = [*MARKS, pytest.mark.slow]

START_TIMEOUT_S = 240.0  # a loaded 2-core machine: spawning the worker and building the biped take 10-60 s


def _close_notices(page) -> None:
    """Close viser's notices (the software-WebGL one) at once, by script: a click can miss a sliding notice."""
    close_notices(page, timeout_s=1.0)
    page.evaluate("() => document.querySelectorAll('.mantine-Notification-closeButton').forEach(b => b.click())")
    time.sleep(0.5)


def _walk(server, page) -> dict:
    return session_of(server, page)["walk"]


def _set_number(page, label: str, text: str) -> None:
    box = number_box(page, label)
    type_into(box, text)
    box.press("Enter")


def test_walk_tab_walks_is_pushed_and_stops(page, server):
    before = _walk_processes(server)  # spawned children of other tests (a Study tab's pool) are not this walk's
    page.get_by_role("tab", name="Walk").click()
    _set_number(page, "Walk length", "30")
    wait_session(server, page, lambda s: s["walk"] is not None, "the Walk tab's snapshot")
    page.get_by_role("button", name="Start walk").click()
    first = wait_session(server, page, lambda s: (s["walk"]["t_s"] or 0) > 0.6, "the first frames of the walk",
                         timeout_s=START_TIMEOUT_S)["walk"]
    mine = _walk_processes(server) - before
    assert mine, "the walk runs in a process of its own"
    # the biped advances: its torso moves forward in the simulation's frame
    moved = wait(lambda: (w := _walk(server, page))["torso_pos"][0] > first["torso_pos"][0] + 0.10 and w,
                 "the torso to advance 10 cm", timeout_s=180.0)
    assert moved["t_s"] > first["t_s"] and moved["state"] == "walking"
    visible_text(page, "torso x =").wait_for(timeout=10_000)  # the status line the person reads
    # push it forward (a small push) from the Push folder
    page.get_by_text("Push direction").first.wait_for()
    _set_number(page, "Push force", "40")
    page.get_by_role("button", name="Push", exact=True).click()
    pushed = wait(lambda: ((w := _walk(server, page))["push"] or {}).get("applied_s") is not None and w,
                  "the push to reach the simulation", timeout_s=60.0)
    p = pushed["push"]
    assert p["force_n"] == 40.0 and p["direction"] == "forward"
    # the push reached the simulation within 100 ms of simulated time of the click
    assert 0.0 <= p["applied_s"] - p["click_sim_s"] <= 0.1, p
    shot = _walk(server, page)["push"]["arrow_shown"]  # the push lasts 200 ms of simulated time: 1-2 s here
    if shot:
        _close_notices(page)
        page.screenshot(path=str(SHOTS / "walk.png"))
    result = wait(lambda: (_walk(server, page)["push"] or {}).get("outcome"), "the push's outcome", timeout_s=180.0)
    visible_text(page, "recovered" if result == "recovered" else "fell").wait_for(timeout=10_000)
    assert _walk(server, page)["push"]["arrow_frames"] > 0  # frames were drawn with the push's arrow
    if not shot:
        _close_notices(page)
        page.screenshot(path=str(SHOTS / "walk.png"))
    page.get_by_text("Speed: commanded").first.scroll_into_view_if_needed()
    page.screenshot(path=str(SHOTS / "walk_charts.png"))
    page.get_by_role("button", name="Stop walk").click()
    stopped = wait_session(server, page, lambda s: not s["walk"]["running"], "the walk to stop", timeout_s=30.0)
    assert stopped["walk"]["state"] in ("stopped", "fell", "finished")
    t_end = stopped["walk"]["t_s"]
    time.sleep(2.0)
    assert _walk(server, page)["t_s"] == t_end  # no frame after the stop
    # the worker is asked to stop, then killed after its 2 s grace: it is gone soon after, not at once
    wait(lambda: not (_walk_processes(server) & mine), "the walking process to end after Stop", timeout_s=30.0)


def _walk_processes(server) -> set[int]:
    """The server's spawned walking processes (children whose command line is multiprocessing's spawn)."""
    out = set()
    for task in os.listdir(f"/proc/{server['pid']}/task"):
        try:
            with open(f"/proc/{server['pid']}/task/{task}/children") as f:
                kids = [int(c) for c in f.read().split()]
        except OSError:
            continue
        for kid in kids:
            try:
                with open(f"/proc/{kid}/cmdline", "rb") as f:
                    cmd = f.read()
                with open(f"/proc/{kid}/stat") as f:
                    state = f.read().rsplit(")", 1)[1].split()[0]
            except OSError:
                continue
            if b"spawn_main" in cmd and state not in ("Z", "X"):
                out.add(kid)
    return out


def test_closing_the_tab_ends_its_walk_process(browser, server):
    before = _walk_processes(server)
    pg = open_explorer(browser, server)
    pg.get_by_role("tab", name="Walk").click()
    pg.get_by_role("button", name="Start walk").click()
    wait_session(server, pg, lambda s: s["walk"]["running"], "the walk to start")
    mine = wait(lambda: _walk_processes(server) - before, "the tab's walking process", timeout_s=30.0)
    pg.close()
    wait(lambda: not (_walk_processes(server) & mine), "the walking process to end with its tab", timeout_s=30.0)
