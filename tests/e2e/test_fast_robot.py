"""FAST tab in chromium: upload a robot (the DecARt-S URDF the app exports), see its column; a bad file is refused."""

from __future__ import annotations

import time
import urllib.request
from typing import Any

from .helpers import MARKS, SHOTS, close_notices, type_into, wait

pytestmark = MARKS

BAD = b'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY big "x">]>\n<robot name="bad"><link name="a"/></robot>\n'


def _text_box(pg: Any, label: str) -> Any:
    """The text input of the viser field labelled ``label``."""
    lab = pg.locator("label").filter(has_text=label).filter(visible=True).first
    return lab.locator("xpath=ancestor::*[.//input[not(@type='file')]][1]").locator(
        "input:not([type='file'])").first


def _upload(pg: Any, name: str, data: bytes) -> None:
    """Click the upload button and pick a file in the chooser, as a person does."""
    with pg.expect_file_chooser(timeout=20_000) as chooser:
        pg.get_by_role("button", name="Upload URDF / MJCF").click()
    chooser.value.set_files(files=[{"name": name, "mimeType": "application/xml", "buffer": data}])


def _cell(pg: Any, column: str, row: str) -> str | None:
    """The text of the visible results table's cell in ``row`` (first column) under header ``column``."""
    return pg.evaluate("""([column, row]) => {
        for (const t of document.querySelectorAll('table')) {
            if (!t.offsetParent) continue;
            const head = [...t.querySelectorAll('tr')][0];
            if (!head) continue;
            const cols = [...head.children].map(c => c.innerText.trim());
            const i = cols.indexOf(column);
            if (i < 0) continue;
            for (const tr of t.querySelectorAll('tr')) {
                const cells = [...tr.children].map(c => c.innerText.trim());
                if (cells[0] === row) return cells[i];
            }
        }
        return null; }""", [column, row])


def test_upload_a_robot_and_see_its_row(page, server):
    urdf = urllib.request.urlopen(server["base"] + "/api/urdf?serial=true", timeout=10).read()
    page.get_by_role("tab", name="FAST").click()
    page.get_by_text("Add a robot (URDF or MJCF)").click()  # open the folder
    # a bad file: refused, saying why
    _upload(page, "bad.urdf", BAD)
    refusal = page.locator("p").filter(has_text="Refused").filter(visible=True).first
    refusal.wait_for(timeout=20_000)
    assert "file:" in refusal.inner_text() and "DOCTYPE" in refusal.inner_text()
    refusal.scroll_into_view_if_needed()
    time.sleep(0.5)
    page.screenshot(path=str(SHOTS / "fast_robot_refused.png"))
    # the app's own DecARt-S URDF: the leg is guessed from its names
    _upload(page, "decart_s.urdf", urdf)
    wait(lambda: _text_box(page, "Hip-pitch joint").input_value() == "leg_pitch", "the guessed hip pitch")
    assert _text_box(page, "Knee joint").input_value() == "knee"
    assert "leg_pitch" in _text_box(page, "Leg joints").input_value()
    # a wrong foot frame is refused naming the field
    foot = _text_box(page, "Foot frame")
    type_into(foot, "toe")
    foot.press("Tab")
    time.sleep(0.5)
    page.get_by_role("button", name="Add as a column").click()
    page.locator("p").filter(has_text="foot frame:").filter(has_text="'toe'").filter(visible=True).first.wait_for(
        timeout=20_000)
    type_into(foot, "foot")
    foot.press("Tab")
    params = _text_box(page, "Params")
    type_into(params, "resolution_s=0.005")
    params.press("Tab")
    time.sleep(0.5)
    page.get_by_role("button", name="Add as a column").click()
    wait(lambda: _cell(page, "decart_s", "FAST [s]") not in (None, "–"), "the robot's FAST in the table", 120)
    fast = float(_cell(page, "decart_s", "FAST [s]") or "nan")
    assert 0.05 < fast < 2.0
    wait(lambda: _cell(page, "decart_s", "status") == "done", "the robot's status")
    assert _cell(page, "DecARt", "FAST [s]") is not None  # beside DecARt and DecARt-S
    added = page.locator("p").filter(has_text="added: FAST").filter(visible=True).first
    added.wait_for(timeout=10_000)
    assert f"{fast:.3f}" in added.inner_text()
    close_notices(page)
    page.locator("table").filter(has_text="decart_s").filter(visible=True).first.scroll_into_view_if_needed()
    time.sleep(0.5)
    page.screenshot(path=str(SHOTS / "fast_robot.png"))
