"""The guided lesson on a real viser server: every step, overlays vs FK frame by frame (no lag), text cleared."""

from __future__ import annotations

import numpy as np
import pytest
import viser.transforms as vtf

from app.scene.teach.steps import STEPS
from app.scene.views.axis import AXIS_OVERSHOOT
from app.scene.views.knee import KneeView
from app.scene.views.rod_marks import drawn_points
from decart_kin.capability import capability
from decart_kin.conventions import SERIAL_ACTUATED_JOINTS
from decart_kin.kinematics import forward_kinematics
from decart_kin.knee import four_bar_points
from decart_kin.poses import named_poses
from decart_kin.rods import solve_rods
from decart_kin.serial import serial_fk

DECART_CHAIN = ("hip_yaw", "hip_roll", "leg_pitch")  # to hip_link
TO_ANKLE = ("leg_length", "knee_upper", "knee_lower", "ankle_roll", "ankle_pitch", "ankle_joint")
#: From hip_link to the link of each side of the 4-bar outline (thigh, knee link, parallel bar, hip link).
FOUR_BAR_CHAINS = (("leg_length",), ("leg_length", "knee_upper"), ("leg_length", "knee_upper", "four_bar"), ())
SERIAL_CHAIN = ("hip_yaw", "hip_roll", "leg_pitch", "knee", "ankle_roll", "ankle_pitch", "ankle_joint")


def _se3(handle) -> vtf.SE3:
    return vtf.SE3.from_rotation_and_translation(vtf.SO3(np.asarray(handle.wxyz, float)),
                                                 np.asarray(handle.position, float))


def _world(leg, chain: tuple[str, ...]) -> vtf.SE3:
    """The pose the scene shows for the end of ``chain``: the leg's root, then each joint frame as sent."""
    frames = dict(leg.joint_frames)
    T = _se3(leg.frame)
    for name in chain:
        T = T @ _se3(frames[name])
    return T


def test_every_step_sets_its_view_parts_chart_and_animation(tab):
    s, teach = tab.session, tab.panels.teach
    lesson = teach.lesson
    assert lesson.step == 0 and ("Next" in lesson.next.label or "Start" in lesson.next.label)
    for n, step in enumerate(STEPS, start=1):
        lesson.next.value = True  # a click on Next
        assert lesson.step == n and f"Step {n} of {len(STEPS)}" in lesson.header.content
        assert lesson.body.content.startswith(step.text[:40])
        assert teach.scene.preset == step.view
        assert teach.scene.serial.shown == step.serial
        assert s.leg.frame.visible == step.decart
        assert (lesson.chart is not None) == (step.plot is not None)
        assert lesson.timeline.clip is not None and lesson.timeline.clip.name == step.clip
        assert s.animation_owner == "lesson" and lesson.timeline.caption.content.startswith("*Watch:*")
    assert lesson.next.disabled and not lesson.back.disabled
    lesson.back.value = True
    assert lesson.step == len(STEPS) - 1
    lesson.go(0)
    assert s.leg.frame.visible and s.animation_owner is None and lesson.timeline.caption.content == ""


@pytest.mark.parametrize("key", ["length_only", "twin_swing", "rods"])
def test_each_frame_draws_leg_and_overlays_from_one_pose(tab, key):
    """Frame by frame (the scrubber), every overlay's end points agree with FK of the leg as drawn: no lag."""
    s, teach = tab.session, tab.panels.teach
    lesson = teach.lesson
    n = next(i for i, st in enumerate(STEPS, start=1) if st.key == key)
    teach.cap_view.value = "Velocity ellipsoid"
    lesson.go(n)
    tl = lesson.timeline
    tl.toggle()  # pause: from here on the test moves the playhead
    assert not tl.playing
    clip = tl.clip
    d = s.design
    rods = tab.panels.rods
    assert clip.q_decart is not None or clip.q_serial is not None, key  # else no sample would be checked
    checked = 0
    for k in range(0, len(clip.t_s), 3):
        assert tl.seek(float(clip.t_s[k])) == k
        if clip.q_decart is not None:
            q = clip.q_decart[k]
            fk = forward_kinematics(d, q)
            ankle = _world(s.leg, DECART_CHAIN + TO_ANKLE).translation()
            np.testing.assert_allclose(ankle, fk.ankle_m, atol=1e-6)  # the leg is drawn at this sample
            hip = _world(s.leg, DECART_CHAIN)
            axis = np.asarray(teach.scene.axis.axis.points, float)[0]
            tip = hip @ axis[1]
            np.testing.assert_allclose(hip @ axis[0], 0.0, atol=1e-6)  # from the hip-pitch axis ...
            np.testing.assert_allclose(tip, AXIS_OVERSHOOT * fk.ankle_m, atol=1e-6)  # ... through this ankle
            st = solve_rods(d, q[3], q[4], q[5])
            want_rods = drawn_points(st.endpoints)
            for frame, line, want_rod in zip(rods.segments.frames, rods.segments.lines, want_rods, strict=True):
                T = hip @ _se3(frame)  # each rod as the scene shows it: its frame's pose, its fixed segment
                ends = np.asarray(line.points, float)[0]
                # viser skips a frame pose within np.allclose (rtol 1e-5) of the last one: a few micrometres
                np.testing.assert_allclose([T @ ends[0], T @ ends[1]], [hip @ p for p in want_rod], atol=1e-5)
            fb = four_bar_points(d, q[3]).outline() + np.array([0.0, -0.045, 0.0])
            for chain, side, want in zip(FOUR_BAR_CHAINS, teach.scene.knee.four_bar, fb, strict=True):
                T = _world(s.leg, DECART_CHAIN + chain)  # each side is fixed in its link: composed from the nodes
                drawn = np.asarray(side.points, float)[0]
                np.testing.assert_allclose([T @ drawn[0], T @ drawn[1]], [hip @ want[0], hip @ want[1]], atol=1e-6)
            cap = capability(d, q)
            e = teach.scene.capability.legs["decart"].ellipsoid
            # viser skips a pose update within np.allclose of the last one (rtol 1e-5): a few micrometres
            np.testing.assert_allclose(e.position, cap.point_m, rtol=2e-5, atol=1e-8)
            want = np.sort(np.maximum(cap.velocity.semi_axes_mps * 0.012, 1e-4))
            np.testing.assert_allclose(np.sort(e.scale), want, rtol=1e-9)  # the scale is a prop, sent exactly
        if clip.q_serial is not None:
            qs = clip.q_serial[k]
            leg = teach.scene.serial.leg
            assert [leg.last_angles[j] for j in SERIAL_ACTUATED_JOINTS] == pytest.approx(list(qs), abs=1e-12)
            ankle = _world(leg, SERIAL_CHAIN).translation()
            np.testing.assert_allclose(ankle - np.asarray(leg.frame.position), serial_fk(d, qs).ankle_m, atol=1e-6)
        checked += 1
    assert checked >= 30
    teach.cap_view.value = "None"


def test_a_paused_leg_shows_the_sample_of_the_time_the_scrubber_shows(tab):
    """Pausing puts the playhead on the scrubber's (rounded) time: the leg is that time's sample, whatever the history.

    The flaky browser scrub came from here: paused at t = 1.497 s the scrubber read 1.50 while the leg showed the
    sample before 1.5 s; typing 1.5 then changed nothing (viser reports no unchanged value).
    """
    s, teach = tab.session, tab.panels.teach
    lesson = teach.lesson
    lesson.go(next(i for i, st in enumerate(STEPS, start=1) if st.key == "length_only"))
    tl = lesson.timeline
    clip = tl.clip
    with s.lock:  # no tick in between: the animator's frames take the lock
        tl.toggle()  # pause
        tl.seek(1.497)
        assert tl.index == clip.index_at(1.497) != clip.index_at(1.5) and tl.scrub.value == 1.5
        tl.toggle()  # play
        tl.toggle()  # pause at once
    assert not tl.playing and tl.t == 1.5
    assert tl.index == clip.index_at(float(tl.scrub.value))
    np.testing.assert_allclose(s.q, clip.q_decart[clip.index_at(1.5)], atol=1e-12)
    s.stop_animation()


def test_gears_turn_with_the_knee_link_frames(tab):
    """The gear meshes hang under the thigh and shin nodes: they turn by ±leg_length relative to the knee link."""
    s, teach = tab.session, tab.panels.teach
    knee: KneeView = teach.scene.knee
    assert knee.upper.name.startswith(s.leg.node("thigh")) and knee.lower.name.startswith(s.leg.node("shin"))
    q = list(s.q)
    q[3] = -0.9
    s.set_joints(q)
    frames = dict(s.leg.joint_frames)
    up = vtf.SO3(np.asarray(frames["knee_upper"].wxyz)).inverse().log()  # thigh relative to the knee link
    lo = vtf.SO3(np.asarray(frames["knee_lower"].wxyz)).log()  # shin relative to the knee link
    np.testing.assert_allclose(up, [0.0, -0.9, 0.0], atol=1e-9)  # gear_angles(-0.9)[0]
    np.testing.assert_allclose(lo, [0.0, 0.9, 0.0], atol=1e-9)  # gear_angles(-0.9)[1]: counter-rotating


def test_animation_text_is_cleared_when_it_ends(tab, wait_for):
    s, teach = tab.session, tab.panels.teach
    lesson = teach.lesson
    n = next(i for i, st in enumerate(STEPS, start=1) if st.key == "twin_swing")
    lesson.timeline.speed.value = "2×"
    lesson.go(n)
    assert lesson.timeline.caption.content
    wait_for(lambda: s.animation_owner is None, timeout_s=20, what="the clip to play its repeats")
    assert lesson.timeline.caption.content == ""
    assert lesson.timeline.t == pytest.approx(lesson.timeline.clip.duration_s)
    # the free-play swing: its caption and speed table go when it is stopped too
    teach.b_swing.value = True
    wait_for(lambda: teach.twin_frames >= 3, what="twin frames")
    s.flush()
    assert teach.tools.caption.content and "DecARt-S" in teach.speeds.content
    teach.b_stop.value = True
    s.flush()
    assert teach.tools.caption.content == "" and "Peak motor speeds" in teach.speeds.content  # the peaks stay


def test_named_poses_on_pose_and_rods_tabs_and_knee_slider(tab):
    s, panels = tab.session, tab.panels
    for box in (panels.named_poses, panels.rods.poses):
        for p in named_poses(s.design):
            box.group.value = p.label
            box.go(p.label)
            assert s.q == pytest.approx(p.joints, abs=1e-12)
            assert panels.rods.state is not None and float(panels.rods.state.residual) < 1e-9
    crouched = next(p for p in named_poses(s.design) if p.name == "crouched")
    panels.named_poses.go("crouched")
    labels = {k: h.text for k, h in panels.rods.labels.items()}
    assert any("rear loaded" in t for t in labels.values())  # crouched: the thigh stage's rear rods carry it
    stretched = next(p for p in named_poses(s.design) if p.name == "stretched")
    rods = panels.rods
    rods.knee.value = stretched.joints[3]  # the Rods tab's own knee slider
    assert s.q[3] == pytest.approx(stretched.joints[3]) and s.q[5] == pytest.approx(stretched.joints[5])
    assert any("front loaded" in h.text for h in rods.labels.values())
    assert crouched.joints[3] < stretched.joints[3]


def test_labels_exist_and_toggle(tab):
    teach = tab.panels.teach
    texts = teach.scene.labels.texts
    for key in ("motor_pitch", "motor_length", "motor_ankle_a", "motor_ankle_b", "knee", "four_bar", "leg_axis",
                "ankle_path", "hip", "ankle"):
        assert key in texts
    assert all(h.visible for h in teach.scene.labels.handles.values())
    teach.show_labels.value = False
    assert not any(h.visible for h in teach.scene.labels.handles.values())
    teach.show_axes.value = True
    assert all(h.visible for h in teach.scene.joint_axes.handles)


def test_the_handout_is_the_lesson_as_the_explorer_shows_it():
    """docs/teach.md is written by the generator from the same steps and clips (regenerate if this fails)."""
    from pathlib import Path

    from app.scene.teach.handout import handout

    doc = Path(__file__).resolve().parents[2] / "docs" / "teach.md"
    assert doc.read_text(encoding="utf-8") == handout(), "run: python -m app.scene.teach.handout > docs/teach.md"


def test_the_fast_step_runs_and_shows_fast_of_this_design_only(tab, wait_for):
    """Entering step 7 with no FAST run starts one, shows its progress, then both legs' FAST of this design."""
    from app.scene.events import FastFinished, FastUpdated

    s, lesson, fast = tab.session, tab.panels.teach.lesson, tab.panels.fast
    seen: list[FastUpdated] = []
    s.events.subscribe(FastUpdated, seen.append)
    n = next(i for i, st in enumerate(STEPS, start=1) if st.clip == "fast_both")
    assert fast.runs.run_count == 0
    lesson.go(n)
    assert fast.runs.run_count == 1 and fast.runs.design_digest == s.design.digest()  # the step started it
    assert "FAST of this design" in lesson.fast_text.content and " s**" not in lesson.fast_text.content
    wait_for(lambda: any(isinstance(e, FastFinished) for e in seen), timeout_s=120, what="the run")
    with s.lock:
        text = lesson.fast_text.content
        res = fast.runs.results
    for leg in ("DecARt", "DecARt-S"):
        assert f"{leg} **{res[leg].fast_s:.3f} s**" in text  # the FAST panel's own result for this design
    assert lesson.timeline.clip.duration_s == pytest.approx(res["DecARt"].fast_s)  # replayed at its duration
    lesson.go(n - 1)
    assert lesson.fast_text.content == ""
    lesson.go(n)  # back at step 7: the result is current, no new run
    assert fast.runs.run_count == 1 and f"{res['DecARt'].fast_s:.3f} s" in lesson.fast_text.content
    # another design: the old numbers go at once; the new design's come from its own run
    old = text
    tab.panels.design.apply("thigh_mass", round(s.design.values()["thigh_mass"] + 0.2, 3))
    assert lesson.fast_text.content != old and " s**" not in lesson.fast_text.content
    digest = s.design.digest()
    wait_for(lambda: any(isinstance(e, FastFinished) and e.design_digest == digest for e in seen),
             timeout_s=120, what="the new design's run")
    with s.lock:
        assert fast.runs.design_digest == digest
        assert f"DecARt **{fast.runs.results['DecARt'].fast_s:.3f} s**" in lesson.fast_text.content
    s.stop_animation()


def test_labels_have_leaders_from_the_parts_they_name(tab):
    """A label standing off its part has a leader from the part's point (the motors' own centres) to its anchor.

    That no two label texts meet in the camera presets is checked over many designs in test_label_overlap.py.
    """
    from app.scene.views.labels import LEADER_MIN_M
    from app.scene.views.parts import motor_spots

    teach = tab.panels.teach
    teach.show_serial.value = True
    d = tab.session.design
    centre = {m.name: m.centre for m in motor_spots(d)}
    for name, labels in (("decart", teach.scene.labels), ("serial", teach.scene.serial.labels)):
        assert len(labels.handles) >= 5, name
        leg = labels.leg
        nodes = {h.name: h for _, h in leg.joint_frames}
        for key, line in labels.leaders.items():  # a leader runs from the part to its label's anchor
            seg = np.asarray(line.points, float)[0]
            T = vtf.SE3.identity()  # the leader's link as the scene shows it, relative to the leg's root
            parts = line.name.split("/")
            for i in range(2, len(parts)):
                if "/".join(parts[:i]) in nodes:
                    T = T @ _se3(nodes["/".join(parts[:i])])
            # the label hangs under the root, where the leader ends
            np.testing.assert_allclose(T @ seg[1], labels.handles[key].position, atol=1e-6)
            assert np.linalg.norm(seg[1] - seg[0]) > LEADER_MIN_M, (name, key)
    leaders = teach.scene.labels.leaders
    assert {"hip", "motor_pitch", "motor_ankle_a", "motor_ankle_b", "motor_length"} <= set(leaders)
    for key, motor in (("motor_length", "leg_length_motor"), ("motor_ankle_a", "ankle_motor_a"),
                       ("motor_ankle_b", "ankle_motor_b"), ("motor_pitch", "leg_pitch_motor")):
        np.testing.assert_allclose(np.asarray(leaders[key].points, float)[0, 0], centre[motor], atol=1e-6)
    teach.show_labels.value = False
    assert not any(h.visible for h in teach.scene.labels.leaders.values())


def test_the_lesson_chart_has_a_time_cursor_at_the_sample_shown(tab):
    """Issue 25: the chart's cursor is a vertical line at the time of the sample drawn, while playing or scrubbed."""
    from app.scene.chart_cursor import CURSOR_SERIES

    lesson = tab.panels.teach.lesson
    n = next(i for i, st in enumerate(STEPS, start=1) if st.key == "twin_swing")
    lesson.go(n)
    lesson.timeline.toggle()  # pause
    for t in (0.3, 1.1):
        k = lesson.timeline.seek(t)
        data = lesson.chart.data
        x, cursor = np.asarray(data[0]), np.asarray(data[-1])
        at = np.nonzero(cursor > cursor.min())[0]
        assert list(at) == [k] and x[k] == pytest.approx(lesson.timeline.clip.t_s[k])
        lo, hi = cursor.min(), cursor.max()
        assert lo < min(np.nanmin(c) for c in data[1:-1]) and hi > max(np.nanmax(c) for c in data[1:-1])
    assert lesson.chart.series[-1]["label"] == CURSOR_SERIES["label"]
    labels = [s["label"] for s in lesson.chart.series[1:-1]]
    assert all(la.endswith("╌╌ dashed") == la.startswith("DecARt-S") for la in labels), labels
