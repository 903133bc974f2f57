"""Export: download this tab's design as a URDF (DecARt or DecARt-S), an MJCF (MuJoCo) or a design file."""

from __future__ import annotations

from typing import Any

from ...files import FileKind, model_file
from ..downloads import send_download
from ..session import Session


class ExportPanel:
    """Buttons that download this tab's design as files."""

    def __init__(self, s: Session):
        """Add the panel's buttons to the current GUI container of ``s``."""
        self.s = s
        g = s.gui
        g.add_markdown(
            "Files of **the design shown in this tab** (name and digest in the file name). The header's links "
            "and [/api/urdf](/api/urdf) serve the *server's* design (Design tab: *Make this the server's design*)."
        )
        self.b_urdf = g.add_button("Download URDF (DecARt)")
        self.b_serial = g.add_button("Download URDF (DecARt-S)")
        self.b_mjcf = g.add_button("Download MJCF (DecARt, MuJoCo)")
        self.b_design = g.add_button("Download design file (.toml)")
        self.message = g.add_markdown("")
        self.b_urdf.on_click(lambda e: self._send(e, "urdf"))
        self.b_serial.on_click(lambda e: self._send(e, "serial"))
        self.b_mjcf.on_click(lambda e: self._send(e, "mjcf"))
        self.b_design.on_click(lambda e: self._send(e, "design"))

    def files(self, kind: FileKind) -> tuple[str, bytes]:
        """(file name, bytes) of this tab's design as ``kind``."""
        return model_file(self.s.design, kind)

    def _send(self, event: Any, kind: FileKind) -> None:
        sent = send_download(event, kind, self.files, self.message)
        if sent is not None:
            self.message.content = f"Downloaded: {sent[0]} ({len(sent[1])} bytes)"
