"""The designer's workflow in real chromium (issue 13): inputs that behave, refusals that help, offline docs.

Each test reproduces a defect a new user met and checks what a person sees and what
the server then holds (``GET /api/scene``).
"""

from __future__ import annotations

import time
import urllib.parse
import urllib.request

from .conftest import open_explorer
from .helpers import (
    MARKS,
    SHOTS,
    canvas,
    close_notices,
    get_json,
    number_box,
    session_of,
    slider_thumb,
    type_into,
    visible_text,
    wait,
    wait_session,
)

pytestmark = MARKS


def test_number_box_applies_a_typed_value_once_on_enter_or_blur(page, server):
    page.get_by_role("tab", name="Design").click()
    before = session_of(server, page)
    box = number_box(page, "thigh_length [m]")
    type_into(box, "0.35")  # key by key: 0, 0., 0.3, 0.35
    time.sleep(1.0)
    mid = session_of(server, page)
    assert mid["design_changes"] == before["design_changes"]  # nothing applied while typing
    box.press("Enter")
    s = wait_session(server, page, lambda s: s["design_changes"] > before["design_changes"], "the typed value")
    time.sleep(0.8)  # a second application would show by now
    s = session_of(server, page)
    assert s["design_values"]["thigh_length"] == 0.35 and s["design_changes"] == before["design_changes"] + 1
    assert box.input_value() == "0.35"
    # blur applies too: 120 typed into the effort box, then Tab
    effort = number_box(page, "leg_pitch_motor.effort [N·m]")
    type_into(effort, "120")  # 1, 12, 120: each would have been applied
    time.sleep(0.5)
    assert session_of(server, page)["design_changes"] == s["design_changes"]
    effort.press("Tab")
    s2 = wait_session(server, page, lambda x: x["design_values"]["leg_pitch_motor.effort"] == 120.0, "effort 120")
    time.sleep(0.8)
    s2 = session_of(server, page)
    assert s2["design_changes"] == s["design_changes"] + 1 and effort.input_value() == "120"


def test_a_valid_typed_value_is_shown_on_its_slider(page, server):
    page.get_by_role("tab", name="Design").click()
    thumb = slider_thumb(page, "thigh_length [m]")
    assert float(thumb.get_attribute("aria-valuemax")) == 1.0  # the valid range, not a narrower one
    box = number_box(page, "thigh_length [m]")
    type_into(box, "0.9")
    box.press("Enter")
    wait_session(server, page, lambda s: s["design_values"]["thigh_length"] == 0.9, "thigh_length 0.9")
    wait(lambda: thumb.get_attribute("aria-valuenow") == "0.9", "the slider at 0.9 (not pinned at its end)")


def test_joint_mode_clamps_an_out_of_range_joint_and_says_so(page, server):
    page.get_by_text("Drive by").wait_for()
    page.locator("select, [role='combobox'], input.mantine-Select-input").filter(visible=True).first.click()
    page.get_by_role("option", name="Motors (joint space)").click()
    box = number_box(page, "ankle_pitch [rad]")
    type_into(box, "-2.0")
    box.press("Enter")
    s = wait_session(server, page, lambda s: s["clamped"] == ["ankle_pitch"], "the clamped joint")
    lower = s["q"][5]
    assert lower > -2.0 and not s["reachable"] and "outside its range" in s["message"]
    visible_text(page, "Clamped to the joint range").wait_for(timeout=10_000)
    wait(lambda: abs(float(box.input_value()) - lower) < 1e-3, "the box showing the clamped angle")


def test_a_refusal_names_the_field_its_bound_and_keeps_the_details_folded(page, server):
    page.get_by_role("tab", name="Design").click()
    before = session_of(server, page)
    box = number_box(page, "knee_link_length [m]")
    type_into(box, "0")
    box.press("Enter")
    s = wait_session(server, page, lambda s: s["refusals"] > before["refusals"], "the refusal")
    assert s["design_digest"] == before["design_digest"]
    msg = page.locator("p").filter(has_text="Refused; the design is unchanged").filter(visible=True).first
    msg.wait_for(timeout=10_000)
    visible_text(page, "Keep knee_link_length ≥").wait_for(timeout=60_000)
    text = msg.inner_text()
    assert "knee_link_length = 0 m" in text and "valid range [0, 0.5] m" in text
    pops = page.locator(".mantine-Notification-root").all_inner_texts()  # no pop-ups: one place in the panel
    assert not [t for t in pops if "knee_link_length" in t or "efused" in t], pops
    box_ = msg.bounding_box()
    assert box_ and box_["width"] > 100  # shown whole in the panel, not cut off
    page.get_by_text("Details of the last refusal").click()
    visible_text(page, "rods.knee_front_phase").wait_for(timeout=10_000)
    page.screenshot(path=str(SHOTS / "refusal.png"))
    # the rod keys the refusal names are editable in their own folder
    page.get_by_text("Advanced: ankle rods (rods.*)").click()
    phase = number_box(page, "rods.knee_front_phase [rad]")
    target = round(float(phase.input_value()) + 0.01, 3)
    type_into(phase, f"{target:.3f}")
    phase.press("Enter")
    wait_session(server, page, lambda s: abs(s["design_values"]["rods.knee_front_phase"] - target) < 1e-12,
                 "the rod key applied")


def test_downloads_carry_the_digest_and_the_header_names_the_servers_design(page, server, browser, tmp_path):
    page.get_by_role("tab", name="Design").click()
    box = number_box(page, "thigh_length [m]")
    type_into(box, "0.35")
    box.press("Enter")
    s = wait_session(server, page, lambda s: s["design_values"]["thigh_length"] == 0.35, "thigh_length 0.35")
    page.get_by_role("tab", name="Export").click()
    visible_text(page, "the design shown in this tab").wait_for()
    with page.expect_download(timeout=20_000) as dl:
        page.get_by_role("button", name="Download URDF (DecARt)").click()
    assert s["design_digest"][:8] in dl.value.suggested_filename
    path = tmp_path / "tab.urdf"
    dl.value.save_as(path)
    req = urllib.request.Request(server["base"] + "/api/urdf", data=b'{"values": {"thigh_length": 0.35}}',
                                 headers={"content-type": "application/json"}, method="POST")
    with urllib.request.urlopen(req, timeout=10) as r:
        assert path.read_bytes() == r.read()  # the tab's design, not the server's
    # the header's links are the server's design, and say so
    landing = browser.new_page()
    try:
        landing.goto(server["base"] + "/")
        header = landing.locator("header")
        assert "Server's design:" in header.inner_text()
        digest = get_json(server["base"] + "/api/health")["design_digest"]
        with landing.expect_download(timeout=20_000) as dl2:
            header.get_by_text("URDF (DecARt)", exact=True).click()
        assert digest[:8] in dl2.value.suggested_filename and digest != s["design_digest"]
    finally:
        landing.close()


def test_docs_render_with_every_outside_request_blocked(browser, server):
    pg = browser.new_page()
    outside: list[str] = []

    def only_loopback(route):
        host = urllib.parse.urlsplit(route.request.url).hostname
        if host in ("127.0.0.1", "localhost"):
            route.continue_()
        else:
            outside.append(route.request.url)
            route.abort()

    try:
        pg.route("**/*", only_loopback)
        pg.goto(server["base"] + "/docs")
        pg.locator(".opblock").first.wait_for(timeout=30_000)
        assert pg.locator(".opblock").count() >= 10
        assert pg.get_by_text("/api/ik", exact=True).count() >= 1
        assert outside == [], outside
    finally:
        pg.close()


def _wrapped_cells(frame) -> list[str]:
    """Text of table cells (and header links) that wrap onto more than one line."""
    return frame.evaluate("""() => {
        const lines = el => { const r = document.createRange(); r.selectNodeContents(el);
            return new Set([...r.getClientRects()].map(x => Math.round(x.top))).size; };
        return [...document.querySelectorAll('td, th')].filter(c => c.offsetParent && lines(c) > 1)
            .map(c => c.innerText);
    }""")


def _overflowing_tables(frame) -> list[int]:
    return frame.evaluate("""() => [...document.querySelectorAll('table')].filter(t => t.offsetParent)
        .filter(t => t.scrollWidth > t.parentElement.clientWidth + 1).map(t => t.scrollWidth)""")


def test_layout_fits_1280x720_and_1920x1080(browser, server):
    for w, h in ((1280, 720), (1920, 1080)):
        pg = browser.new_page()
        pg.set_viewport_size({"width": w, "height": h})
        try:
            pg.goto(server["base"] + "/")
            mids = pg.evaluate("""() => [...document.querySelectorAll('header > *')]
                .filter(e => e.offsetParent && e.innerText.trim())
                .map(e => { const r = e.getBoundingClientRect(); return (r.top + r.bottom) / 2; })""")
            assert max(mids) - min(mids) < 4, f"the header wraps at {w}x{h}: item centres {mids}"
            assert pg.locator("header").bounding_box()["height"] < 40
            assert pg.evaluate("document.documentElement.scrollWidth <= innerWidth")
            frame = pg.frame_locator("#explorer")
            frame.get_by_text("Drive by").wait_for(timeout=60_000)
            inner = next(f for f in pg.frames if "/viser/" in f.url)
            close_notices(inner)
            for tab in ("Rods", "FAST", "Pose"):
                frame.get_by_role("tab", name=tab).click()
                time.sleep(0.8)
                assert _overflowing_tables(inner) == [], f"{tab} tab at {w}x{h}: a table scrolls sideways"
                assert _wrapped_cells(inner) == [], f"{tab} tab at {w}x{h}: cells wrap"
            pg.screenshot(path=str(SHOTS / f"layout_{w}x{h}.png"))
        finally:
            pg.close()


def test_the_app_page_is_the_one_with_the_input_fix(browser, server):
    """The explorer page the app serves loads the input script (the only client page a browser can open)."""
    pg = open_explorer(browser, server)
    try:
        assert pg.evaluate("window.__decartCommitInputs === true")
    finally:
        pg.close()


def test_the_fast_chart_explains_the_limit_for_both_legs(page, server):
    page.get_by_role("tab", name="FAST").click()
    page.get_by_role("button", name="Run FAST").click()
    visible_text(page, "FAST done").wait_for(timeout=120_000)
    s = session_of(server, page)
    lim = s["fast"]["DecARt"]["limiting"]
    visible_text(page, "Why FAST stops here").wait_for(timeout=10_000)
    note = page.locator("p").filter(has_text="Solid: the fastest passing trial").filter(visible=True).first
    note.wait_for(timeout=20_000)
    assert f"{lim['kind']} of {lim['joint']}" in note.inner_text()
    wait(lambda: page.locator(".uplot").filter(visible=True).count() >= 3, "three charts")
    legend = " ".join(page.locator(".uplot").filter(visible=True).all_inner_texts())
    assert " pass" in legend and " fail" in legend and "saturated" in legend
    time.sleep(0.8)
    page.locator(".uplot").filter(visible=True).first.scroll_into_view_if_needed()
    page.screenshot(path=str(SHOTS / "fast_chart.png"))
    # DecARt-S too
    page.get_by_text("Chart of").wait_for()
    page.locator("input.mantine-Select-input").filter(visible=True).last.click()
    page.get_by_role("option", name="DecARt-S").click()
    page.locator("p").filter(has_text="DecARt-S").filter(has_text="Solid:").filter(visible=True).first.wait_for(
        timeout=20_000)
    wait(lambda: "DecARt-S:" in " ".join(page.locator(".uplot").filter(visible=True).all_inner_texts()),
         "the DecARt-S charts")


def test_pin_as_a_then_change_shows_a_ghost_and_compares_a_and_b(page, server):
    a = session_of(server, page)["design_digest"]
    page.get_by_role("tab", name="A/B").click()
    page.get_by_role("button", name="Pin as A").click()
    visible_text(page, f"Pinned A = design {a[:8]}").wait_for(timeout=20_000)
    before = canvas(page)
    page.get_by_role("tab", name="Design").click()
    box = number_box(page, "thigh_length [m]")
    type_into(box, "0.38")
    box.press("Enter")
    s = wait_session(server, page, lambda s: s["design_values"]["thigh_length"] == 0.38, "B")
    b = s["design_digest"]
    page.get_by_role("tab", name="A/B").click()
    table = page.locator("table").filter(has_text="A (pinned)").filter(visible=True).first
    table.wait_for(timeout=20_000)
    wait(lambda: "…" not in table.inner_text() and "–" not in table.inner_text().split("reach")[0],
         "FAST of A and B in the table", timeout_s=120)
    text = table.inner_text()
    assert a[:8] in text and b[:8] in text
    assert canvas(page) != before  # B's leg and A's ghost differ from A alone
    close_notices(page)
    page.screenshot(path=str(SHOTS / "ab.png"))
    with page.expect_download(timeout=20_000) as dl:
        page.get_by_role("button", name="Download A: design file (.toml)").click()
    assert a[:8] in dl.value.suggested_filename
