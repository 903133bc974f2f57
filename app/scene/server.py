"""The viser server of the explorer: one :class:`~app.scene.session.Session` per connected tab."""

from __future__ import annotations

import contextlib
import io
import logging
import threading

import viser

from ..state import ExplorerState
from .session import Session

log = logging.getLogger("decart.scene")
CAMERA_POSITION = (0.8, -0.95, -0.12)  #: [m] front-right of the leg, slightly below the hip
CAMERA_LOOK_AT = (0.05, 0.05, -0.4)


class ExplorerScene:
    """Starts viser on ``host:port`` (viser moves to the next free port silently: read :attr:`port`)."""

    def __init__(self, state: ExplorerState, host: str = "127.0.0.1", port: int = 8080):
        self.state = state
        self.host = host
        self.requested_port = port
        self.server: viser.ViserServer | None = None
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()

    @property
    def port(self) -> int:
        if self.server is None:
            raise RuntimeError("the 3D scene is not started yet (ExplorerScene.start)")
        return self.server.get_port()

    def start(self) -> ExplorerScene:
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints its own address box: one address is enough
            self.server = viser.ViserServer(
                host=self.host, port=self.requested_port, label="DecARt explorer", verbose=False
            )
        self.server.scene.set_up_direction("+z")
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
        client.camera.position = CAMERA_POSITION
        client.camera.look_at = CAMERA_LOOK_AT
        try:
            session = Session(client, self.state)
        except Exception:  # never leave a tab with a half-built scene silently
            log.exception("building the explorer for client %s failed", client.client_id)
            client.add_notification("Explorer error", "Building the scene failed; see the server log.", color="red")
            return
        with self._lock:
            self.sessions[client.client_id] = session

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def snapshot(self) -> list[dict]:
        """Each tab's pose (for ``GET /api/scene``)."""
        with self._lock:
            sessions = list(self.sessions.items())
        out = []
        for cid, s in sessions:
            u = s.last
            out.append(
                {
                    "client_id": cid,
                    "design_digest": s.design.digest(),
                    "q": list(u.q) if u else None,
                    "reached": u.reached.__dict__ if u else None,
                    "requested": u.requested.__dict__ if u else None,
                    "reachable": u.reachable if u else None,
                    "message": u.message if u else "",
                    "rods": getattr(_rods(s), "state", None),
                    "fast": {k: v for k, v in (getattr(_fast(s), "results", None) or {}).items()},
                    "fast_replay": {
                        "playing": bool(getattr(_fast(s), "replaying", False)),
                        "frames": int(getattr(_fast(s), "replay_frames", 0)),
                    },
                    "teach": {
                        "serial_shown": getattr(_teach(s), "serial_leg", None) is not None,
                        "twin_frames": int(getattr(_teach(s), "twin_frames", 0)),
                    },
                }
            )
        return out

    def stop(self) -> None:
        with self._lock:
            sessions = list(self.sessions.values())
            self.sessions.clear()
        for s in sessions:
            s.close()
        if self.server is not None:
            self.server.stop()
            self.server = None


def _rods(s: Session):
    from .rods_overlay import RodsOverlay

    return next((p for p in s.panels if isinstance(p, RodsOverlay)), None)


def _teach(s: Session):
    from .teach import TeachPanel

    return next((p for p in s.panels if isinstance(p, TeachPanel)), None)


def _fast(s: Session):
    from .fast_panel import FastPanel

    return next((p for p in s.panels if isinstance(p, FastPanel)), None)
