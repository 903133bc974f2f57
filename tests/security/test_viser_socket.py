"""Issue 21 items 4, 5, 8: what a tab's websocket sends to viser is bounded and checked; every tab is reclaimed.

The hostile client is a raw websocket client speaking viser's protocol (msgpack messages) to the app's
viser server, as a script would: no browser, no client page.
"""

from __future__ import annotations

import gc
import logging
import math
import time

import msgspec
import psutil
import pytest
import viser
import websockets.sync.client
from viser import _messages

from app.viser_guard import MAX_TEXT_CHARS, MAX_UPLOAD_BYTES

CAMERA = _messages.ViewerCameraMessage(wxyz=(1.0, 0.0, 0.0, 0.0), position=(0.8, -0.9, -0.1), fov=1.0, near=0.01,
                                       far=100.0, image_height=600, image_width=800, look_at=(0.0, 0.0, -0.4),
                                       up_direction=(0.0, 0.0, 1.0))


def _bytes(message: _messages.Message) -> bytes:
    return msgspec.msgpack.encode(message.as_serializable_dict())


def _raw(type_name: str, **fields) -> bytes:
    """A message as a hostile client writes it: any field values, not only those of the dataclass's types."""
    return msgspec.msgpack.encode({"type": type_name, **fields})


@pytest.fixture()
def scene():
    """The app with its 3D scene (viser on loopback); yields (explorer scene, API client)."""
    from fastapi.testclient import TestClient

    from app.main import create_app

    app = create_app(scene=True)
    with TestClient(app, base_url="http://127.0.0.1") as client:
        yield app.state.scene, client


def _connect(scene):
    return websockets.sync.client.connect(f"ws://127.0.0.1:{scene.port}", subprotocols=[f"viser-v{viser.__version__}"],
                                          max_size=None, compression=None, open_timeout=20)


def _wait(pred, timeout_s: float = 120.0, what: str = "the condition"):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = pred()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _open_tab(scene):
    """A connected raw client whose tab is built; returns (websocket, tab)."""
    before = set(scene.tabs)
    ws = _connect(scene)
    ws.send(_bytes(CAMERA))  # viser counts a client as connected from its first camera message
    new = _wait(lambda: set(scene.tabs) - before, what="the tab to be built")
    (cid,) = new
    return ws, scene.tabs[cid]


def _open_sessions():
    from app.scene.session import Session

    gc.collect()
    return [o for o in gc.get_objects() if isinstance(o, Session) and not o.closed]


# -- item 5 -------------------------------------------------------------------------------------------------------
def test_a_tab_whose_client_leaves_at_once_is_reclaimed(scene):
    scene, _client = scene
    for _ in range(6):
        ws = _connect(scene)
        ws.send(_bytes(CAMERA))
        ws.close()  # gone while its tab is being built
    time.sleep(1.0)  # the connect callbacks run on viser's thread pool
    _wait(lambda: not scene.tabs and not _open_sessions(), timeout_s=180,
          what=f"every tab reclaimed (tabs {sorted(scene.tabs)}, sessions open {len(_open_sessions())})")
    ws, tab = _open_tab(scene)  # a client that stays still gets its tab
    assert not tab.session.closed
    ws.close()
    _wait(lambda: not scene.tabs and tab.session.closed, what="the tab closed with its client")


# -- item 4 -------------------------------------------------------------------------------------------------------
def _upload_uuid(tab) -> str:
    return tab.panels.fast.robot.upload._impl.uuid


def test_an_upload_declaring_too_much_is_refused_and_nothing_is_buffered(scene):
    scene, client = scene
    ws, tab = _open_tab(scene)
    gui = tab.session.gui
    button = _upload_uuid(tab)
    me = psutil.Process()
    ws.send(_raw("FileTransferStartUpload", source_component_uuid=button, transfer_uuid="huge", filename="x.urdf",
                 mime_type="", part_count=10**9, size_bytes=10**15))
    part = b"\x00" * (8 * 2**20)
    rss0 = me.memory_info().rss
    for k in range(24):
        ws.send(_raw("FileTransferPart", source_component_uuid=button, transfer_uuid="huge", part_index=k,
                     content=part))
    client.get("/api/health")  # the messages before it are handled
    time.sleep(1.0)
    grown = me.memory_info().rss - rss0
    assert "huge" not in gui._current_file_upload_states
    assert grown < 64 * 2**20, f"the server grew by {grown / 2**20:.0f} MB from 192 MB of refused parts"
    ws.close()


def test_an_upload_sending_more_than_it_declared_is_dropped_as_it_arrives(scene):
    scene, _client = scene
    ws, tab = _open_tab(scene)
    gui = tab.session.gui
    button = _upload_uuid(tab)
    ws.send(_raw("FileTransferStartUpload", source_component_uuid=button, transfer_uuid="liar", filename="x.urdf",
                 mime_type="", part_count=4, size_bytes=1000))
    _wait(lambda: "liar" in gui._current_file_upload_states, what="the upload to start")
    ws.send(_raw("FileTransferPart", source_component_uuid=button, transfer_uuid="liar", part_index=0,
                 content=b"\x00" * (8 * 2**20)))
    _wait(lambda: "liar" not in gui._current_file_upload_states, timeout_s=10,
          what="the transfer dropped at its first oversize part")
    ws.close()


def test_a_real_upload_still_arrives(scene):
    from tests.test_fast_errors import two_link

    scene, _client = scene
    ws, tab = _open_tab(scene)
    robot = tab.panels.fast.robot
    data = two_link().encode()
    half = len(data) // 2
    ws.send(_raw("FileTransferStartUpload", source_component_uuid=_upload_uuid(tab), transfer_uuid="ok",
                 filename="leg.urdf", mime_type="", part_count=2, size_bytes=len(data)))
    for k, chunk in enumerate((data[:half], data[half:])):
        ws.send(_raw("FileTransferPart", source_component_uuid=_upload_uuid(tab), transfer_uuid="ok", part_index=k,
                     content=chunk))
    _wait(lambda: robot._file is not None, timeout_s=60, what="the uploaded file to be accepted")
    assert robot._file == ("leg.urdf", data.decode())
    assert MAX_UPLOAD_BYTES >= 16 * 2**20  # a study's results file still fits
    ws.close()


# -- item 8 -------------------------------------------------------------------------------------------------------
BAD_VALUES = [math.nan, math.inf, -math.inf, 1e300, [["a"], "b"], "x" * 100_000, {"a": 1}, None]


def test_every_gui_input_refuses_bad_values_at_the_boundary(scene, caplog, capfd):
    scene, client = scene
    ws, tab = _open_tab(scene)
    gui = tab.session.gui
    handles = dict(gui._gui_input_handle_from_uuid)
    assert len(handles) > 30  # every input of every tab panel
    before = {u: repr(h._impl.value) for u, h in handles.items()}
    caplog.set_level(logging.INFO)
    capfd.readouterr()
    sent = 0
    for uuid in handles:
        for bad in BAD_VALUES:
            ws.send(_raw("GuiUpdateMessage", uuid=uuid, updates={"value": bad}))
            sent += 1
        ws.send(_raw("GuiUpdateMessage", uuid=uuid, updates={"disabled": True, "label": "x" * 100_000}))
        sent += 1
    assert client.get("/api/scene").status_code == 200
    guard = scene._guards[tab.session.target.client_id]
    _wait(lambda: guard.refused >= sent, timeout_s=60, what=f"{sent} messages refused (so far {guard.refused})")
    after = {u: repr(h._impl.value) for u, h in handles.items()}
    assert after == before  # no input took a bad value
    out, err = capfd.readouterr()
    assert "Traceback" not in out + err, (out + err)[:2000]
    lines = [r for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(lines) <= 4 * 3, [r.getMessage()[:120] for r in lines]  # one per kind and second, not per message
    assert all("Traceback" not in r.getMessage() and r.exc_info is None for r in lines)
    r = client.get("/api/scene")
    assert r.status_code == 200
    assert len(r.content) < 1_000_000  # no 100 kB string reached a tab's state
    ws.close()


def test_a_valid_gui_value_still_reaches_its_input(scene):
    scene, _client = scene
    ws, tab = _open_tab(scene)
    robot = tab.panels.fast.robot
    ws.send(_raw("GuiUpdateMessage", uuid=robot.foot._impl.uuid, updates={"value": "toe"}))
    _wait(lambda: robot.foot.value == "toe", timeout_s=30, what="the text input to take the value")
    long = "y" * (MAX_TEXT_CHARS + 1)
    ws.send(_raw("GuiUpdateMessage", uuid=robot.foot._impl.uuid, updates={"value": long}))
    time.sleep(0.5)
    assert robot.foot.value == "toe"
    ws.close()


def test_a_camera_pose_with_nan_is_refused(scene):
    scene, client = scene
    ws, tab = _open_tab(scene)
    bad = CAMERA.as_serializable_dict() | {"position": [math.nan, 0.0, 0.0], "look_at": [math.inf, 0.0, 0.0]}
    ws.send(msgspec.msgpack.encode(bad))
    time.sleep(0.5)
    r = client.get("/api/scene")
    assert r.status_code == 200, r.text[:300]
    assert "NaN" not in r.text and "Infinity" not in r.text, r.text[:300]
    assert all(math.isfinite(v) for v in tab.session.target.camera.position)
    ws.close()


def test_scene_messages_with_nan_are_refused_and_plain_ones_pass(scene):
    scene, _client = scene
    ws, tab = _open_tab(scene)
    guard = scene._guards[tab.session.target.client_id]
    before = guard.refused
    bad = [
        _raw("SceneNodeClickMessage", name="/study_map", instance_index=None, ray_origin=[math.nan, 0.0, 0.0],
             ray_direction=[0.0, 0.0, -1.0], screen_pos=[0.5, 0.5], modifier=None, owner=""),
        _raw("SceneNodeClickMessage", name="/study_map", instance_index=10**18, ray_origin=[0.0, 0.0, 1.0],
             ray_direction=[0.0, 0.0, -1.0], screen_pos=[0.5, 0.5], modifier=None, owner=""),
        _raw("TransformControlsUpdateMessage", name="/target", wxyz=[1.0, 0.0, 0.0, math.inf],
             position=[0.0, 0.0, 0.0], owner=""),
        _raw("GuiButtonHoldMessage", uuid="x" * 100_000, frequency=1.0),
    ]
    for m in bad:
        ws.send(m)
    _wait(lambda: guard.refused >= before + len(bad), timeout_s=30, what="the scene messages refused")
    ws.send(_raw("SceneNodeClickMessage", name="/nothing", instance_index=None, ray_origin=[0.0, 0.0, 1.0],
                 ray_direction=[0.0, 0.0, -1.0], screen_pos=[0.5, 0.5], modifier=None, owner=""))
    time.sleep(0.5)
    assert guard.refused == before + len(bad)  # a plain click is not refused
    ws.close()
