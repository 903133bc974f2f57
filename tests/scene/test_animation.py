"""One animation per tab: a new one stops the previous, whoever started it; the events say so."""

from __future__ import annotations

import time

import numpy as np

from app.scene.events import AnimationFrame, AnimationStopped, Event, EventBus, FastFinished, FastUpdated


def test_the_bus_delivers_an_event_to_its_type_and_base_types_only():
    bus = EventBus()
    got: list[tuple[str, Event]] = []
    bus.subscribe(FastUpdated, lambda e: got.append(("updated", e)))
    bus.subscribe(FastFinished, lambda e: got.append(("finished", e)))
    bus.subscribe(AnimationStopped, lambda e: got.append(("stopped", e)))
    args = dict(run=1, design_digest="d", results={}, status={}, progress=1.0, message="")
    bus.publish(FastUpdated(**args))
    bus.publish(FastFinished(**args))
    assert [k for k, _ in got] == ["updated", "finished", "updated"]  # the most specific type first


def test_teach_swing_runs_the_twin_and_the_serial_leg_follows_its_frames(tab, wait_for):
    from decart_kin.conventions import SERIAL_ACTUATED_JOINTS
    from decart_kin.kinematics import forward_kinematics
    from decart_kin.serial import serial_fk

    s, teach = tab.session, tab.panels.teach
    frames: list[AnimationFrame] = []
    s.events.subscribe(AnimationFrame, frames.append)
    teach.b_swing.value = True  # a click runs the callback
    wait_for(lambda: teach.twin_frames >= 5, what="twin frames")
    assert s.animation_owner == "teach_twin"
    s.flush()  # while it plays, the speed table describes it
    assert "DecARt-S" in teach.speeds.content and "knee" in teach.speeds.content
    s.stop_animation()
    assert s.animation_owner is None
    tw = teach.twin
    assert teach.serial_leg is not None and teach.show_serial.value
    sole_d = forward_kinematics(s.design, tw.q_decart).position_m
    sole_s = serial_fk(s.design, tw.q_serial).position_m
    assert np.abs(sole_d - tw.sole_m).max() < 1e-9 and np.abs(sole_s - tw.sole_m).max() < 1e-9
    # the teaching point: DecARt's length motor turns less than DecARt-S's knee
    assert tw.peak_speed_serial_radps["knee"] > 1.3 * tw.peak_speed_decart_radps["leg_length"]
    # DecARt-S was drawn at the joints of the frames published
    last = frames[-1].serial_joints
    assert last is not None and all(teach.serial_leg.last_angles[n] == last[n] for n in SERIAL_ACTUATED_JOINTS)
    s.flush()  # once it ends, the peaks stay (issue 25: the table went with the animation, unread); no live row
    peaks = teach.speeds.content
    assert "Peak motor speeds" in peaks and "at t =" not in peaks
    knee_row = next(line for line in peaks.splitlines() if line.startswith("| leg-length motor"))
    assert f"{tw.peak_speed_serial_radps['knee']:.2f}" in knee_row
    assert f"{tw.peak_speed_decart_radps['leg_length']:.2f}" in knee_row
    # a pose from the sliders: DecARt-S puts its sole at DecARt's sole by its own IK
    from app.scene.target import Target

    s.set_target(Target(x=0.08, y=0.02, height=0.55, pitch=0.1))
    q_serial = [teach.serial_leg.last_angles[n] for n in SERIAL_ACTUATED_JOINTS]  # the angles it was drawn at
    assert np.allclose(serial_fk(s.design, q_serial).position_m, [0.08, 0.02, -0.55], atol=1e-9)


def test_fast_swing_replays_on_the_leg_and_loops_until_stopped(tab, wait_for):
    s, fast = tab.session, tab.panels.fast
    fast.play.value = True  # no result yet: refused with a note, the box unticks
    assert not fast.replay.playing and not fast.play.value and "Run FAST" in fast.replay_note.content
    finished: list[FastFinished] = []
    s.events.subscribe(FastFinished, finished.append)
    fast.runs.run()
    wait_for(lambda: finished, timeout_s=120, what="the FAST run")
    assert set(finished[-1].status.values()) == {"done"}
    result = fast.runs.results["DecARt"]
    traj = result.trajectory
    assert traj and traj.joints[3] == "leg_length"
    fast.speed.value = "1x"
    fast.play.value = True
    T = traj.duration_s
    wait_for(lambda: fast.replay.frames >= int(1.25 * 60 * (T + 0.5)) // 2, what="one loop of the replay")
    assert fast.replay.playing and s.last.source == "fast_replay" and fast.play.value
    rows = {tuple(np.round(r, 9)) for r in traj.q_rad}
    assert tuple(np.round(s.q, 9)) in rows  # the leg shows a pose of the trajectory
    fast.play.value = False
    n = fast.replay.frames
    time.sleep(0.2)
    assert fast.replay.frames == n and not fast.replay.playing


def test_a_new_animation_stops_the_previous_whoever_started_it(tab, wait_for):
    s, fast, teach = tab.session, tab.panels.fast, tab.panels.teach
    stopped: list[AnimationStopped] = []
    s.events.subscribe(AnimationStopped, stopped.append)
    finished: list[FastFinished] = []
    s.events.subscribe(FastFinished, finished.append)
    fast.runs.run()
    wait_for(lambda: finished, timeout_s=120, what="the FAST run")
    fast.play.value = True
    wait_for(lambda: fast.replay.frames > 3, what="replay frames")
    # Teach's one-motor animation replaces the replay: the FAST tab's box unticks, its frames stop
    teach.b_pitch.value = True
    assert s.animation_owner == "teach_motor"
    assert stopped[-1].owner == "fast_replay" and not stopped[-1].finished
    assert not fast.play.value and not fast.replay.playing
    n = fast.replay.frames
    time.sleep(0.2)
    assert fast.replay.frames == n
    # and the replay replaces Teach's animation
    fast.play.value = True
    assert s.animation_owner == "fast_replay" and stopped[-1].owner == "teach_motor"
    # a design change stops whatever plays (the motion belongs to the old design)
    s.set_design(s.design.with_values({"thigh_mass": 1.1}))
    assert s.animation_owner is None and stopped[-1].owner == "fast_replay" and not fast.play.value
