"""A guard on what a tab's websocket may send to viser: bounded uploads, validated GUI inputs and camera poses.

viser (1.1.1) takes a client's messages as they come: an upload's declared size and part count, every
part it sends (buffered until the transfer completes or the tab closes), any property of any GUI input
(``value`` cast with ``type(current)(new)``: NaN, lists, 100 kB strings) and any camera pose. A hostile
client grew the server by 850 MB in 5 s with one upload, and filled the log with tracebacks from bad GUI
values. :func:`guard_client` wraps the handlers of one client's connection (our boundary; viser's code is
not changed) before any of the tab's inputs exist:

* **uploads**: a declared size over :data:`MAX_UPLOAD_BYTES`, a part count that cannot match it, or more than
  :data:`MAX_OPEN_UPLOADS` transfers open at once is refused at the start; the bytes of each transfer are
  counted as they arrive and a transfer sending more than it declared is dropped (its buffered parts freed);
* **GUI inputs**: a message may set only ``value``, of the input's own kind: a finite number (of magnitude
  at most :data:`MAX_NUMBER`; the input's own range is the panel's to apply, as it clamps and says so),
  a bool, a string of at most :data:`MAX_TEXT_CHARS` characters (one of the options for a dropdown), a
  tuple of the input's length;
* **camera**: every number of a camera message finite;
* **any other message** (scene clicks, pointer rays, drags, gizmos, forms): every field None, a bool, a
  short string, a finite number or a short list of those.

A refused message is dropped: the tab is told (a notification) and the log gets one line, each at most
once per kind and client per :data:`NOTICE_EVERY_S`.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from typing import Any, Final

import viser
from viser import _messages

log = logging.getLogger("decart.viser")

MAX_UPLOAD_BYTES: Final = 16 * 2**20  #: largest upload [bytes] (a study's results.parquet; models: 1.5 MB)
MAX_UPLOAD_PARTS: Final = 4096  #: parts of one upload (viser's client sends 512 kB parts: 32 for 16 MB)
MAX_OPEN_UPLOADS: Final = 2  #: uploads one tab may have in flight at once
MAX_TEXT_CHARS: Final = 4096  #: longest text a GUI input takes [characters]
MAX_NUMBER: Final = 1e12  #: largest magnitude of a GUI number (no input of the explorer comes near)
NOTICE_EVERY_S: Final = 1.0  #: at most one notice (log line, notification) per kind and client this often [s]


class Refused(Exception):
    """A client message the guard drops; the message says why (for the tab and the log)."""


class ClientGuard:
    """The state of one client's guard: its open uploads and when each kind of notice was last given."""

    def __init__(self, client: viser.ClientHandle):
        """Guard ``client`` (see :func:`guard_client`)."""
        self.client = client
        self.uploads: dict[str, list[int]] = {}  #: transfer uuid -> [declared bytes, parts, received bytes, parts got]
        self.refused = 0  #: messages dropped so far
        self._last: dict[str, float] = {}
        self._lock = threading.Lock()

    # -- notices ---------------------------------------------------------------------------------------
    def notice(self, kind: str, why: str) -> None:
        """Count a refusal; tell the tab and the log, at most once per kind per :data:`NOTICE_EVERY_S`."""
        now = time.monotonic()
        with self._lock:
            self.refused += 1
            if now - self._last.get(kind, -math.inf) < NOTICE_EVERY_S:
                return
            self._last[kind] = now
        log.warning("tab %s: refused %s: %s", self.client.client_id, kind, why)
        try:
            self.client.add_notification("Input refused", why[:300], color="red", auto_close_seconds=5.0)
        except Exception:  # noqa: BLE001 - the tab may be closing: the refusal stands anyway
            pass

    # -- uploads -----------------------------------------------------------------------------------------
    def upload_start(self, message: _messages.FileTransferStartUpload, gui: Any) -> None:
        """Refuse an upload that declares too much, an impossible part count, or one too many at once."""
        if gui._gui_input_handle_from_uuid.get(message.source_component_uuid) is None:
            raise Refused("an upload to no upload button of this tab")
        size, parts = message.size_bytes, message.part_count
        if not isinstance(size, int) or not isinstance(parts, int) or isinstance(size, bool):
            raise Refused("an upload without a whole size and part count")
        if size < 0 or size > MAX_UPLOAD_BYTES:
            raise Refused(f"an upload of {size} bytes; at most {MAX_UPLOAD_BYTES >> 20} MB")
        if parts < 0 or parts > MAX_UPLOAD_PARTS or (size == 0) != (parts == 0) or parts > size > 0:
            raise Refused(f"an upload of {size} bytes in {parts} parts; at most {MAX_UPLOAD_PARTS} parts, each "
                          f"at least 1 byte")
        with self._lock:
            for stale in [t for t in self.uploads if t not in gui._current_file_upload_states]:
                del self.uploads[stale]  # viser finished or dropped it (e.g. its button was removed)
            if len(self.uploads) >= MAX_OPEN_UPLOADS:
                raise Refused(f"more than {MAX_OPEN_UPLOADS} uploads at once")
            if parts:
                self.uploads[message.transfer_uuid] = [size, parts, 0, 0]

    def upload_part(self, message: _messages.FileTransferPart, gui: Any) -> None:
        """Count a part's bytes; drop the transfer (and what viser holds of it) once it exceeds its size."""
        with self._lock:
            state = self.uploads.get(message.transfer_uuid)
            if state is None:
                raise Refused("a part of an upload that was not started or was dropped")
            content = message.content
            n = len(content) if isinstance(content, bytes | bytearray | memoryview) else -1
            if n < 0:
                raise Refused("an upload part without bytes")
            state[2] += n
            state[3] += 1
            over = state[2] > state[0] or state[3] > state[1]
            if over or state[3] == state[1]:
                del self.uploads[message.transfer_uuid]
        if over:
            gui._current_file_upload_states.pop(message.transfer_uuid, None)  # free the parts viser buffered
            raise Refused(f"an upload sending more than the {state[0]} bytes in {state[1]} parts it declared")

    def forget_uploads(self) -> None:
        """Drop the record of open uploads (the tab closed; viser drops its buffers itself)."""
        with self._lock:
            self.uploads.clear()

    # -- GUI inputs and camera -------------------------------------------------------------------------
    def gui_update(self, message: _messages.GuiUpdateMessage, gui: Any) -> None:
        """Refuse a GUI update that is not a valid ``value`` of its input."""
        handle = gui._gui_input_handle_from_uuid.get(message.uuid) if isinstance(message.uuid, str) else None
        if handle is None:
            return  # viser ignores it too
        updates = message.updates
        if not isinstance(updates, dict) or set(updates) != {"value"}:
            keys = sorted(map(str, updates))[:3] if isinstance(updates, dict) else []
            raise Refused(f"a GUI message setting {keys or 'nothing'}; a tab may set an input's value only")
        impl = handle._impl
        label = str(getattr(impl.props, "label", "") or "an input")[:60]
        check_value(label, impl.value, updates["value"], impl.props)

    def camera(self, message: _messages.ViewerCameraMessage) -> None:
        """Refuse a camera pose with a number that is not finite (or not a number)."""
        for name in ("wxyz", "position", "look_at", "up_direction", "fov", "near", "far", "image_height",
                     "image_width"):
            value = getattr(message, name, None)
            values = value if isinstance(value, tuple | list) else (value,)
            if not all(_finite_number(v) for v in values):
                raise Refused(f"a camera pose whose {name} is not finite")

    @staticmethod
    def fields(message: Any) -> None:
        """Refuse a scene message (click, pointer, drag, gizmo, ...) with a field no browser sends.

        Every field must be None, a bool, a string of at most :data:`MAX_TEXT_CHARS` characters, a
        finite number of magnitude at most :data:`MAX_NUMBER`, or a short list of those (a ray through
        NaN made a click on the study map raise in its handler).
        """
        import dataclasses

        for f in dataclasses.fields(message):
            if not _plain(getattr(message, f.name, None)):
                raise Refused(f"a {type(message).__name__} whose {f.name} is not a finite number, text or list")


def _plain(v: object, depth: int = 0) -> bool:
    if v is None or isinstance(v, bool):
        return True
    if isinstance(v, str):
        return len(v) <= MAX_TEXT_CHARS
    if isinstance(v, int | float):
        return _finite_number(v)
    if isinstance(v, list | tuple):
        return depth < 3 and len(v) <= 64 and all(_plain(x, depth + 1) for x in v)
    return False


def _finite_number(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and abs(v) <= MAX_NUMBER


def check_value(label: str, current: object, new: object, props: object) -> None:
    """Refuse ``new`` unless it is a valid value of an input whose value is ``current`` (see the module docstring)."""
    if isinstance(current, bool):
        if not isinstance(new, bool):
            raise Refused(f"{label}: {_show(new)} is not true or false")
    elif isinstance(current, int | float):
        if not _finite_number(new):  # the input's own range is the panel's to apply: it clamps and says so
            raise Refused(f"{label}: {_show(new)} is not a finite number of magnitude at most {MAX_NUMBER:g}")
    elif isinstance(current, str):
        if not isinstance(new, str):
            raise Refused(f"{label}: {_show(new)} is not text")
        if len(new) > MAX_TEXT_CHARS:
            raise Refused(f"{label}: {len(new)} characters; at most {MAX_TEXT_CHARS}")
        options = getattr(props, "options", None)
        if isinstance(options, tuple) and new not in options:
            raise Refused(f"{label}: {_show(new)} is not one of its {len(options)} choices")
    elif isinstance(current, tuple):
        if not isinstance(new, list | tuple) or len(new) != len(current):
            raise Refused(f"{label}: {_show(new)} is not a list of {len(current)} values")
        if not all(_finite_number(v) for v in new):
            raise Refused(f"{label}: {_show(new)} has a value that is not a finite number")
        if current and isinstance(current[0], int) and not all(isinstance(v, int) for v in new):
            raise Refused(f"{label}: {_show(new)} must hold whole numbers")
    else:
        raise Refused(f"{label}: the browser cannot set this input's value")


def _show(v: object) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _wrap(guard: ClientGuard, kind: str, check: Callable[[Any], None], inner: Callable) -> Callable:
    """A handler that runs ``check(message)`` first and drops the message (with a notice) when it refuses."""
    import inspect

    if inspect.iscoroutinefunction(inner):
        async def guarded_async(client_id: Any, message: Any) -> None:
            try:
                check(message)
            except Refused as exc:
                guard.notice(kind, str(exc))
                return
            await inner(client_id, message)

        return guarded_async

    def guarded(client_id: Any, message: Any) -> None:
        try:
            check(message)
        except Refused as exc:
            guard.notice(kind, str(exc))
            return
        inner(client_id, message)

    return guarded


def guard_client(client: viser.ClientHandle) -> ClientGuard:
    """Wrap the upload, GUI-update and camera handlers of ``client``'s connection; returns the guard.

    Call it before the tab's inputs are built (in the connect callback), so nothing reaches them unchecked.
    """
    guard = ClientGuard(client)
    conn = client._websock_connection
    gui = client.gui
    checks: dict[type, tuple[str, Callable[[Any], None]]] = {
        _messages.FileTransferStartUpload: ("upload", lambda m: guard.upload_start(m, gui)),
        _messages.FileTransferPart: ("upload", lambda m: guard.upload_part(m, gui)),
        _messages.GuiUpdateMessage: ("GUI input", lambda m: guard.gui_update(m, gui)),
        _messages.ViewerCameraMessage: ("camera", guard.camera),
    }
    handlers = conn._incoming_handlers
    for cls in list(handlers):
        kind, check = checks.get(cls, ("scene input", guard.fields))
        handlers[cls] = [_wrap(guard, kind, check, cb) for cb in handlers.get(cls, [])]
    return guard


__all__ = ["MAX_OPEN_UPLOADS", "MAX_TEXT_CHARS", "MAX_UPLOAD_BYTES", "ClientGuard", "Refused", "check_value",
           "guard_client"]
