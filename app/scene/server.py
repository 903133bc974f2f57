"""The viser server of the explorer: for each connected tab a :class:`Session`, then its panels.

:meth:`ExplorerScene.snapshot` reports what each tab shows (typed
:class:`TabSnapshot` objects; the API turns them into JSON).
"""

from __future__ import annotations

import contextlib
import io
import logging
import threading
from dataclasses import dataclass, field
from typing import Any

import viser

from decart_kin.fast import FastResult
from decart_kin.rods import RodState

from ..state import ExplorerState
from ..viser_guard import ClientGuard, guard_client
from ..viser_port import BROWSER_BLOCKED_PORTS, ViserPortError, bind_problem, candidate_ports, no_free_port_message
from .events import LegName
from .panels import Panels, build_panels
from .session import Session
from .target import PoseUpdate

log = logging.getLogger("decart.scene")
CAMERA_POSITION = (0.8, -0.95, -0.12)  #: [m] front-right of the leg, slightly below the hip
CAMERA_LOOK_AT = (0.05, 0.05, -0.4)


@dataclass(frozen=True)
class Tab:
    """One connected tab: its session and the panels built from it."""

    session: Session
    panels: Panels


@dataclass(frozen=True)
class TabSnapshot:
    """What one tab shows now.

    Attributes:
        client_id: viser's id of the tab.
        design_digest: digest of the tab's design.
        pose: the latest pose (None before the first).
        rods: the rod linkage at that pose (None when the solver refused it).
        fast: each leg's result of the latest FAST run (None until done).
        fast_run_digest: the design digest the FAST run was for.
        replay_playing, replay_frames: the FAST replay on the leg.
        serial_shown, twin_frames: Teach's DecARt-S beside DecARt and its twin swing.
        design_values: every flat key of the tab's design. design_changes: designs set since it opened.
        refusals: design changes the Design tab refused. design_message: that tab's last message.
        error: why this tab could not be read (its other fields keep their empty defaults); None when it could.
        lesson_step: the lesson step shown (0: none); labels: the texts of the 3D labels shown.
        camera: (position, look_at) [m] of the browser's camera as it last reported it (None: not known).
        walk: the Walk tab's live walk (``WalkPanel.snapshot()``; None: no Walk tab).
    """

    client_id: int
    design_digest: str = ""
    pose: PoseUpdate | None = None
    rods: RodState | None = None
    fast: dict[LegName, FastResult | None] = field(default_factory=dict)
    fast_run_digest: str = ""
    replay_playing: bool = False
    replay_frames: int = 0
    serial_shown: bool = False
    twin_frames: int = 0
    design_values: dict[str, float] = field(default_factory=dict)
    design_changes: int = 0
    refusals: int = 0
    design_message: str = ""
    error: str | None = None
    lesson_step: int = 0
    labels: tuple[str, ...] = ()
    camera: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    walk: dict[str, Any] | None = None


def _client_camera(target: object) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """(position, look_at) [m] of a tab's browser camera, as the browser last reported it."""
    if not isinstance(target, viser.ClientHandle):
        return None
    cam = target.camera
    try:
        return tuple(float(v) for v in cam.position), tuple(float(v) for v in cam.look_at)
    except AssertionError:  # viser asserts until the browser has reported its camera once
        return None


class ExplorerScene:
    """Starts viser on loopback, on a port browsers refuse to open (:mod:`app.viser_port`; read :attr:`port`)."""

    def __init__(self, state: ExplorerState, host: str = "127.0.0.1", port: int | None = None):
        """Remember where to serve (``port`` None: the first free browser-blocked port); :meth:`start` starts viser.

        Raises:
            ViserPortError: ``port`` is not a port browsers refuse to open.
        """
        self.state = state
        self.host = host
        self.requested_port = port
        self.candidates = candidate_ports(port)
        self.server: viser.ViserServer | None = None
        self.tabs: dict[int, Tab] = {}
        self._guards: dict[int, ClientGuard] = {}  #: each tab's websocket guard (:mod:`app.viser_guard`)
        self._lock = threading.Lock()

    @property
    def port(self) -> int:
        """The port viser listens on."""
        if self.server is None:
            raise RuntimeError("the 3D scene is not started yet (ExplorerScene.start)")
        return self.server.get_port()

    def start(self) -> ExplorerScene:
        """Start viser and build a tab's explorer on every connection.

        Raises:
            ViserPortError: none of the candidate ports is free.
        """
        for port in self.candidates:
            if bind_problem(port, self.host) is not None:
                continue
            with contextlib.redirect_stdout(io.StringIO()):  # viser prints its own address box: not for users
                server = viser.ViserServer(host=self.host, port=port, label="DecARt explorer", verbose=False)
            if server.get_port() in BROWSER_BLOCKED_PORTS:
                self.server = server
                break
            # taken meanwhile: viser moved on silently to a port browsers would open
            with contextlib.redirect_stdout(io.StringIO()):
                server.stop()
        else:
            raise ViserPortError(no_free_port_message(self.candidates))
        self.server.scene.set_up_direction("+z")
        # Software WebGL (no GPU) spends seconds a frame on shadow maps: light the leg without them.
        self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        # ... and without the HDRI environment map (a download plus a prefiltering pass on the CPU).
        self.server.scene.configure_environment_map(hdri=None)
        cam = self.server.initial_camera
        cam.position = CAMERA_POSITION
        cam.look_at = CAMERA_LOOK_AT
        self.server.gui.configure_theme(control_width="large", dark_mode=False, show_share_button=False)
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        self.state.viser_port = self.port
        self.state.viser_host = self.host
        return self

    def _connect(self, client: viser.ClientHandle) -> None:
        if not self._connected(client):  # gone before its turn on the thread pool: build nothing
            return
        guard = guard_client(client)  # before any input exists: every upload, GUI value and camera pose is checked
        client.camera.position = CAMERA_POSITION
        client.camera.look_at = CAMERA_LOOK_AT
        session = None
        try:
            session = Session(client, self.state)
            tab = Tab(session, build_panels(session))
        except Exception:  # never leave a tab with a half-built scene silently
            if session is not None:
                session.close()
            if not self._connected(client):  # the tab left while it was being built: nothing to report
                return
            log.exception("building the explorer for client %s failed", client.client_id)
            client.add_notification("Explorer error", "Building the scene failed; see the server log.", color="red")
            return
        with self._lock:
            # viser forgets a client before it calls _disconnect: a tab that left while it was being built is
            # not connected any more here, and _disconnect (which takes this lock) found no tab to close
            alive = self._connected(client)
            if alive:
                self.tabs[client.client_id] = tab
                self._guards[client.client_id] = guard
        if not alive:
            session.close()

    def _connected(self, client: viser.ClientHandle) -> bool:
        server = self.server
        return server is not None and client.client_id in server.get_clients()

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            tab = self.tabs.pop(client.client_id, None)
            guard = self._guards.pop(client.client_id, None)
        if guard is not None:
            guard.forget_uploads()
        if tab is not None:
            tab.session.close()

    def snapshot(self) -> list[TabSnapshot]:
        """Each tab's pose, rods, FAST results, replay and Teach state (for ``GET /api/scene``)."""
        with self._lock:
            tabs = list(self.tabs.items())
        out = []
        for cid, tab in tabs:
            try:
                out.append(self._snapshot(cid, tab))
            except Exception as exc:  # one broken tab is reported as such, never an error for everyone
                log.exception("reading tab %s failed", cid)
                out.append(TabSnapshot(client_id=cid, error=f"this tab could not be read: {type(exc).__name__}"))
        return out

    @staticmethod
    def _snapshot(cid: int, tab: Tab) -> TabSnapshot:
        s, p = tab.session, tab.panels
        with s.lock:
            return TabSnapshot(
                client_id=cid,
                design_digest=s.design.digest(),
                pose=s.last,
                rods=p.rods.state,
                fast=dict(p.fast.runs.results),
                fast_run_digest=p.fast.runs.design_digest,
                replay_playing=p.fast.replay.playing,
                replay_frames=p.fast.replay.frames,
                serial_shown=p.teach.serial_leg is not None,
                twin_frames=p.teach.twin_frames,
                design_values=s.design.values(),
                design_changes=s.design_changes,
                refusals=p.design.refusals,
                design_message=str(p.design.message.content),
                lesson_step=p.teach.lesson.step,
                labels=p.teach.scene.visible_labels(),
                camera=_client_camera(s.target),
                walk=None if p.walk is None else p.walk.snapshot(),
            )

    def stop(self) -> None:
        """Close every tab's session and stop viser."""
        with self._lock:
            tabs = list(self.tabs.values())
            self.tabs.clear()
            self._guards.clear()
        for tab in tabs:
            tab.session.close()
        if self.server is not None:
            self.server.stop()
            self.server = None


__all__ = ["ExplorerScene", "Tab", "TabSnapshot"]
