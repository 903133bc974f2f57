"""Export: download this tab's design as a URDF (DecARt or DecARt-S) or as a design file."""

from __future__ import annotations

from decart_kin.design import dumps
from decart_kin.errors import DecartError
from decart_kin.models import design_urdf_bytes

from .. import lib
from .session import Session


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)[:64] or "design"


class ExportPanel:
    def __init__(self, s: Session):
        self.s = s
        g = s.gui
        g.add_markdown(
            "Files of the design shown in this tab (the REST API serves the server's design: [/api/urdf](/api/urdf))."
        )
        self.b_urdf = g.add_button("Download URDF (DecARt)")
        self.b_serial = g.add_button("Download URDF (DecARt-S)", disabled=not lib.available("serial"))
        self.b_design = g.add_button("Download design file (.toml)")
        self.message = g.add_markdown("" if lib.available("serial") else "DecARt-S export: not available yet.")
        self.b_urdf.on_click(lambda e: self._send(e, "urdf"))
        self.b_serial.on_click(lambda e: self._send(e, "serial"))
        self.b_design.on_click(lambda e: self._send(e, "design"))

    def files(self, kind: str) -> tuple[str, bytes]:
        d = self.s.design
        name = _safe(d.name)
        if kind == "urdf":
            return f"{name}.urdf", design_urdf_bytes(d)
        if kind == "serial":
            return f"{name}_s.urdf", lib.serial_urdf_bytes(d)
        return f"{name}.toml", dumps(d).encode()

    def _send(self, event, kind: str) -> None:
        client = event.client
        if client is None:
            return
        try:
            name, data = self.files(kind)
        except (DecartError, lib.NotAvailable) as exc:
            self.message.content = f"Warning: {exc}"
            return
        client.send_file_download(name, data, save_immediately=True)
        self.message.content = f"Downloaded: {name} ({len(data)} bytes)"
