"""Files the server sends, read once when the app is made and served from memory.

The README's test command (``pip install -e '.[test]'``) replaces the installed package under a running
server; files read from disk at request time were then gone or half-written, and the page failed with
"internal error (RuntimeError)" until a restart. The landing page, the explorer's script and styles, and
the docs pages' assets are small (2.8 MB in all), so the server holds them from its start.
"""

from __future__ import annotations

import mimetypes
from pathlib import Path

from fastapi import APIRouter
from fastapi.responses import Response

from .api.errors import BadInput

MAX_FILE_BYTES = 4 * 1024 * 1024  #: no file the server holds is larger (the Swagger UI bundle is 1.5 MB)


def read_directory(directory: Path) -> dict[str, tuple[bytes, str]]:
    """Each regular file directly in ``directory``: its name -> (bytes, media type)."""
    files: dict[str, tuple[bytes, str]] = {}
    for path in sorted(directory.iterdir()):
        if path.is_file() and path.stat().st_size <= MAX_FILE_BYTES:
            media = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
            files[path.name] = (path.read_bytes(), media + ("; charset=utf-8" if media.startswith("text/") else ""))
    return files


def memory_router(url: str, directory: Path) -> APIRouter:
    """A router serving ``directory``'s files (read now) at ``{url}/{name}``; an unknown name is a 404."""
    files = read_directory(directory)
    router = APIRouter()

    @router.get(url + "/{name}", include_in_schema=False)
    def served(name: str) -> Response:
        if name not in files:
            raise BadInput("name", f"{name[:100]!r} is not a file under {url}; there are {', '.join(files)}",
                           status_code=404)
        body, media = files[name]
        return Response(body, media_type=media, headers={"Cache-Control": "no-cache"})

    return router
