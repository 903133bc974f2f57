"""The explorer in real headless chromium (Debian's /usr/bin/chromium via playwright), against the real server.

Starts ``decart serve`` on free loopback ports in a subprocess. Checks what a person
sees: a WebGL canvas; a pose number box that changes the IK result the server
reports and the canvas pixels; a knee sweep that flips the active rod set; a FAST run
whose result appears; a URDF download that loads in Pinocchio. No latency
assertions. Saves the README's screenshots to ``docs/screenshots/``.
"""

from __future__ import annotations

import time

import numpy as np

from app.scene.camera import preset_view
from decart_kin.design import default_design

from .helpers import MARKS, SHOTS, canvas, close_notices, number_box, session_of, visible_text, wait, wait_session

pytestmark = MARKS


def test_landing_page_embeds_the_explorer_with_a_webglcanvas(browser, server):
    pg = browser.new_page()
    try:
        pg.goto(server["base"] + "/")
        assert pg.locator("a[href='/docs']").count() == 1
        frame = pg.frame_locator("#explorer")
        frame.locator("canvas").first.wait_for(timeout=30_000)
        has_webgl = frame.locator("canvas").first.evaluate(
            "c => !!(c.getContext('webgl2') || c.getContext('webgl'))"
        )
        assert has_webgl
    finally:
        pg.close()


def test_pose_number_box_changes_the_ik_result_and_the_pixels(page, server):
    before = session_of(server, page)
    pixels = canvas(page)
    box = number_box(page, "height [m]")
    box.fill("0.5")
    box.press("Enter")
    after = wait_session(server, page, lambda s: abs(s["reached"]["height"] - 0.5) < 1e-9,
                          "the server's IK result for height 0.5")
    assert after["reachable"] and after["q"] != before["q"]
    assert after["q"][3] < before["q"][3]  # a shorter leg bends the knee more
    wait(lambda: canvas(page) != pixels, "new canvas pixels", timeout_s=30)
    visible_text(page, "the leg is at the target").wait_for(timeout=10_000)
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / "pose.png"))


def test_out_of_reach_target_keeps_a_valid_pose_and_says_why(page, server):
    box = number_box(page, "height [m]")
    box.fill("0.85")
    box.press("Enter")
    s = wait_session(server, page, lambda s: s["reachable"] is False, "the out-of-reach state")
    assert s["reached"]["height"] < 0.85 and "out of reach" in s["message"]
    visible_text(page, "Out of reach").wait_for(timeout=10_000)


def test_knee_sweep_flips_the_active_rod_set(page, server):
    page.get_by_role("tab", name="Rods").click()
    seen = set()
    for h in ("0.76", "0.65", "0.5", "0.4", "0.3"):
        page.get_by_role("tab", name="Pose").click()
        box = number_box(page, "height [m]")
        box.fill(h)
        box.press("Enter")
        s = wait_session(server, page, lambda s, h=h: abs(s["reached"]["height"] - float(h)) < 1e-6 and s["rods"],
                          f"rods at height {h}")
        seen.add(tuple(sorted({r["set"] for r in s["rods"]["rods"] if r["active"]})))
        if h == "0.4":
            page.get_by_role("tab", name="Rods").click()
            visible_text(page, "Active set").wait_for(timeout=10_000)
            time.sleep(0.5)
            page.screenshot(path=str(SHOTS / "rods.png"))
    assert len(seen) >= 2, f"the active set never changed over the knee range: {seen}"


def test_fast_run_completes_and_its_result_appears(page, server):
    page.get_by_role("tab", name="FAST").click()
    page.get_by_role("button", name="Run FAST").click()
    visible_text(page, "FAST done").wait_for(timeout=60_000)
    s = session_of(server, page)
    result = s["fast"]["DecARt"]
    assert result and result["fast_s"] > 0
    assert f"{result['fast_s']:.3f}" in page.locator("body").inner_text()
    time.sleep(1.0)  # let the chart draw
    page.screenshot(path=str(SHOTS / "fast.png"))
    assert result["trajectory"]["t_s"][-1] == result["fast_s"]
    # the FAST swing plays on the leg, looping, until it is switched off
    page.get_by_text("Play the FAST swing on the leg").click()
    s = wait_session(server, page, lambda s: s["fast_replay"]["playing"] and s["fast_replay"]["frames"] > 30,
                      "the FAST swing replaying on the leg")
    poses = {tuple(round(v, 9) for v in q) for q in result["trajectory"]["q_rad"]}
    assert tuple(round(v, 9) for v in s["q"]) in poses
    visible_text(page, "Playing the FAST swing").wait_for(timeout=10_000)
    page.get_by_text("Play the FAST swing on the leg").click()
    wait_session(server, page, lambda s: not s["fast_replay"]["playing"], "the replay to stop")


def test_urdf_download_loads_in_pinocchio(page, server, tmp_path):
    import pinocchio as pin

    page.get_by_role("tab", name="Export").click()
    with page.expect_download(timeout=20_000) as dl:
        page.get_by_role("button", name="Download URDF (DecARt)").click()
    path = tmp_path / "decart.urdf"
    dl.value.save_as(path)
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    assert model.nq == 6 and model.existFrame("sole")


def test_mjcf_download_loads_in_mujoco(page, server, tmp_path):
    import mujoco

    page.get_by_role("tab", name="Export").click()
    with page.expect_download(timeout=30_000) as dl:
        page.get_by_role("button", name="Download MJCF (DecARt, MuJoCo)").click()
    path = tmp_path / "decart.xml"
    dl.value.save_as(path)
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nu == 6 and model.equality("four_bar_loop").type[0] == mujoco.mjtEq.mjEQ_CONNECT
    visible_text(page, "Downloaded: ").wait_for(timeout=10_000)


def test_design_slider_reruns_fast_live(page, server):
    before = session_of(server, page)["design_digest"]
    page.get_by_role("tab", name="Design").click()
    box = number_box(page, "thigh_mass [kg]")
    line = page.locator("p").filter(has_text="FAST (run").filter(visible=True)
    seen = line.first.inner_text() if line.count() else ""
    t0 = time.perf_counter()
    box.fill("0.9")
    box.press("Enter")
    # the Design tab's one-line summary shows the new run's result next to the slider
    page.wait_for_function(  # polled inside the page: no round trip per check
        """seen => [...document.querySelectorAll('p')].some(
               p => p.offsetParent !== null && p.innerText.includes('DecARt-S / DecARt =') && p.innerText !== seen)""",
        arg=seen,
        timeout=30_000,
    )
    print(f"design change -> FAST result shown in the Design tab: {time.perf_counter() - t0:.2f} s")
    s = wait_session(server, page, lambda s: s["design_digest"] != before and s["fast"].get("DecARt"),
                      "a live FAST result for the new design", timeout_s=60)
    assert s["fast"]["DecARt"]["design_digest"] == s["design_digest"]
    page.get_by_role("tab", name="FAST").click()
    visible_text(page, "FAST done").wait_for(timeout=30_000)


def test_teach_panel_shows_decart_s_beside_and_swings_both(page, server):
    """Teach: DecARt-S appears beside DecARt and both follow the same foot swing."""
    page.get_by_role("tab", name="Teach").click(timeout=60_000)
    page.get_by_text("Scene", exact=True).first.click(timeout=60_000)  # the Teach tab's folders (issue 12)
    page.get_by_text("Show DecARt-S beside (same sole target)").click(timeout=60_000)
    wait_session(server, page, lambda s: s["teach"]["serial_shown"], "DecARt-S shown beside DecARt")
    # the camera frames both legs (the three-quarter preset with DecARt-S shown), not DecARt alone
    box = page.locator("canvas").first.bounding_box()
    d = default_design()
    want, _ = preset_view("three_quarter", d.ankle_reach_m[1] + d.l4, True, aspect=box["width"] / box["height"])
    wait_session(server, page, lambda s: s["camera"] is not None
                 and np.allclose(s["camera"]["position"], want.position, atol=1e-3)
                 and np.allclose(s["camera"]["look_at"], want.look_at, atol=1e-3), "the camera framing both legs")
    before = canvas(page)
    page.get_by_text("Try one motor", exact=True).first.click(timeout=60_000)
    page.get_by_role("button", name="Swing both (same foot swing)").click(timeout=60_000)
    s = wait_session(server, page, lambda s: s["teach"]["twin_frames"] > 5, "the twin swing playing")
    assert s["teach"]["twin_frames"] > 5
    time.sleep(0.4)
    assert canvas(page) != before
    close_notices(page)
    page.screenshot(path=str(SHOTS / "teach.png"))
