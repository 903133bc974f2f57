"""Issue 25 item 9, what a person meets at 1280x720: the Rods tab fits without scrolling; no tooltip over a slider."""

from __future__ import annotations

import time
from typing import Any

from .helpers import MARKS, SHOTS, close_notices

pytestmark = MARKS

_TOOLTIPS = """() => [...document.querySelectorAll('[role=tooltip]')].filter(e => e.getClientRects().length)
    .map(e => { const r = e.getBoundingClientRect(); return {text: e.innerText, left: r.left, top: r.top,
                right: r.right, bottom: r.bottom}; })"""
_SLIDERS = """() => [...document.querySelectorAll('.mantine-Slider-root')].filter(e => e.offsetParent)
    .map(e => { const r = e.getBoundingClientRect(); return {left: r.left, top: r.top, right: r.right,
                bottom: r.bottom}; })"""


def _overlaps(a: dict, b: dict) -> bool:
    return a["left"] < b["right"] and b["left"] < a["right"] and a["top"] < b["bottom"] and b["top"] < a["bottom"]


def _small(page: Any) -> Any:
    page.set_viewport_size({"width": 1280, "height": 720})
    time.sleep(0.8)
    close_notices(page)
    return page


def test_the_rods_tab_fits_the_panel_at_1280x720(page):
    """The Rods table, its notes and the motor angles are all in view: the panel scrolled to show them."""
    pg = _small(page)
    pg.get_by_role("tab", name="Rods").click()
    last_row = pg.get_by_role("cell", name="pushrod_b", exact=True)
    last_row.wait_for(timeout=20_000)
    time.sleep(0.8)
    panel = pg.evaluate("""() => [...document.querySelectorAll('.mantine-ScrollArea-viewport')]
        .filter(e => e.offsetParent && e.querySelector('table'))
        .map(e => ({scroll: e.scrollHeight, client: e.clientHeight, bottom: e.getBoundingClientRect().bottom}))""")
    assert panel, "the Rods table's panel"
    assert all(p["scroll"] <= p["client"] + 1 for p in panel), f"the Rods tab scrolls: {panel}"
    angles = pg.get_by_text("Ankle motors [rad]").filter(visible=True).first.bounding_box()
    assert angles is not None and angles["y"] + angles["height"] <= min(p["bottom"] for p in panel) + 1
    pg.screenshot(path=str(SHOTS / "rods.png"))


def test_no_tooltip_covers_a_slider_when_pointing_at_the_named_poses(page):
    """Resting on a named pose ('Stretched') showed its hint over the knee slider above it (Rods and Pose tabs)."""
    pg = _small(page)
    checked = 0
    for tab in ("Rods", "Pose"):
        pg.get_by_role("tab", name=tab).click()
        time.sleep(0.8)
        for name in ("Stretched", "Half-sitting", "Crouched"):
            button = pg.get_by_role("button", name=name, exact=True).filter(visible=True).first
            button.hover()
            time.sleep(1.0)  # Mantine opens a tooltip after a short delay
            sliders = pg.evaluate(_SLIDERS)
            assert sliders, f"the {tab} tab's sliders"
            covering = [(t["text"], s) for t in pg.evaluate(_TOOLTIPS) for s in sliders if _overlaps(t, s)]
            assert covering == [], f"{tab} tab, pointing at {name!r}: a tooltip covers a slider {covering}"
            checked += 1
            pg.mouse.move(20, 700)
            time.sleep(0.3)
    assert checked == 6
