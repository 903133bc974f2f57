"""The FastAPI app: REST API under ``/api``, OpenAPI at ``/docs``, the landing page at ``/``.

The viser server (the 3D explorer) is started and stopped in the app's lifespan, on loopback and on a
port browsers refuse to open (:mod:`app.viser_port`); the landing page embeds the app's own copy of
viser's client (``/viser/``), whose websocket the app relays (:mod:`app.viser_relay`) behind the access
checks (:mod:`app.security`). Run with a single uvicorn worker: the scene lives in this process.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import HTMLResponse

import decart_kin

from . import docs_offline, tempdirs
from .api import router
from .api.errors import ERROR_RESPONSES, SafeJSONResponse
from .api.errors import install as install_errors
from .client_page import client_html
from .limits import MAX_BODY_BYTES, BodyLimit
from .memory_files import memory_router, read_directory
from .security import AccessGuard, AccessPolicy
from .state import ExplorerState
from .viser_port import candidate_ports
from .viser_relay import router as viser_router

STATIC_DIR = Path(__file__).resolve().parent / "static"


def create_app(
    *,
    scene: bool = True,
    viser_host: str = "127.0.0.1",
    viser_port: int | None = None,
    state: ExplorerState | None = None,
    on_started: Callable[[FastAPI], None] | None = None,
    access: AccessPolicy | None = None,
) -> FastAPI:
    """The explorer app; ``scene=False`` serves only the REST API (tests); ``on_started`` runs once viser is up.

    ``access`` says which Host names, Origins and token the app accepts (default: a loopback server's,
    :meth:`AccessPolicy.for_bind` of ``127.0.0.1``). viser listens on ``viser_host`` (loopback only) and
    ``viser_port`` (None: the first free port of :data:`app.viser_port.BROWSER_BLOCKED_PORTS`; a given
    port must be one of them): browsers reach the scene only through the app's relay (``/viser``), which the
    access checks cover.

    Raises:
        ViserPortError: ``viser_port`` is not a port browsers refuse to open.
        ValueError: ``viser_host`` is not ``127.0.0.1``.
    """
    if viser_host != "127.0.0.1":
        raise ValueError(f"viser_host {viser_host!r}: viser has no access checks of its own and must listen on "
                         "127.0.0.1 only (the relay at /viser serves it to the network)")
    candidate_ports(viser_port)  # refuse a port browsers would open before anything starts
    explorer_state = state or ExplorerState()

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        tempdirs.install()  # leftovers of dead processes go; ours go at exit
        client_html()  # read viser's client page now: served from memory, it survives a reinstall of viser
        explorer = None
        if scene:
            from .scene.server import ExplorerScene

            explorer = ExplorerScene(explorer_state, host=viser_host, port=viser_port).start()
        app.state.scene = explorer
        if on_started is not None:
            on_started(app)
        try:
            yield
        finally:
            if explorer is not None:
                explorer.stop()
            explorer_state.jobs.shutdown()
            tempdirs.remove_own()  # e.g. the run parts of a Study tab still open at SIGTERM
            tempdirs.sweep()  # and what the stopped job workers held

    app = FastAPI(
        title="DecARt Explorer",
        version=decart_kin.__version__,
        description="Closed-form IK/FK, ankle rods, design, URDF export and the FAST swing metric of the DecARt leg.",
        lifespan=lifespan,
        default_response_class=SafeJSONResponse,
        docs_url=None,  # served offline by docs_offline.install
        redoc_url=None,
    )
    app.state.explorer = explorer_state
    app.state.scene = None
    install_errors(app)
    app.add_middleware(BodyLimit, limit=MAX_BODY_BYTES)
    app.add_middleware(AccessGuard, policy=access or AccessPolicy.for_bind("127.0.0.1"))  # outermost
    app.state.access = access
    app.include_router(router, responses=ERROR_RESPONSES)
    app.include_router(viser_router)
    docs_offline.install(app, app.title)
    # Served from memory (:mod:`app.memory_files`): reinstalling the package under a running server
    # (the README's test command) must not break the page.
    app.include_router(memory_router("/static", STATIC_DIR))
    landing = read_directory(STATIC_DIR)["index.html"][0]
    if scene:
        client_html()  # viser's client page with the explorer's script, held from now on

    @app.get("/", include_in_schema=False)
    def index() -> HTMLResponse:
        return HTMLResponse(landing)

    return app
