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


#: Watches, in every browser frame, where each part label is drawn against where its part is in that frame.
#: viser's label renderer places a label at its node's position times its parent's world matrix as it stands
#: when the renderer runs (before the frame's transforms are applied); the part is where its link's world
#: matrix puts it after the frame is drawn. Each label's place in its link is measured at rest first.
_WATCH_LABELS = """(watch) => {
  const m = window.__viserMutable, W = window;
  const mul = (e, p) => [e[0]*p[0] + e[4]*p[1] + e[8]*p[2] + e[12], e[1]*p[0] + e[5]*p[1] + e[9]*p[2] + e[13],
                         e[2]*p[0] + e[6]*p[1] + e[10]*p[2] + e[14]];
  const inv = (e) => [e[0], e[4], e[8], 0, e[1], e[5], e[9], 0, e[2], e[6], e[10], 0,
                      -(e[0]*e[12] + e[1]*e[13] + e[2]*e[14]), -(e[4]*e[12] + e[5]*e[13] + e[6]*e[14]),
                      -(e[8]*e[12] + e[9]*e[13] + e[10]*e[14]), 1];
  const parentOf = (n) => n.slice(0, n.lastIndexOf('/'));
  const names = Object.keys(m.nodeRefFromName);
  const find = (root, end) => names.find((n) => n.startsWith(root + '/') && n.endsWith(end));
  const px = (p) => {
    const c = m.camera, v = mul(c.matrixWorldInverse.elements, p), e = c.projectionMatrix.elements;
    const w = e[3]*v[0] + e[7]*v[1] + e[11]*v[2] + e[15];
    const x = (e[0]*v[0] + e[4]*v[1] + e[8]*v[2] + e[12]) / w, y = (e[1]*v[0] + e[5]*v[1] + e[9]*v[2] + e[13]) / w;
    const r = m.canvas.getBoundingClientRect();
    return [(x + 1) / 2 * r.width, (1 - y) / 2 * r.height];
  };
  const world = (label, M) => mul(M, m.nodePoseData[label].position);
  W.__watch = [];
  for (const [root, key, link] of watch) {
    const label = find(root, '/teach_label_' + key), linkNode = find(root, '/' + link);
    if (!label || !linkNode) continue;
    const P = m.nodeRefFromName[parentOf(label)].matrixWorld.elements;
    const L = m.nodeRefFromName[linkNode].matrixWorld.elements;
    W.__watch.push({label, linkNode, off: mul(inv(L), world(label, P))});
  }
  W.__lag = {frames: 0, max: 0, label: ''};
  const raf = W.requestAnimationFrame.bind(W);
  W.requestAnimationFrame = (cb) => raf((t) => {
    const before = W.__watch.map((w) => Float64Array.from(m.nodeRefFromName[parentOf(w.label)].matrixWorld.elements));
    cb(t);
    W.__lag.frames += 1;
    W.__watch.forEach((w, i) => {
      const a = px(world(w.label, before[i])), b = px(mul(m.nodeRefFromName[w.linkNode].matrixWorld.elements, w.off));
      const d = Math.hypot(a[0] - b[0], a[1] - b[1]);
      if (d > W.__lag.max) { W.__lag.max = d; W.__lag.label = w.label; }
    });
  });
  return W.__watch.length;
}"""


def _watch_labels(page, roots: tuple[str, ...]) -> int:
    """Start watching the part labels of the legs under ``roots`` ("/leg", "/decart_s"); returns how many."""
    from app.scene.views.labels import decart_parts, serial_parts
    from decart_kin.design import default_design

    d = default_design()
    watch = [["/leg", s.key, s.link] for s in decart_parts(d)] + [["/decart_s", s.key, s.link]
                                                                  for s in serial_parts(d)]
    return page.evaluate(_WATCH_LABELS, [w for w in watch if w[0] in roots])


def test_labels_stay_on_their_parts_in_every_frame_of_swing_both(page, server):
    page.get_by_role("tab", name="Teach").click(timeout=60_000)
    page.get_by_text("Scene", exact=True).first.click(timeout=60_000)
    page.get_by_text("Show DecARt-S beside (same sole target)").click(timeout=60_000)
    wait_session(server, page, lambda s: s["teach"]["serial_shown"], "DecARt-S shown beside DecARt")
    time.sleep(1.5)  # at rest: every label drawn on its part
    assert _watch_labels(page, ("/leg", "/decart_s")) >= 12
    page.get_by_text("Try one motor", exact=True).first.click(timeout=60_000)
    page.get_by_role("button", name="Swing both (same foot swing)").click(timeout=60_000)
    wait_session(server, page, lambda s: s["teach"]["twin_frames"] > 40, "the twin swing playing", 60)
    lag = page.evaluate("window.__lag")
    assert lag["frames"] > 5, lag  # the browser drew the swing
    assert lag["max"] < 2.0, lag  # [px]: every label where its part is, in every frame drawn


def test_labels_stay_on_their_parts_in_every_frame_of_the_fast_replay(page, server):
    page.get_by_role("tab", name="FAST").click()
    page.get_by_role("button", name="Run FAST").click()
    visible_text(page, "FAST done").wait_for(timeout=120_000)
    time.sleep(1.0)
    assert _watch_labels(page, ("/leg",)) >= 8
    page.get_by_text("Play the FAST swing on the leg").click()
    wait_session(server, page, lambda s: s["fast_replay"]["frames"] > 60, "the FAST swing replaying", 60)
    lag = page.evaluate("window.__lag")
    assert lag["frames"] > 5 and lag["max"] < 2.0, lag


def test_an_exported_design_file_states_the_figures_typed_not_the_old_note(page, server, tmp_path):
    import tomllib

    page.get_by_role("tab", name="Design").click()
    box = number_box(page, "leg_pitch_motor.effort [N·m]")
    _type_keys(page, box, "120", "Enter")
    wait_session(server, page, lambda s: s["design_values"]["leg_pitch_motor.effort"] == 120.0, "effort 120")
    page.get_by_role("tab", name="Export").click()
    with page.expect_download(timeout=20_000) as dl:
        page.get_by_role("button", name="Download design file (.toml)").click()
    path = tmp_path / "design.toml"
    dl.value.save_as(path)
    motor = tomllib.loads(path.read_text(encoding="utf-8"))["motors"]["leg_pitch_motor"]
    assert motor["effort"] == 120.0
    assert "88 N·m" not in motor["source"] and "effort 120 N·m" in motor["source"], motor["source"]


def _checked(page, label: str) -> bool:
    """Whether the viser checkbox labelled ``label`` is ticked."""
    return page.evaluate("""(label) => {
        const lab = [...document.querySelectorAll('label')].find((l) => l.innerText.trim().startsWith(label));
        const box = lab && (document.getElementById(lab.htmlFor) ||
                            lab.closest('div').querySelector('input[type=checkbox]'));
        return box ? box.checked : null; }""", label)


def test_the_lesson_and_the_controls_tell_the_same_story(page, server):
    page.get_by_role("tab", name="Teach").click(timeout=120_000)
    visible_text(page, "Lesson: why the DecARt leg is telescopic").wait_for(timeout=30_000)
    header = page.locator("p").filter(has_text="Lesson: why the DecARt leg is telescopic").filter(visible=True).first
    assert "Press Start" in header.inner_text(), header.inner_text()  # the button reads Start
    page.get_by_role("button", name="Start").click()
    for n in range(1, 8):
        if n > 1:
            page.get_by_role("button", name="Next").click()
        visible_text(page, f"Step {n} of 7").wait_for(timeout=20_000)
        wait_session(server, page, lambda s, n=n: s["teach"]["lesson_step"] == n, f"the server at step {n}")
        s = session_of(server, page)
        # the checkbox says whether DecARt-S is on screen
        wait(lambda s=s: _checked(page, "Show DecARt-S beside") == s["teach"]["serial_shown"],
             f"the DecARt-S checkbox at step {n}")
        if n in (2, 7):  # every step's chart has lines (steps 2 and 7 showed an empty folder)
            wait(lambda: page.locator(".uplot").filter(visible=True).count() >= 1, f"step {n}'s chart")
    assert session_of(server, page)["teach"]["serial_shown"] and _checked(page, "Show DecARt-S beside")
    prompt = page.locator("p").filter(has_text="Pick a view").first.text_content()
    assert "tick" not in prompt, prompt  # DecARt-S is shown: nothing to tick


def test_the_replay_note_follows_the_fast_run(page, server):
    page.get_by_role("tab", name="FAST").click()
    visible_text(page, "Run FAST, then play its swing").wait_for(timeout=10_000)
    page.get_by_role("button", name="Run FAST").click()
    visible_text(page, "FAST done").wait_for(timeout=120_000)
    fast = session_of(server, page)["fast"]["DecARt"]["fast_s"]
    wait(lambda: f"DecARt's {fast:.3f} s swing is ready" in page.locator("body").inner_text(), "the replay note")
    assert not page.get_by_text("Run FAST, then play its swing").filter(visible=True).count()


def test_the_ab_ghost_says_why_it_misses_and_every_change_is_listed(page, server):
    page.get_by_role("tab", name="A/B").click()
    page.get_by_role("button", name="Pin as A").click()
    visible_text(page, "Pinned A = design").wait_for(timeout=20_000)
    page.get_by_role("tab", name="Design").click()
    _type_keys(page, number_box(page, "thigh_length [m]"), "0.45", "Enter")
    wait_session(server, page, lambda s: s["design_values"]["thigh_length"] == 0.45, "thigh 0.45")
    page.get_by_role("tab", name="Pose").click()
    _type_keys(page, number_box(page, "height [m]"), "0.85", "Enter")  # B reaches it, A (0.72 m at most) not
    s = wait_session(server, page, lambda s: abs(s["reached"]["height"] - 0.85) < 1e-6, "B's sole at 0.85 m")
    assert s["reachable"]
    page.get_by_role("tab", name="A/B").click()
    visible_text(page, "The ghost of A stays at its last pose").wait_for(timeout=20_000)
    note = page.locator("p").filter(has_text="The ghost of A stays").filter(visible=True).first.inner_text()
    assert "height 0.850 m" in note and "A cannot put its sole where B's is" in note, note
    visible_text(page, "thigh_length: 0.29 → 0.45 (+0.16)").wait_for(timeout=10_000)
    assert "B − A" in page.locator("table").filter(has_text="A (pinned)").first.inner_text()
    # back within A's reach, the note goes
    page.get_by_role("tab", name="Pose").click()
    _type_keys(page, number_box(page, "height [m]"), "0.6", "Enter")
    page.get_by_role("tab", name="A/B").click()
    wait(lambda: not page.get_by_text("The ghost of A stays").filter(visible=True).count(), "the note gone")


def test_design_sliders_span_a_designers_range_and_the_box_takes_any_valid_value(page, server):
    from .helpers import slider_thumb

    page.get_by_role("tab", name="Design").click()
    knee = slider_thumb(page, "knee_link_length [m]")
    assert float(knee.get_attribute("aria-valuemin")) > 0.0  # 0 is always refused: not on the slider
    effort = slider_thumb(page, "leg_pitch_motor.effort [N·m]")
    lo, hi, now = (float(effort.get_attribute(a)) for a in ("aria-valuemin", "aria-valuemax", "aria-valuenow"))
    assert now == 88.0 and 0.1 < (now - lo) / (hi - lo) < 0.5, (lo, hi)  # the default on the track, not at its end
    # a valid value beyond the slider's end is taken as typed, not clamped to the end on leaving the box
    _type_keys(page, number_box(page, "leg_pitch_motor.effort [N·m]"), "1500", "Tab")
    s = wait_session(server, page, lambda s: s["design_values"]["leg_pitch_motor.effort"] != 88.0, "the effort")
    time.sleep(1.0)
    s = session_of(server, page)
    assert s["design_values"]["leg_pitch_motor.effort"] == 1500.0
    wait(lambda: float(effort.get_attribute("aria-valuemax")) >= 1500.0, "the slider reaching 1500")


def test_the_api_docs_page_shows_no_rest_roles(browser, server):
    pg = browser.new_page()
    try:
        pg.goto(server["base"] + "/docs")
        pg.get_by_text("/api/health").first.click(timeout=30_000)  # open the operation: its description shows
        visible_text(pg, "app.viser_port").wait_for(timeout=20_000)
        assert ":mod:" not in pg.locator("body").inner_text()
    finally:
        pg.close()
