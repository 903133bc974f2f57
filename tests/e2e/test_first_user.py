"""A first-time user's first minute in real chromium (issue 25): each test reproduces one thing they met.

Typing is key by key (``keyboard.type``), clicks and reads go through the page; what the
server then holds is read from ``GET /api/scene``.
"""

from __future__ import annotations

import re
import time
import urllib.request

import pytest

from .helpers import MARKS, number_box, session_of, visible_text, wait, wait_session

pytestmark = MARKS


def _type_keys(page, box, text: str, finish: str) -> None:
    """Click ``box``, select its text and type ``text`` one key at a time, then press ``finish``."""
    box.click()
    box.press("Control+a")
    page.keyboard.type(text, delay=50)
    page.keyboard.press(finish)


@pytest.mark.parametrize(
    ("label", "field", "text", "finish"),
    [
        ("x forward [m]", "x", "0.3", "Enter"),
        ("x forward [m]", "x", "0.05", "Tab"),
        ("x forward [m]", "x", "-0.1", "Enter"),
        ("x forward [m]", "x", ".15", "Enter"),
        ("roll [rad]", "roll", "0.2", "Tab"),
    ],
)
def test_a_decimal_typed_into_a_box_showing_0_is_applied(page, server, label, field, text, finish):
    box = number_box(page, label)
    assert box.input_value() == "0"  # every foot-target box but height starts at 0
    _type_keys(page, box, text, finish)
    want = float(text)
    s = wait_session(server, page, lambda s: abs(s["requested"][field] - want) < 1e-9, f"{field} = {text}")
    assert s["requested"][field] == pytest.approx(want)
    wait(lambda: float(box.input_value()) == pytest.approx(want), f"the box showing {text}")


def test_a_decimal_typed_into_a_joint_box_after_stand_is_applied(page, server):
    page.locator("input.mantine-Select-input").filter(visible=True).first.click()
    page.get_by_role("option", name="Motors (joint space)").click()
    page.get_by_role("button", name="Stand (reset the pose)").click()
    box = number_box(page, "hip_yaw [rad]")
    wait(lambda: box.input_value() in ("0", "-0"), "hip_yaw at 0 after Stand")
    _type_keys(page, box, "0.2", "Enter")
    s = wait_session(server, page, lambda s: abs(s["q"][0] - 0.2) < 1e-9, "hip_yaw = 0.2")
    assert s["q"][0] == pytest.approx(0.2)
    time.sleep(0.5)
    assert float(box.input_value()) == pytest.approx(0.2)
    visible_text(page, "Joints [rad]").wait_for(timeout=10_000)
    assert session_of(server, page)["q"][0] == pytest.approx(0.2)


_TRIAL = re.compile(r"(\d+\.\d{3}) s ([✓✗])")


def _trial_line(page, leg: str) -> str:
    """The line of ``leg`` in the FAST tab's trial log ("DecARt trials ..."), or ''."""
    log = page.locator("p").filter(has_text=" trials").filter(visible=True)
    lines = [ln for text in log.all_inner_texts() for ln in text.split("\n")]
    return next((ln for ln in lines if ln.startswith(f"{leg} trials")), "")


def test_the_fast_trial_list_is_every_trial_of_the_search_with_the_bracket_marked(page, server):
    page.get_by_role("tab", name="FAST").click()
    page.get_by_role("button", name="Run FAST").click()
    visible_text(page, "FAST done").wait_for(timeout=120_000)
    s = session_of(server, page)
    for leg in ("DecARt", "DecARt-S"):
        result = s["fast"][leg]
        trials = sorted(result["trials"], key=lambda t: t["duration_s"])
        want = [(f"{t['duration_s']:.3f}", "✓" if t["passed"] else "✗") for t in trials]
        line = wait(lambda leg=leg, want=want: (t := _trial_line(page, leg)) and _TRIAL.findall(t) == want and t,
                    f"{leg}'s line listing its {len(want)} trials")
        fast = result["fast_s"]
        failing = max(t["duration_s"] for t in trials if not t["passed"] and t["duration_s"] < fast)
        assert f"[{fast:.3f} s ✓]" in line and f"[{failing:.3f} s ✗]" in line, line  # the final bracket
        assert line.count("[") == 2, line


def test_added_robots_stay_side_by_side_and_each_can_be_removed(page, server):
    from .test_fast_robot import _cell, _text_box, _upload

    files = {name: urllib.request.urlopen(server["base"] + url, timeout=10).read()
             for name, url in (("decart_s.urdf", "/api/urdf?serial=true"), ("decart.urdf", "/api/urdf"))}
    page.get_by_role("tab", name="FAST").click()
    page.get_by_text("Add a robot (URDF or MJCF)").click()
    add = page.get_by_role("button", name="Add as a column")
    for name, data in files.items():
        _upload(page, name, data)
        wait(lambda: _text_box(page, "Hip-pitch joint").input_value() == "leg_pitch", f"{name}'s guessed leg")
        for label, value in (("Foot frame", "foot"), ("Params", "resolution_s=0.01")):
            box = _text_box(page, label)
            box.click()
            box.press("Control+a")
            page.keyboard.type(value, delay=20)
            box.press("Tab")
        time.sleep(0.5)
        add.click()
        column = name.removesuffix(".urdf")
        wait(lambda column=column: _cell(page, column, "status") == "done", f"{column}'s FAST", 180)
    # both columns, beside DecARt and DecARt-S: the second upload did not replace the first
    for column in ("decart_s", "decart"):
        assert _cell(page, column, "FAST [s]") not in (None, "–"), column
    assert _cell(page, "DecARt", "FAST [s]") is not None and _cell(page, "DecARt-S", "FAST [s]") is not None
    page.locator("input.mantine-Select-input").filter(visible=True).last.click()  # "Robot to remove"
    page.get_by_role("option", name="decart_s", exact=True).click()
    page.get_by_role("button", name="Remove its column").click()
    wait(lambda: _cell(page, "decart_s", "FAST [s]") is None, "decart_s's column gone")
    assert _cell(page, "decart", "FAST [s]") not in (None, "–")
