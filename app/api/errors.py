"""Error bodies: every bad input is a 4xx whose JSON names the field and, where there is one, the valid range."""

from __future__ import annotations

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from decart_kin.design import Design
from decart_kin.errors import DecartError, InvalidDesign

from ..lib import NotAvailable


class BadInput(Exception):
    """A request value the routes refuse before calling the library."""

    def __init__(self, field: str, message: str, status_code: int = 422, problems: list[str] | None = None):
        self.field = field
        self.message = message
        self.status_code = status_code
        self.problems = problems or [f"{field}: {message}"]
        super().__init__(f"{field}: {message}")


def check_joint_range(design: Design, field: str, joint: str, value: float) -> None:
    """Refuse a joint angle outside the design's range, naming the range."""
    r = design.joints[joint]
    if not (r.lower <= value <= r.upper):
        raise BadInput(field, f"{value!r} rad is outside the range of {joint}: [{r.lower:g}, {r.upper:g}] rad")


def _validation_body(exc: RequestValidationError) -> dict:
    """pydantic's errors as JSON-safe dicts (no NaN inputs, no exception objects), plus the field names."""
    from ..lib import jsonable

    errors, fields = [], []
    for e in exc.errors():
        loc = [str(x) for x in e.get("loc", ())]
        field = ".".join(loc[1:] if loc and loc[0] in ("body", "query", "path") else loc) or "<body>"
        fields.append(field)
        errors.append({"loc": loc, "field": field, "msg": str(e.get("msg", "")), "type": str(e.get("type", "")),
                       "input": jsonable(e.get("input")) if isinstance(e.get("input"), (int, float, str, bool))
                       else None})
    return {"detail": errors, "fields": fields,
            "message": "; ".join(f"{f}: {e['msg']}" for f, e in zip(fields, errors, strict=True))}


def install(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _validation(_: Request, exc: RequestValidationError) -> JSONResponse:
        return JSONResponse(status_code=422, content=_validation_body(exc))

    @app.exception_handler(BadInput)
    async def _bad_input(_: Request, exc: BadInput) -> JSONResponse:
        return JSONResponse(
            status_code=exc.status_code,
            content={"detail": str(exc), "field": exc.field, "problems": exc.problems},
        )

    @app.exception_handler(DecartError)
    async def _decart_error(_: Request, exc: DecartError) -> JSONResponse:
        body: dict = {"detail": str(exc), "error": type(exc).__name__}
        if isinstance(exc, InvalidDesign):
            body["problems"] = exc.problems
            body["fields"] = [p.split(":", 1)[0] for p in exc.problems]
        return JSONResponse(status_code=422, content=body)

    @app.exception_handler(NotAvailable)
    async def _not_available(_: Request, exc: NotAvailable) -> JSONResponse:
        return JSONResponse(status_code=503, content={"detail": str(exc), "feature": exc.feature})
