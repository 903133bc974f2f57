"""The 3D scene through the app's own port: viser's client page at ``/viser/``, its websocket relayed at ``/viser``.

viser 1.1.1 runs its own websocket server and offers no hook to check a handshake's ``Host``, ``Origin`` or a
token. So the explorer binds viser to ``127.0.0.1`` only, on a port browsers refuse to open
(:mod:`app.viser_port`), and reaches it through this relay (a Python client, to which that port is like any
other): the browser loads
viser's bundled client from ``/viser/`` (it connects back to ``ws(s)://<the same host>/viser``), and the
websocket handshake passes :class:`app.security.AccessGuard` like every HTTP request before any byte is relayed.
"""

from __future__ import annotations

import contextlib

import anyio
import websockets
import websockets.asyncio.client
from fastapi import APIRouter, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import HTMLResponse
from starlette.websockets import WebSocketState

from .api.errors import BadInput
from .client_page import client_html

MAX_MESSAGE_BYTES = 50 * 1024 * 1024  #: viser's own websocket message limit

router = APIRouter()


@router.get("/viser/", include_in_schema=False)
def viser_client(request: Request) -> HTMLResponse:
    """Viser's browser client (with the explorer's input fix, :mod:`app.client_page`); its websocket is ``/viser``."""
    if request.app.state.explorer.viser_port is None:
        raise BadInput("viser", "the 3D scene is not running on this server", status_code=404)
    return HTMLResponse(client_html())


@router.websocket("/viser")
async def viser_socket(ws: WebSocket) -> None:
    """Relay one tab's websocket to viser on loopback, both ways, until either side closes."""
    port = ws.app.state.explorer.viser_port
    if port is None:
        await ws.close(code=1011, reason="the 3D scene is not running")
        return
    offered = list(ws.scope.get("subprotocols") or [])
    try:
        upstream = await websockets.asyncio.client.connect(
            f"ws://127.0.0.1:{port}", subprotocols=offered or None, max_size=MAX_MESSAGE_BYTES, compression=None,
            open_timeout=10,
        )
    except (OSError, websockets.exceptions.WebSocketException, TimeoutError):
        await ws.close(code=1011, reason="the 3D scene is not reachable")
        return
    await ws.accept(subprotocol=upstream.subprotocol)

    closed = (WebSocketDisconnect, websockets.exceptions.ConnectionClosed, RuntimeError)

    async def browser_to_viser() -> None:
        with contextlib.suppress(*closed):
            while True:
                msg = await ws.receive()
                if msg["type"] == "websocket.disconnect":
                    break
                data = msg.get("bytes")
                await upstream.send(data if data is not None else msg.get("text", ""))
        group.cancel_scope.cancel()

    async def viser_to_browser() -> None:
        with contextlib.suppress(*closed):
            async for data in upstream:
                if isinstance(data, bytes):
                    await ws.send_bytes(data)
                else:
                    await ws.send_text(data)
        group.cancel_scope.cancel()

    try:
        async with anyio.create_task_group() as group:
            group.start_soon(browser_to_viser)
            group.start_soon(viser_to_browser)
    finally:
        with anyio.move_on_after(2.0, shield=True):
            await upstream.close()
            if ws.client_state == WebSocketState.CONNECTED:
                with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                    await ws.close()
