"""The Teach tab's guided lesson in real headless chromium: walk every step, read labels, named poses, scrub.

Fixtures from ``conftest.py`` (one server, one chromium, a tab per test). Saves one screenshot per lesson
step (``docs/screenshots/lesson_<n>_<key>.png``, the README's and ``docs/teach.md``'s pictures)
and one of the capability view. No latency assertions.
"""

from __future__ import annotations

import time

from app.scene.teach.clips import build_clip
from app.scene.teach.steps import STEPS, screenshot_name
from decart_kin.design import default_design
from decart_kin.poses import named_poses

from .helpers import MARKS, SHOTS, canvas, close_notices, number_box, session_of, visible_text, wait, wait_session

pytestmark = MARKS


def _teach(page) -> None:
    page.get_by_role("tab", name="Teach").click(timeout=120_000)  # software WebGL on a busy machine: be patient
    visible_text(page, "Lesson: why the DecARt leg is telescopic").wait_for(timeout=30_000)


def test_walk_every_lesson_step_with_screenshots(page, server):
    _teach(page)
    SHOTS.mkdir(parents=True, exist_ok=True)
    before = canvas(page)
    for n, step in enumerate(STEPS, start=1):
        page.get_by_role("button", name="Start" if n == 1 else "Next").click(timeout=60_000)
        visible_text(page, f"Step {n} of {len(STEPS)}: {step.title}").wait_for(timeout=20_000)
        wait_session(server, page, lambda s, n=n: s["teach"]["lesson_step"] == n, f"the server at step {n}")
        visible_text(page, step.watch.split(";")[0][:40]).wait_for(timeout=20_000)  # the caption of its animation
        if step.clip == "fast_both":  # no FAST run yet: the step starts one and shows this design's numbers
            visible_text(page, "FAST of this design (this tab's run)").wait_for(timeout=120_000)
            s = wait_session(server, page, lambda s: all(s["fast"].get(leg) for leg in ("DecARt", "DecARt-S")),
                             "both legs' FAST in the tab")
            digest = s["design_digest"]
            for leg in ("DecARt", "DecARt-S"):
                r = s["fast"][leg]
                assert r["design_digest"] == digest  # this design's run, not another's
                visible_text(page, f"{leg} {r['fast_s']:.3f} s").wait_for(timeout=10_000)
        time.sleep(1.2)  # let the animation run into its swing
        if n == 1:
            wait(lambda: canvas(page) != before, "the first step's pixels", timeout_s=20)
        close_notices(page)
        page.screenshot(path=str(SHOTS / screenshot_name(n, step)))
    visible_text(page, "Step 7 of 7").wait_for(timeout=5_000)
    page.get_by_role("button", name="Back").click()
    visible_text(page, "Step 6 of 7").wait_for(timeout=5_000)


def test_3d_labels_are_on_the_page(page, server):
    """Labels are drawn in the WebGL canvas (not the DOM): the server lists those shown; the toggle repaints."""
    _teach(page)
    s = wait_session(server, page, lambda s: s["teach"]["labels"], "labels shown")
    for text in ("leg-pitch motor (swing)", "leg-length motor", "ankle motor A", "ankle motor B",
                 "geared knee (two meshing gears)", "4-bar: parallel link", "leg axis (hip-pitch axis to ankle)",
                 "ankle path (length motor only)", "ankle: roll then pitch"):
        assert text in s["teach"]["labels"]
    time.sleep(1.0)
    with_labels = canvas(page)
    page.get_by_text("Scene", exact=True).first.click(timeout=60_000)
    page.get_by_text("Labels", exact=True).first.click(timeout=60_000)  # the toggle
    wait_session(server, page, lambda s: not s["teach"]["labels"], "labels hidden")
    wait(lambda: canvas(page) != with_labels, "the canvas without labels", timeout_s=30)


def test_step_through_named_poses_on_the_pose_and_rods_tabs(page, server):
    d = default_design()
    thigh = {}
    for tab in ("Pose", "Rods"):
        page.get_by_role("tab", name=tab).click(timeout=60_000)
        for p in named_poses(d):
            page.get_by_role("button", name=p.label, exact=True).filter(visible=True).first.click(timeout=60_000)
            s = wait_session(server, page, lambda s, p=p: s["q"] and abs(s["q"][3] - p.joints[3]) < 1e-9
                              and abs(s["q"][4] - p.joints[4]) < 1e-9, f"pose {p.name}")
            assert s["reachable"] and s["rods"]["residual"] < 1e-9
            thigh[p.name] = s["rods"]["active_set"]["thigh"]["a"]
    assert thigh["stretched"] == "front" and thigh["crouched"] == "rear"  # the published figure's switch
    time.sleep(1.0)
    close_notices(page)
    page.screenshot(path=str(SHOTS / "rods_named_pose.png"))


def test_scrub_an_animation(page, server):
    """Pause, then type times into the scrubber's box: the leg shows exactly the clip's sample at each time.

    The expected poses come from the clip itself (the same samples the server plays). The test does not wait
    for "the pose changed": a pause can land on the sample of a typed time, and then nothing needs to change.
    """
    clip = build_clip(default_design(), "length_only")

    def at(t: float):
        want = clip.q_decart[clip.index_at(t)]
        return lambda s: s["q"] is not None and max(abs(a - b) for a, b in zip(s["q"], want, strict=True)) < 1e-9

    _teach(page)
    page.get_by_role("button", name="Start").click(timeout=60_000)
    for _ in range(2):
        page.get_by_role("button", name="Next").click(timeout=60_000)
    visible_text(page, "Step 3 of 7").wait_for(timeout=10_000)
    page.get_by_role("button", name="Play / pause").first.click()  # pause

    def holds_still() -> bool:  # the click reaches the server after a moment on a busy machine: wait for it
        q = session_of(server, page)["q"]
        time.sleep(0.5)
        return session_of(server, page)["q"] == q

    wait(holds_still, "the paused leg to hold still")
    box = number_box(page, "Time [s]")
    shown = float(box.input_value())
    wait_session(server, page, at(shown), f"the paused pose to be the sample at the scrubber's {shown} s")
    for t in ("1.5", "3.0"):  # 1.5 s -> 3.0 s is always a move (samples 45 and 90)
        box.fill(t)
        box.press("Enter")
        s = wait_session(server, page, at(float(t)), f"the pose at t = {t} s")
    assert s["q"][3] < -1.0  # at 3 s the length-only clip is at its most compact
    time.sleep(0.5)
    assert at(3.0)(session_of(server, page))  # still paused: scrubbing does not restart the clip


def test_capability_view(page, server):
    _teach(page)
    page.get_by_text("Scene", exact=True).first.click(timeout=60_000)
    page.get_by_text("Show DecARt-S beside (same sole target)").click(timeout=60_000)
    wait_session(server, page, lambda s: s["teach"]["serial_shown"], "DecARt-S beside")
    page.get_by_text("Capability", exact=True).first.click(timeout=60_000)
    page.get_by_role("button", name="Side (sagittal)").click(timeout=60_000)
    page.get_by_label("Show", exact=True).filter(visible=True).first.click(timeout=60_000)
    page.get_by_role("option", name="Force polytope").click(timeout=60_000)
    visible_text(page, "Force polytope").wait_for(timeout=10_000)
    visible_text(page, "push along the leg axis").wait_for(timeout=10_000)
    time.sleep(1.0)
    close_notices(page)
    page.screenshot(path=str(SHOTS / "capability.png"))
