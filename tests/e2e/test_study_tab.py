"""The Study tab in chromium: a person types the grid, runs it, reads the table, loads a point."""

from __future__ import annotations

import pytest

from .helpers import MARKS, SHOTS, close_notices, visible_text

pytestmark = MARKS


def _box(page, label: str):
    uid = page.locator("label", has_text=label).first.get_attribute("for")
    return page.locator(f"[id='{uid}']")


def _type(page, label: str, text: str) -> None:
    box = _box(page, label)
    box.click()
    box.press("Control+a")
    box.press_sequentially(text, delay=40)
    box.press("Enter")


@pytest.mark.slow
def test_study_tab_runs_a_grid_and_loads_a_point(page, server):
    page.get_by_role("tab", name="Study").click()
    _type(page, "x points", "2")
    _type(page, "x to", "200")
    _type(page, "y points", "1")
    page.get_by_role("button", name="Run study").click()
    visible_text(page, "Done: 2 points").wait_for(timeout=240_000)
    # The table the person reads: two rows with both FAST values and the ratio.
    table = visible_text(page, "DecARt-S [s]").locator("xpath=ancestor::table[1]")
    rows = table.locator("tbody tr")
    assert rows.count() == 2
    cells = rows.nth(1).locator("td").all_inner_texts()
    assert cells[0] == "1" and cells[2] == "200" and float(cells[3]) > 0 and float(cells[5]) >= 1.0
    close_notices(page)
    page.screenshot(path=str(SHOTS / "study_tab.png"), full_page=False)
    _type(page, "point #", "1")
    page.get_by_role("button", name="Load point into this tab").click()
    visible_text(page, "Loaded point #1").wait_for(timeout=20_000)
    assert "leg_pitch_motor.effort = 200" in visible_text(page, "Loaded point #1").inner_text()


@pytest.mark.slow
def test_study_tab_refuses_a_range_outside_the_key_and_names_it(page, server):
    # (the number boxes themselves clamp the point counts to 1..8, so 64 points is the most one can ask)
    page.get_by_role("tab", name="Study").click()
    _type(page, "x from", "-5")
    page.get_by_role("button", name="Run study").click()
    visible_text(page, "valid range of leg_pitch_motor.effort [0.1, 5000]").wait_for(timeout=20_000)
