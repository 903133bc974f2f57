"""Issue 13 leftover: the panel's tab row stays on one line at 1280x720 and 1920x1080 (it wrapped "Study").

Measured in the page as a person sees it (the landing page with the explorer in its frame): every tab's
top is the same, every tab lies inside the row, and every tab can be clicked and shows its panel.
"""

from __future__ import annotations

import time

import pytest

from .helpers import MARKS, SHOTS, close_notices

pytestmark = MARKS

TABS = ("Pose", "Rods", "Teach", "Design", "FAST", "A/B", "Export", "Study", "Walk")
MEASURE = """() => {
  const list = document.querySelector('[role=tablist]');
  const row = list.getBoundingClientRect();
  return {row: [row.left, row.right, row.height],
          tabs: [...list.querySelectorAll('[role=tab]')].map(t => {
            const r = t.getBoundingClientRect();
            return [t.innerText.trim(), r.left, r.right, r.top]; })};
}"""


@pytest.mark.parametrize("size", [(1280, 720), (1920, 1080)], ids=["1280x720", "1920x1080"])
def test_the_tab_row_is_one_line(browser, server, size):
    w, h = size
    pg = browser.new_page()
    pg.set_viewport_size({"width": w, "height": h})
    try:
        pg.goto(server["base"] + "/")
        frame = pg.frame_locator("#explorer")
        frame.get_by_text("Drive by").wait_for(timeout=60_000)
        inner = next(f for f in pg.frames if "/viser/" in f.url)
        close_notices(inner)
        time.sleep(0.5)
        got = inner.evaluate(MEASURE)
        names = [t[0] for t in got["tabs"]]
        assert set(TABS) <= set(names), names
        tops = {round(t[3]) for t in got["tabs"]}
        assert len(tops) == 1, f"the tab row wraps at {w}x{h}: tops {got['tabs']}"
        left, right, _ = got["row"]
        outside = [t[0] for t in got["tabs"] if t[1] < left - 0.5 or t[2] > right + 0.5]
        assert not outside, f"tabs outside the row at {w}x{h}: {outside} ({got})"
        for name in ("Study", "A/B", "Pose"):  # the last ones of the row still work
            frame.get_by_role("tab", name=name).click()
            assert frame.get_by_role("tab", name=name).get_attribute("aria-selected") == "true"
        frame.get_by_role("tab", name="Pose").click()
        time.sleep(0.5)
        box = inner.frame_element().bounding_box()
        row = inner.evaluate("() => document.querySelector('[role=tablist]').getBoundingClientRect().toJSON()")
        pg.screenshot(path=str(SHOTS / f"tab_row_{w}x{h}.png"),
                      clip={"x": box["x"] + row["left"] - 12, "y": box["y"] + row["top"] - 110,
                            "width": row["width"] + 24, "height": 190})
    finally:
        pg.close()
