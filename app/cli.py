"""``decart serve``: the explorer (FastAPI + the viser 3D scene) in one process; open the address it prints.

The library never imports the app: this subcommand reaches ``decart`` through the
``decart_kin.commands`` entry-point group (``pyproject.toml``), and ``python -m app
serve ...`` runs it without an installed entry point.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .viser_port import BROWSER_BLOCKED_PORTS, ViserPortError, bind_problem, candidate_ports, no_free_port_message


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``serve`` subcommand to ``decart``'s subparsers."""
    p = sub.add_parser("serve", help="run the browser explorer", description=__doc__)
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8000, help="port of the page and the REST API (default 8000)")
    p.add_argument(
        "--viser-port",
        type=int,
        default=None,
        help="loopback port of viser, the 3D scene's own server: one of the ports browsers refuse to open "
        "(default: the first free of 6665-6669, 6679, 6697, ...); browsers reach the scene only through "
        "this server's /viser relay",
    )
    p.add_argument("--log-level", default="warning", help="uvicorn log level (default warning)")
    p.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME",
        help="a further host name the server answers to (Host header); repeatable. Always answered: "
        "localhost, 127.0.0.1, ::1 and the bound address",
    )
    p.add_argument(
        "--token",
        default=None,
        help="the access token when bound beyond loopback (default: $DECART_TOKEN, else a generated one, "
        "printed in the address)",
    )
    p.add_argument(
        "--forwarded-allow-ips",
        default=None,
        metavar="IPS",
        help="comma-separated addresses of reverse proxies whose X-Forwarded-For/-Proto headers are trusted "
        "(default: none: a client is the address of its connection, whatever headers it sends)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Start the explorer; returns the exit status (2 for a bad or busy port)."""
    if not (0 < args.port < 65536):
        print(f"decart serve: error: --port {args.port} is not a port number (1-65535)", file=sys.stderr)
        return 2
    if args.port in BROWSER_BLOCKED_PORTS:
        print(f"decart serve: error: --port {args.port} is a port browsers refuse to open (kept for viser's "
              "own loopback port); choose another, e.g. 8000", file=sys.stderr)
        return 2
    why = bind_problem(args.port, args.host)
    if why is not None:
        print(
            f"decart serve: error: cannot listen on {args.host}:{args.port}: {why}. "
            f"Stop the other server or choose another port with --port.",
            file=sys.stderr,
        )
        return 2
    try:
        candidates = candidate_ports(args.viser_port)
    except ViserPortError as exc:
        print(f"decart serve: error: {exc}", file=sys.stderr)
        return 2
    if all(bind_problem(p) is not None for p in candidates):
        why = bind_problem(candidates[0]) if len(candidates) == 1 else None
        msg = (f"cannot use --viser-port {candidates[0]} on 127.0.0.1: {why}" if why
               else no_free_port_message(candidates))
        print(f"decart serve: error: {msg}", file=sys.stderr)
        return 2

    import uvicorn

    from .main import create_app
    from .security import serve_access

    access, url = serve_access(args.host, args.port, args.allow_host, args.token)

    def _announce(app: Any) -> None:  # called once viser runs: its real port is known
        # viser's own port is no address to open (browsers refuse it): only the explorer's address is printed
        print(f"DecARt explorer: open {url}   (API docs at /docs; Ctrl-C stops)", flush=True)

    if access.public:
        print(f"decart serve: reachable from the network on {args.host}; every request needs the token "
              "(it is in the address below; API clients: 'Authorization: Bearer <token>')", flush=True)
    # viser stays on loopback, on a port browsers refuse: they reach it through the app's relay, behind the
    # Host/Origin/token checks
    app = create_app(viser_host="127.0.0.1", viser_port=args.viser_port, on_started=_announce, access=access)

    # uvicorn trusts X-Forwarded-For from 127.0.0.1 by default: a local client could then pose as any number of
    # clients (and pass the per-client job cap). Only a proxy the operator names is trusted.
    proxies = {"proxy_headers": True, "forwarded_allow_ips": args.forwarded_allow_ips} \
        if args.forwarded_allow_ips else {"proxy_headers": False}
    uvicorn.run(app, host=args.host, port=args.port, log_level=args.log_level, workers=1, **proxies)
    return 0
