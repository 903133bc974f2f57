"""The pose path of a tab: gizmo drags and sliders drive the same IK; the leg's cheap pose equals the general one."""

from __future__ import annotations

import numpy as np
import pytest
import viser.transforms as vtf

from decart_kin.kinematics import forward_kinematics, ik_single, rotation_rpy


def test_gizmo_drag_drives_the_ik_like_the_sliders(tab):
    s, pose = tab.session, tab.panels.pose
    target = (0.06, -0.03, -0.58, 0.05, 0.12, -0.1)  # x, y, z [m], roll, pitch, yaw [rad]
    wxyz = vtf.SO3.from_matrix(rotation_rpy(np.array(target[3:]))).wxyz
    s.move_foot_target(target[:3], wxyz, "update")  # what a drag of the gizmo runs
    assert s.last.source == "gizmo" and s.last.reachable
    assert np.allclose(s.q, ik_single(s.design, *target), atol=1e-9)
    fk = forward_kinematics(s.design, np.array(s.q))
    assert np.allclose(fk.position_m, target[:3], atol=1e-9)
    q_gizmo = s.q
    # the same target through the sliders gives the same joints
    s.set_joints([0.0] * 6)
    s.flush()  # its read-outs (which move the target sliders) are drawn now, not between the assignments below
    for f, v in zip(("x", "y", "height", "roll", "pitch", "yaw"),
                    (target[0], target[1], -target[2], *target[3:]), strict=True):
        pose.target_sliders[f].value = v
    assert np.allclose(s.q, q_gizmo, atol=1e-9)
    # a drag out of reach stops the leg at the boundary; at release the gizmo snaps back onto the foot
    for phase in ("update", "end"):
        s.move_foot_target((0.0, 0.0, -0.95), wxyz, phase)
    assert not s.last.reachable and "out of reach" in s.last.message
    assert np.all(np.isfinite(s.q))
    assert np.allclose(s.gizmo.position, forward_kinematics(s.design, np.array(s.q)).position_m, atol=1e-6)


def test_cheap_pose_turns_every_frame_like_the_general_pose(tab):
    leg = tab.session.leg
    rng = np.random.default_rng(3)
    d = tab.session.design
    for _ in range(5):
        q = {j: rng.uniform(d.joints[j].lower, d.joints[j].upper) for j in leg.actuated}
        leg.set_joints(q)
        cheap = {n: np.array(h.wxyz) for n, h in leg.joint_frames}
        leg.set_joints_general(q)
        general = {n: np.array(h.wxyz) for n, h in leg.joint_frames}
        for n in cheap:  # the same rotation (a quaternion and its negative are the same)
            assert min(np.abs(cheap[n] - general[n]).max(), np.abs(cheap[n] + general[n]).max()) < 1e-9, n
    assert len(leg.moving) >= 6  # six actuated joints, plus mimic joints, take the cheap path


def test_the_leg_draws_the_links_where_pinocchio_puts_them(tab):
    """The scene frames composed from the root equal the URDF's forward kinematics (Pinocchio) at a pose."""
    import pinocchio as pin

    from decart_kin.conventions import ACTUATED_JOINTS
    from decart_kin.models import pinocchio_model

    s = tab.session
    q = np.array([0.1, -0.05, 0.3, -0.7, 0.05, -0.2])
    s.set_joints(q)
    model = pinocchio_model(s.design)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    handles = dict(s.leg.joint_frames)
    parents = {j.name: j.parent for j in s.leg.urdf.joint_map.values()}
    child_of = {j.child: j.name for j in s.leg.urdf.joint_map.values()}
    for joint in ACTUATED_JOINTS:
        T = np.eye(4)
        name = joint
        while name is not None:  # compose the frames from the joint up to the root link
            h = handles[name]
            M = np.eye(4)
            M[:3, :3] = vtf.SO3(np.array(h.wxyz)).as_matrix()
            M[:3, 3] = h.position
            T = M @ T
            name = child_of.get(parents[name])
        oMi = data.oMi[model.getJointId(joint)]
        assert np.allclose(T[:3, 3], oMi.translation, atol=1e-9), joint
        assert np.allclose(T[:3, :3], oMi.rotation, atol=1e-9), joint


def test_turned_wxyz_is_the_so3_product():
    """The plain-float joint turn equals viser's ``SO3(origin) @ SO3.exp(axis * angle)`` on random inputs."""
    from app.scene.quaternions import turned_wxyz

    rng = np.random.default_rng(11)
    for _ in range(200):
        o = rng.normal(size=4)
        o /= np.linalg.norm(o)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        a = rng.uniform(-2 * np.pi, 2 * np.pi)
        ref = (vtf.SO3(o) @ vtf.SO3.exp(axis * a)).wxyz
        got = np.array(turned_wxyz(tuple(o), tuple(axis), a))
        assert np.abs(got - ref).max() < 1e-14 or np.abs(got + ref).max() < 1e-14


def test_wxyz_from_matrix_gives_back_the_rotation():
    """The quaternion of a rotation matrix turns vectors as the matrix does (as viser reads wxyz)."""
    from app.scene.quaternions import wxyz_from_matrix

    rng = np.random.default_rng(12)
    for _ in range(200):
        R = vtf.SO3.exp(rng.uniform(-3.0, 3.0, 3)).as_matrix()
        q = np.array(wxyz_from_matrix(R))
        assert abs(np.linalg.norm(q) - 1.0) < 1e-12
        assert np.abs(vtf.SO3(q).as_matrix() - R).max() < 1e-12


def test_joint_mode_puts_the_gizmo_at_the_fk_of_the_pose_and_the_design(tab):
    """Joint-space posing keeps the gizmo on the sole: a new pose, and the same pose on a new design."""
    s = tab.session
    q1 = np.array([0.1, -0.05, 0.3, -0.7, 0.05, -0.2])
    q2 = np.array([-0.1, 0.05, -0.2, -1.0, -0.05, 0.1])
    for q in (q1, q2):
        s.set_joints(q)
        assert np.allclose(s.gizmo.position, forward_kinematics(s.design, q).position_m, atol=1e-9)
    old = forward_kinematics(s.design, q2).position_m
    s.set_design(s.design.with_values({"thigh_length": 1.1 * s.design.values()["thigh_length"]}))
    s.set_joints(q2)
    new = forward_kinematics(s.design, q2).position_m
    assert np.linalg.norm(new - old) > 0.01  # the longer thigh moves the sole: a stale FK would show
    assert np.allclose(s.gizmo.position, new, atol=1e-9)
    assert np.allclose([s.reached.x, s.reached.y, -s.reached.height], new, atol=1e-9)


def test_rods_knee_slider_reads_the_leg_length_after_a_pose_from_elsewhere(tab):
    """A pose from the Pose tab's sliders moves the Rods tab's knee slider to the new leg length (text thread)."""
    s, rods = tab.session, tab.panels.rods
    for height in (0.45, 0.70):
        tab.panels.pose.target_sliders["height"].value = height
        s.flush()  # what the text thread does within 1/20 s
        assert rods.knee.value == pytest.approx(min(max(s.q[3], rods.knee.min), rods.knee.max), abs=1e-3)
    q = list(s.q)
    rods.knee.value = q[3] - 0.2  # the knee slider itself: the pose follows it, and it keeps the typed value
    s.flush()
    assert s.q[3] == pytest.approx(q[3] - 0.2, abs=1e-12)
    assert rods.knee.value == pytest.approx(q[3] - 0.2, abs=1e-12)


def test_rod_stage_labels_show_the_loaded_rod_and_catch_up_when_they_show_again(tab):
    """Rod stage labels: one per stage without ankle roll, one per channel with it, always up to date.

    Without roll channel B's label reads for both; with roll each channel has its own, placed at its
    loaded rod's middle and reading its own margin, also after poses spent hidden.
    """
    from app.scene.rods_overlay import STAGE_LABELS, stage_text

    s, rods = tab.session, tab.panels.rods

    def check() -> int:
        shown = 0
        pts = np.asarray(rods.segments.points)
        for key, _stage, channel, front in STAGE_LABELS:
            h = rods.labels[key]
            if not h.visible:
                continue
            shown += 1
            k = front if np.asarray(rods.state.active).reshape(-1)[front] else front + 1
            np.testing.assert_allclose(h.position[[0, 2]], pts[k].mean(0)[[0, 2]], atol=1e-6)
            want = stage_text(rods.state, front, _stage, channel)
            assert h.text.split(":", 1)[1] == want.split(":", 1)[1]
        return shown

    q = np.array([0.0, 0.0, 0.1, -1.2, 0.0, 0.2])
    for j3 in (-1.2, -0.6, -1.6):  # no roll: the A labels hide while the leg moves
        q[3] = j3
        s.set_joints(q)
        assert check() == 2
    q[4] = 0.15  # roll: channels differ, all four show, where their rods are now
    s.set_joints(q)
    assert check() == 4


def test_glb_cache_gives_trimeshs_export_and_tells_meshes_apart():
    """The cached GLB of a link mesh is trimesh's own export; another shape or colour is another entry."""
    import io

    from app.scene.leg import glb_bytes
    from app.scene.urdf_scene import decart_urdf
    from decart_kin.design import default_design

    meshes = list(decart_urdf(default_design()).scene.geometry.values())
    assert len(meshes) >= 5
    for m in meshes:
        with io.BytesIO() as buf:
            m.export(buf, file_type="glb")
            assert glb_bytes(m) == buf.getvalue()
        assert glb_bytes(m) is glb_bytes(m.copy())  # the same content: the cached bytes
    m = meshes[0].copy()
    first = glb_bytes(m)
    m.apply_translation((0.0, 0.0, 0.01))
    moved = glb_bytes(m)
    assert moved != first
    m.visual.face_colors = (10, 20, 30, 255)
    assert glb_bytes(m) not in (first, moved)


def test_a_knee_drag_before_the_text_flush_keeps_the_knee_slider(tab):
    """The text thread took a pose's read-out and waits for the lock; a knee drag then wins (no stale value)."""
    import threading
    import time

    s, rods = tab.session, tab.panels.rods
    tab.panels.pose.target_sliders["height"].value = 0.70  # queues the read-out of this pose's leg length
    with s.lock:  # the pose path is busy; the text thread takes what is queued and waits for the lock
        flusher = threading.Thread(target=s.flush)
        flusher.start()
        deadline = time.monotonic() + 10.0
        while s._pending and time.monotonic() < deadline:  # white box: wait until the flush has taken its work
            time.sleep(0.005)
        assert not s._pending, "the flush did not take the queued read-out"
        dragged = s.q[3] - 0.3
        rods.knee.value = dragged  # the user's drag, before that read-out is drawn
    flusher.join(10.0)
    assert s.q[3] == pytest.approx(dragged, abs=1e-12)
    assert rods.knee.value == pytest.approx(dragged, abs=1e-12)
