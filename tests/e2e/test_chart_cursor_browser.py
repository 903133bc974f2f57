"""Issue 25, charts that explain themselves: a time cursor that follows the scrubber; legends that name line styles."""

from __future__ import annotations

import io
import time

import numpy as np
from PIL import Image

from app.scene.theme import CURSOR_STROKE

from .helpers import MARKS, SHOTS, close_notices, number_box, visible_text, wait

pytestmark = MARKS

_ORANGE = np.array([int(CURSOR_STROKE[i:i + 2], 16) for i in (1, 3, 5)])


def _cursor_x(page) -> float | None:
    """Mean column [px] of the time cursor's orange pixels in the visible chart, None without any."""
    chart = page.locator(".uplot canvas").filter(visible=True).first
    chart.scroll_into_view_if_needed()
    img = np.asarray(Image.open(io.BytesIO(chart.screenshot())).convert("RGB")).astype(int)
    near = np.abs(img - _ORANGE).sum(axis=2) < 60
    cols = np.nonzero(near.sum(axis=0) >= 8)[0]  # the spike: many orange pixels in a few columns
    return float(cols.mean()) if cols.size else None


def test_the_time_cursor_follows_the_scrubber_and_the_legend_names_line_styles(page, server):
    page.set_viewport_size({"width": 1280, "height": 720})
    page.get_by_role("tab", name="Teach").click(timeout=120_000)
    visible_text(page, "Lesson: why the DecARt leg is telescopic").wait_for(timeout=30_000)
    page.get_by_role("button", name="Start").click(timeout=60_000)
    for _ in range(4):
        page.get_by_role("button", name="Next").click(timeout=60_000)
    visible_text(page, "Step 5 of 7").wait_for(timeout=20_000)
    legend = page.locator(".u-legend").filter(visible=True).first
    legend.wait_for(timeout=20_000)
    text = legend.inner_text()
    assert "DecARt-S" in text and "╌╌ dashed" in text and "── solid" in text and "now (playhead)" in text, text
    page.get_by_role("button", name="Play / pause").first.click()  # pause
    time.sleep(1.0)
    box = number_box(page, "Time [s]")

    def typed(t: str) -> bool:  # the pause reaches the server after a moment: type again until the box keeps it
        box.fill(t)
        box.press("Enter")
        time.sleep(0.8)
        return box.input_value() == t

    def settled() -> float | None:  # the chart redrawn for the time typed: two reads agree
        a = _cursor_x(page)
        time.sleep(0.5)
        b = _cursor_x(page)
        return a if a is not None and a == b else None

    xs = []
    for t in ("0.2", "1.2"):
        wait(lambda t=t: typed(t), f"the scrubber to keep {t} s", timeout_s=30)
        xs.append(wait(settled, f"the cursor at t = {t} s", timeout_s=30))
    assert xs[1] > xs[0] + 20  # later time, further right
    close_notices(page)
    page.locator(".uplot").filter(visible=True).first.scroll_into_view_if_needed()
    page.screenshot(path=str(SHOTS / "lesson_chart_cursor.png"))
