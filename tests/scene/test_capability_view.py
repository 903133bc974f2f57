"""The Capability folder's numbers table: the numbers of the poses drawn, computed off the session lock."""

from __future__ import annotations

import threading

import numpy as np

import app.scene.teach.panel as teach_module
from app.scene.target import Target
from app.scene.views.capability import summary
from decart_kin.capability import capability


def _views_on(tab) -> None:
    teach = tab.panels.teach
    teach.show_serial.value = True
    teach.cap_view.value = "Velocity ellipsoid"


def test_the_table_shows_capability_at_the_poses_drawn(tab, wait_for):
    s, teach = tab.session, tab.panels.teach
    _views_on(tab)
    s.set_target(Target(0.05, 0.0, 0.55, 0.0, 0.0, 0.0))
    wait_for(lambda: teach.cap_worker.idle and teach.cap_worker.shown > 0, what="the numbers table")
    with s.lock:
        q_d, q_s = s.q, teach.scene.serial.q
        shown = teach.cap_numbers.content
    assert q_s is not None
    want = summary({"decart": capability(s.design, np.array(q_d)),
                    "serial": capability(s.design, np.array(q_s), leg="serial")})
    assert shown == want and "push along the leg axis" in shown
    teach.cap_view.value = "None"
    wait_for(lambda: teach.cap_worker.idle and teach.cap_numbers.content == "", what="the table cleared")


def test_pose_updates_never_wait_for_the_table_and_a_stale_table_is_not_shown(tab, wait_for, monkeypatch):
    s, teach = tab.session, tab.panels.teach
    _views_on(tab)
    wait_for(lambda: teach.cap_worker.idle, what="the first table")
    entered, release = threading.Event(), threading.Event()
    real = teach_module.numbers_text

    def slow(*args):
        entered.set()
        release.wait(10)
        return real(*args)

    monkeypatch.setattr(teach_module, "numbers_text", slow)
    dropped = teach.cap_worker.dropped
    s.set_target(Target(0.0, 0.0, 0.6, 0.0, 0.0, 0.0))
    assert entered.wait(10), "the table's computation did not start"
    # the computation is running: a pose update must not wait for it (it would if the lock were held)
    done = threading.Event()
    threading.Thread(target=lambda: (s.set_target(Target(0.08, 0.0, 0.5, 0.0, 0.0, 0.0)), done.set()),
                     daemon=True).start()
    assert done.wait(10), "the pose update waited for the numbers table"
    release.set()
    wait_for(lambda: teach.cap_worker.idle and teach.cap_worker.dropped > dropped, what="the stale table dropped")
    wait_for(lambda: teach.cap_worker.idle, what="the table of the last pose")
    with s.lock:
        want = summary({"decart": capability(s.design, np.array(s.q)),
                        "serial": capability(s.design, np.array(teach.scene.serial.q), leg="serial")})
        assert teach.cap_numbers.content == want  # the last pose's numbers, never the first one's


def test_the_table_says_what_each_figure_means_and_the_clouds_have_a_legend(tab, wait_for):
    """"Fastest foot speed 22.6 m/s" was shown without a word of what it is; the two clouds had no legend (issue 25)."""
    from app.scene.theme import REACH_DECART_RGB, REACH_SERIAL_RGB

    teach = tab.panels.teach
    _views_on(tab)
    wait_for(lambda: teach.cap_worker.idle and teach.cap_worker.shown > 0, what="the numbers table")
    shown = teach.cap_numbers.content
    rows = [line.split("|")[1].strip() for line in shown.splitlines() if line.startswith("| ") and "---" not in line]
    assert "fastest foot speed [m/s]" in rows
    note = shown[shown.index("What the figures mean"):].lower()
    for term in ("fastest foot speed", "slowest direction", "push along the leg axis", "torque per n across",
                 "foot motion vs leg axis"):
        assert term in note, term  # every row of the table is explained under it
    assert "longest half-axis" in note and "speed limit" in note
    teach.cap_view.value = "Reachable foot region"
    wait_for(lambda: "Legend" in teach.cap_text.content, timeout_s=60, what="the region's legend")
    legend = teach.cap_text.content[teach.cap_text.content.index("Legend"):]
    assert REACH_DECART_RGB[2] > max(REACH_DECART_RGB[:2]) and "**blue** points, DecARt's" in legend
    assert REACH_SERIAL_RGB[0] > max(REACH_SERIAL_RGB[1:]) and "**orange** points, DecARt-S's" in legend
