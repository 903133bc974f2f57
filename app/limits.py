"""Request body size limit: an ASGI middleware answering 413 (the limit named in the JSON body).

The body is read up to the limit before the app sees it (a declared ``Content-Length`` above the limit is
refused without reading); a chunked body that grows past the limit is refused as soon as it does. Bodies
within the limit are replayed to the app unchanged.
"""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .api.errors import SafeJSONResponse, error_body

#: Largest request body accepted [bytes]: a 1 MB design file plus its JSON escaping.
MAX_BODY_BYTES = 2_000_000


def too_large(limit: int) -> SafeJSONResponse:
    """The 413 answer naming ``limit``."""
    return SafeJSONResponse(
        status_code=413,
        content=error_body(f"the request body is larger than {limit} bytes (the limit of this server)",
                           "TooLarge", "<body>", limit=limit),
    )


class BodyLimit:
    """Refuse request bodies larger than ``limit`` bytes with 413; pass everything else through."""

    def __init__(self, app: ASGIApp, limit: int = MAX_BODY_BYTES):
        self.app = app
        self.limit = limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """ASGI entry point."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = -1
                if declared > self.limit:
                    await too_large(self.limit)(scope, receive, send)
                    return
        chunks: list[bytes] = []
        size = 0
        more = True
        while more:
            message = await receive()
            if message["type"] != "http.request":  # the client went away
                return
            body = message.get("body", b"")
            size += len(body)
            if size > self.limit:
                await too_large(self.limit)(scope, receive, send)
                return
            chunks.append(body)
            more = bool(message.get("more_body", False))
        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": b"".join(chunks), "more_body": False}
            return await receive()

        await self.app(scope, replay, send)
