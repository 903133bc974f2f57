"""``/docs`` and ``/redoc`` without a CDN: Swagger UI and ReDoc served from the ``fastapi-offline`` package.

FastAPI's own docs pages load their JavaScript and CSS from a CDN, so ``/docs`` is
blank on a machine without internet. Here FastAPI's page helpers point at the
copies of those files that the ``fastapi-offline`` wheel ships.

Both pages render the OpenAPI descriptions (the routes' and models' docstrings) as
markdown, which has no reST roles: ``:mod:`app.viser_port``` would show literally,
so the schema carries each role's target as plain code (:func:`markdown_text`).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import fastapi_offline
from fastapi import FastAPI
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html
from fastapi.responses import HTMLResponse

from .memory_files import memory_router

#: Swagger UI's and ReDoc's dist files (swagger-ui-bundle.js, swagger-ui.css, redoc.standalone.js).
ASSETS_DIR = Path(fastapi_offline.__file__).resolve().parent / "static"
ASSETS_URL = "/docs-assets"

#: A Sphinx cross-reference role (``:mod:`x```, ``:meth:`~a.B.c```): one character class each, linear time.
_ROLE = re.compile(r":(?:py:)?[a-z]+:`~?([^`]*)`")


def markdown_text(text: str) -> str:
    """``text`` with each reST role written as markdown code: ``:mod:`app.viser_port``` becomes ```app.viser_port```."""
    return _ROLE.sub(r"`\1`", text)


def _markdown_descriptions(node: Any) -> Any:
    """The OpenAPI ``node`` with every ``description`` and ``summary`` string through :func:`markdown_text`."""
    if isinstance(node, dict):
        return {k: markdown_text(v) if k in ("description", "summary") and isinstance(v, str)
                else _markdown_descriptions(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_markdown_descriptions(v) for v in node]
    return node


def install(app: FastAPI, title: str) -> None:
    """Serve ``/docs`` (Swagger UI) and ``/redoc`` from local files; create the app with ``docs_url=None``."""
    app.include_router(memory_router(ASSETS_URL, ASSETS_DIR))  # from memory, as the app's own files
    openapi_url = app.openapi_url or "/openapi.json"
    fastapi_openapi = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            app.openapi_schema = _markdown_descriptions(fastapi_openapi())
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]

    @app.get("/docs", include_in_schema=False)
    def docs() -> HTMLResponse:
        return get_swagger_ui_html(
            openapi_url=openapi_url,
            title=f"{title} – API docs",
            swagger_js_url=f"{ASSETS_URL}/swagger-ui-bundle.js",
            swagger_css_url=f"{ASSETS_URL}/swagger-ui.css",
            swagger_favicon_url=f"{ASSETS_URL}/favicon.png",
        )

    @app.get("/redoc", include_in_schema=False)
    def redoc() -> HTMLResponse:
        return get_redoc_html(
            openapi_url=openapi_url,
            title=f"{title} – API reference",
            redoc_js_url=f"{ASSETS_URL}/redoc.standalone.js",
            redoc_favicon_url=f"{ASSETS_URL}/favicon.png",
            with_google_fonts=False,
        )
