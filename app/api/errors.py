"""Error bodies: every bad input is a 4xx whose JSON names the field and, where there is one, the valid range.

One model, :class:`ErrorBody`, for every error the server sends (documented on every route through
:data:`ERROR_RESPONSES`). Validation errors never echo a large input back: a string input is cut to
:data:`MAX_ECHO_CHARS` characters and containers are not echoed at all. Bodies are written with
ASCII-only JSON, so a lone surrogate in an input cannot break the response.
"""

from __future__ import annotations

import json
import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.exceptions import HTTPException as StarletteHTTPException

from decart_kin.design import Design
from decart_kin.errors import DecartError, InvalidDesign, InvalidInput

log = logging.getLogger("decart.api")

#: Longest string input echoed back in a validation error [characters].
MAX_ECHO_CHARS = 80


class ValidationItem(BaseModel):
    """One problem pydantic found in a request."""

    loc: list[str] = Field(description="where: body/query/path then the field names")
    field: str = Field(description="the field, dotted")
    msg: str
    type: str
    input: str | float | bool | None = Field(
        default=None, description=f"the bad value when it is a scalar (strings cut to {MAX_ECHO_CHARS} characters)"
    )


class ErrorBody(BaseModel):
    """The JSON body of every 4xx/5xx answer."""

    detail: str | list[ValidationItem] = Field(description="a sentence, or the request validation problems")
    message: str = Field(description="one sentence naming the bad value and the valid range where there is one")
    error: str = Field(description="kind of error (e.g. InvalidDesign, RequestValidationError, TooLarge)")
    field: str | None = Field(default=None, description="the (first) offending field")
    fields: list[str] = Field(default_factory=list, description="every offending field")
    problems: list[str] = Field(default_factory=list, description="every problem, 'field: message'")
    limit: float | None = Field(default=None, description="the bound that was exceeded (bytes, jobs, ...)")


def _described(text: str) -> dict[str, Any]:
    return {"model": ErrorBody, "description": text}


#: The error answers every route may give (merged into each route's OpenAPI responses).
ERROR_RESPONSES: dict[int | str, dict[str, Any]] = {
    400: _described("malformed request (e.g. a Host header this server does not answer to)"),
    401: _described("a token is required (the server is bound beyond loopback)"),
    403: _described("a state-changing request from a foreign Origin"),
    404: _described("no such resource"),
    405: _described("method not allowed"),
    413: _described("the request body is larger than the limit named in the body"),
    422: _described("a bad value: the body names the field and its valid range"),
    429: _described("too many jobs (queue or per-client cap, named in the body)"),
}


class SafeJSONResponse(JSONResponse):
    """JSON with non-ASCII escaped: a lone surrogate from an input cannot make the body unencodable."""

    def render(self, content: Any) -> bytes:
        """ASCII-only JSON bytes of ``content``."""
        return json.dumps(content, ensure_ascii=True, allow_nan=False, separators=(",", ":")).encode("ascii")


class BadInput(InvalidInput):
    """A request value the routes refuse before calling the library (an :class:`~decart_kin.errors.InvalidInput`).

    Its handler (more specific than the library's) answers with its own status and ``"error": "BadInput"``.
    """

    def __init__(self, field: str, message: str, status_code: int = 422, problems: list[str] | None = None,
                 limit: float | None = None):
        self.field = field
        self.message = message
        self.status_code = status_code
        self.problems = problems or [f"{field}: {message}"]
        self.limit = limit
        super().__init__(f"{field}: {message}")


def check_joint_range(design: Design, field: str, joint: str, value: float) -> None:
    """Refuse a joint angle outside the design's range, naming the range."""
    r = design.joints[joint]
    if not (r.lower <= value <= r.upper):
        raise BadInput(field, f"{value!r} rad is outside the range of {joint}: [{r.lower:g}, {r.upper:g}] rad")


def _echo(value: Any) -> str | float | bool | None:
    """A scalar input safe to send back: short, finite, no containers."""
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and not -(2**1023) <= value <= 2**1023:
        return None  # float() of a JSON integer like 10**400 overflows: it is not echoed
    if isinstance(value, (int, float)):
        v = float(value)
        return v if v == v and abs(v) != float("inf") else None
    if isinstance(value, (str, bytes)):
        text = value if isinstance(value, str) else value.decode("utf-8", "replace")
        text = text.encode("utf-8", "backslashreplace").decode("utf-8")
        return text if len(text) <= MAX_ECHO_CHARS else text[:MAX_ECHO_CHARS] + f"… ({len(text)} characters)"
    return None


def _clean(text: str, limit: int = 500) -> str:
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return text if len(text) <= limit else text[:limit] + "…"


def validation_body(exc: RequestValidationError) -> dict[str, Any]:
    """Pydantic's errors as an :class:`ErrorBody` (inputs cut short; no exception objects)."""
    items, fields = [], []
    for e in exc.errors():
        loc = [_clean(str(x), 100) for x in e.get("loc", ())]
        field = ".".join(loc[1:] if loc and loc[0] in ("body", "query", "path") else loc) or "<body>"
        fields.append(field)
        items.append(ValidationItem(loc=loc, field=field, msg=_clean(str(e.get("msg", ""))),
                                    type=str(e.get("type", "")), input=_echo(e.get("input"))))
    problems = [f"{i.field}: {i.msg}" for i in items]
    return ErrorBody(detail=items, message="; ".join(problems) or "invalid request", error="RequestValidationError",
                     field=fields[0] if fields else None, fields=fields, problems=problems, limit=None).model_dump()


def error_body(message: str, error: str, field: str | None = None, problems: list[str] | None = None,
               limit: float | None = None) -> dict[str, Any]:
    """An :class:`ErrorBody` as a dict (``detail`` and ``message`` both hold the sentence)."""
    message = _clean(message, 4000)
    probs = [_clean(p) for p in (problems or [])]
    fields = [p.split(":", 1)[0] for p in probs] if probs else ([field] if field else [])
    return ErrorBody(detail=message, message=message, error=error, field=field or (fields[0] if fields else None),
                     fields=fields, problems=probs, limit=limit).model_dump()


def allowed_methods(request: Request) -> list[str]:
    """The methods the routes of the request's path answer (for a 405's ``Allow`` header).

    The API's routes come from the OpenAPI paths (FastAPI's included routers hide their routes' methods),
    the app's other routes (pages, relays) from the routes themselves.
    """
    import re

    from starlette.routing import Match

    path = request.url.path
    methods: set[str] = set()
    for template, ops in (request.app.openapi().get("paths") or {}).items():
        pattern = "^" + re.sub(r"\\\{[^/]+?\\\}", "[^/]+", re.escape(template)) + "$"
        if re.match(pattern, path):
            methods |= {m.upper() for m in ops if m.upper() in _HTTP_METHODS}
    scope = dict(request.scope, method="GET")
    for route in request.app.routes:
        route_methods = getattr(route, "methods", None)
        if route_methods and route.matches(scope)[0] != Match.NONE:
            methods |= set(route_methods)
    return sorted(methods)


_HTTP_METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS"})


def install(app: FastAPI) -> None:
    """Register the handlers that turn every refusal into an :class:`ErrorBody`."""

    @app.exception_handler(RequestValidationError)
    async def _validation(_: Request, exc: RequestValidationError) -> JSONResponse:
        return SafeJSONResponse(status_code=422, content=validation_body(exc))

    @app.exception_handler(BadInput)
    async def _bad_input(_: Request, exc: BadInput) -> JSONResponse:
        return SafeJSONResponse(status_code=exc.status_code,
                                content=error_body(str(exc), "BadInput", exc.field, exc.problems, exc.limit))

    @app.exception_handler(DecartError)
    async def _decart_error(_: Request, exc: DecartError) -> JSONResponse:
        problems = exc.problems if isinstance(exc, InvalidDesign) else None
        status = int(getattr(exc, "status_code", 422))
        return SafeJSONResponse(status_code=status, content=error_body(
            str(exc), type(exc).__name__, getattr(exc, "field", None), problems, getattr(exc, "limit", None)))

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        headers = dict(getattr(exc, "headers", None) or {})
        if exc.status_code == 405:  # every method of the path, not only the first route's
            headers["Allow"] = ", ".join(allowed_methods(request))
        return SafeJSONResponse(status_code=exc.status_code, headers=headers or None,
                                content=error_body(str(exc.detail), "HTTPException"))

    @app.exception_handler(Exception)
    async def _bug(_: Request, exc: Exception) -> JSONResponse:  # a bug: still JSON, never a traceback
        log.exception("unhandled error", exc_info=exc)
        return SafeJSONResponse(status_code=500, content=error_body(
            f"internal error ({type(exc).__name__}); the server log has the details", "InternalError"))
