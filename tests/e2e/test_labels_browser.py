"""The Teach tab's part labels in real chromium, for the shipped design and a 0.9 m reach one, in the camera presets.

A person opens Teach, picks each camera preset (DecARt-S beside or not), then types a longer thigh into the Design
tab and looks again. Keeps four of the pictures as ``docs/screenshots/labels_<design>_<view>.png`` (the others go to
the test's temporary folder; look at them: the texts must not meet).
"""

from __future__ import annotations

import time

from .helpers import MARKS, SHOTS, close_notices, number_box, session_of, type_into, visible_text, wait_session

pytestmark = MARKS

#: The pictures kept in docs/screenshots.
KEPT = ("labels_default_three_quarter", "labels_default_side_serial", "labels_reach_0.9m_three_quarter",
        "labels_reach_0.9m_side")
TEXTS = ("leg-pitch motor (swing)", "leg-length motor", "leg-length joint", "ankle motor A", "ankle motor B",
         "geared knee (two meshing gears)", "4-bar: parallel link", "leg axis (hip-pitch axis to ankle)",
         "ankle path (length motor only)", "ankle: roll then pitch", "hip: yaw, roll and pitch axes meet")


def _shots(page, server, design: str, tmp) -> None:
    page.get_by_role("tab", name="Teach").click(timeout=120_000)
    visible_text(page, "Lesson: why the DecARt leg is telescopic").wait_for(timeout=30_000)
    scene = page.get_by_text("Scene", exact=True).first
    if not page.get_by_role("button", name="Side (sagittal)").is_visible():
        scene.click(timeout=60_000)
    s = wait_session(server, page, lambda s: len(s["teach"]["labels"]) >= len(TEXTS), "the labels shown")
    assert set(TEXTS) <= set(s["teach"]["labels"])
    for button, view in (("Three-quarter", "three_quarter"), ("Side (sagittal)", "side"), ("Front", "front")):
        page.get_by_role("button", name=button).click(timeout=60_000)
        time.sleep(1.5)  # the camera moves
        close_notices(page)
        serial = "_serial" if session_of(server, page)["teach"]["serial_shown"] else ""
        name = f"labels_{design}_{view}{serial}"
        page.screenshot(path=str((SHOTS if name in KEPT else tmp) / f"{name}.png"))


def test_labels_read_in_every_preset_for_the_shipped_and_a_long_leg(page, server, tmp_path):
    SHOTS.mkdir(parents=True, exist_ok=True)
    _shots(page, server, "default", tmp_path)
    page.get_by_text("Show DecARt-S beside (same sole target)").click(timeout=60_000)
    wait_session(server, page, lambda s: s["teach"]["serial_shown"], "DecARt-S beside")
    _shots(page, server, "default", tmp_path)
    page.get_by_role("tab", name="Design").click(timeout=60_000)
    before = session_of(server, page)["design_changes"]
    box = number_box(page, "thigh_length [m]")
    type_into(box, "0.38")  # l1 + l3 + 2 l2 = 0.06 + 0.08 + 0.76: a 0.9 m reach
    box.press("Enter")
    s = wait_session(server, page, lambda s: s["design_changes"] > before, "the 0.9 m reach design")
    assert s["design_values"]["thigh_length"] == 0.38
    _shots(page, server, "reach_0.9m", tmp_path)
    page.get_by_text("Show DecARt-S beside (same sole target)").click(timeout=60_000)
    wait_session(server, page, lambda s: not s["teach"]["serial_shown"], "DecARt-S gone")
    _shots(page, server, "reach_0.9m", tmp_path)
