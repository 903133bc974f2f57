"""Issue 13 leftover: drag the foot-target gizmo with the mouse, as a person does, and read what the leg did.

The gizmo's place on the screen comes from the camera the server gives every tab (the Teach tab's
three-quarter preset, :func:`app.scene.camera.preset_view`, +z up, viser's default 75° vertical field of
view, the canvas's aspect) and the foot target the server reports: a pinhole projection of the gizmo's
centre and of a point on its x arrow. The test presses the mouse on the arrow,
moves it along the arrow's direction on the screen, releases, and checks that the tab's IK target moved
forward (x grew, y and height nearly kept), that the joints changed and satisfy forward kinematics, and that
the Pose panel's read-out shows the new sole position.
"""

from __future__ import annotations

import re
import time

import numpy as np

from app.scene.camera import CameraView, preset_view
from decart_kin.design import default_design
from decart_kin.kinematics import forward_kinematics

from .helpers import MARKS, SHOTS, screen_point, session_of, visible_text, wait

pytestmark = MARKS

GIZMO_SCALE = 0.18  #: [m] app/scene/session.py's add_transform_controls(scale=...)


def tab_camera(box: dict) -> CameraView:
    """The camera a new tab opens with (the Teach tab sets its three-quarter view when the panels are built)."""
    d = default_design()
    view, _ = preset_view("three_quarter", d.ankle_reach_m[1] + d.l4, False, aspect=box["width"] / box["height"])
    return view


def project(p: np.ndarray, box: dict) -> tuple[float, float]:
    """Screen pixel of world point ``p`` [m] for the tab's camera, in a canvas at ``box`` (x, y, width, height)."""
    view = tab_camera(box)
    return screen_point(p, view.position, view.look_at, box)


def _sole(page) -> tuple[float, float, float]:
    """The sole position the Pose panel reads out (x, y, height [m])."""
    text = page.locator("p").filter(has_text=re.compile(r"^Sole x")).filter(visible=True).first.inner_text()
    m = re.search(r"x ([+-]?\d+\.\d+) y ([+-]?\d+\.\d+) height ([+-]?\d+\.\d+)", text)
    assert m, text
    return float(m[1]), float(m[2]), float(m[3])


def test_dragging_the_gizmo_moves_the_foot_target(page, server):
    visible_text(page, "Reachable").wait_for(timeout=20_000)
    box = page.locator("canvas").first.bounding_box()
    want = tab_camera(box)

    def camera_there() -> bool:  # the browser reports its camera where the projection below assumes it
        cam = session_of(server, page).get("camera")
        return bool(cam) and np.allclose(cam["position"], want.position, atol=1e-3) and np.allclose(
            cam["look_at"], want.look_at, atol=1e-3)

    wait(camera_there, "the browser's camera at the three-quarter preset", timeout_s=60.0)
    time.sleep(0.3)  # a last frame drawn with it
    before = session_of(server, page)
    req = before["requested"]
    centre = np.array([req["x"], req["y"], -req["height"]])  # the gizmo sits on the sole target
    c = project(centre, box)
    on_arrow = project(centre + [0.75 * GIZMO_SCALE, 0, 0], box)  # a point on the x (forward) arrow's shaft
    tip = project(centre + [GIZMO_SCALE, 0, 0], box)
    direction = np.subtract(tip, c) / np.linalg.norm(np.subtract(tip, c))
    page.screenshot(path=str(SHOTS / "gizmo_before_drag.png"))
    page.mouse.move(*on_arrow)
    time.sleep(0.3)
    page.mouse.down()
    for k in range(1, 13):  # a person's drag: 60 px along the arrow, in steps
        page.mouse.move(on_arrow[0] + 5 * k * direction[0], on_arrow[1] + 5 * k * direction[1])
        time.sleep(0.05)
    page.mouse.up()

    def moved() -> dict | None:
        s = session_of(server, page)
        return s if s["requested"] and s["requested"]["x"] > req["x"] + 0.01 else None

    after = wait(moved, "the foot target to move forward after the drag", timeout_s=20.0)
    dx = after["requested"]["x"] - req["x"]
    assert abs(after["requested"]["y"] - req["y"]) < 0.2 * dx, (req, after["requested"])
    assert abs(after["requested"]["height"] - req["height"]) < 0.2 * dx, (req, after["requested"])
    assert 0.01 < dx < 0.3, dx  # a 60 px drag moves the foot centimetres, not metres
    # the leg followed: new joints, whose forward kinematics put the sole at the reached pose
    assert after["reachable"], after["message"]
    q = np.array(after["q"])
    assert np.linalg.norm(q - np.array(before["q"])) > 1e-3
    fk = forward_kinematics(default_design(), q).position_m
    reached = after["reached"]
    assert np.allclose(fk, [reached["x"], reached["y"], -reached["height"]], atol=1e-6)
    assert np.allclose(fk, [after["requested"]["x"], after["requested"]["y"], -after["requested"]["height"]],
                       atol=1e-6)
    # and the panel says so
    wait(lambda: abs(_sole(page)[0] - reached["x"]) < 1.5e-3, "the panel's sole read-out at the new x")
    time.sleep(0.5)
    page.screenshot(path=str(SHOTS / "gizmo_after_drag.png"))
