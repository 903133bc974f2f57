"""viser's own port is one that browsers refuse to open: no web page can reach the 3D scene except through the relay.

viser 1.1.1 listens on a loopback port whose websocket handshake accepts any ``Origin`` and any ``Host``, and
offers no hook to check them (nor a Unix socket). Any web page the user visits could otherwise open
``new WebSocket("ws://127.0.0.1:<port>", "viser-v1.1.1")`` and drive the scene (cross-site websocket
hijacking; no DNS rebinding needed). The explorer therefore binds viser to a port on the Fetch standard's
"bad ports" list (https://fetch.spec.whatwg.org/#port-blocking). Every standards browser refuses HTTP and
WebSocket connections to those ports before a byte is sent (Chromium: ``net::ERR_UNSAFE_PORT``), whatever the
page's origin, while the app's own relay (:mod:`app.viser_relay`, a Python websocket client behind the
``Host``/``Origin``/token checks of :mod:`app.security`) connects to it as to any port.

Only unprivileged ports (>= 1024) of the list are used; the IRC ones come first (nothing else on a
workstation listens there). A user-given ``--viser-port`` must be one of them.
"""

from __future__ import annotations

import errno
import socket

#: The Fetch standard's bad ports that an unprivileged process can bind, in the order they are tried.
BROWSER_BLOCKED_PORTS: tuple[int, ...] = (
    6665, 6666, 6667, 6668, 6669, 6679, 6697,  # IRC
    4190, 4045, 3659, 2049, 6566, 6000, 1719, 1720, 1723, 5060, 5061, 10080,
)


class ViserPortError(ValueError):
    """A viser port that is not one browsers refuse, or no such port is free; the message says what to do."""


def port_problem(port: int) -> str | None:
    """Why ``port`` may not be viser's port (None when it may): it must be one that browsers refuse to open."""
    if port in BROWSER_BLOCKED_PORTS:
        return None
    return (f"--viser-port {port} is not a port that browsers refuse to open, so any web page could drive the "
            f"3D scene through it; use one of {', '.join(map(str, sorted(BROWSER_BLOCKED_PORTS)))} "
            "(the Fetch standard's bad ports; the page reaches the scene through the explorer's own port), "
            "or leave --viser-port out")


def bind_problem(port: int, host: str = "127.0.0.1") -> str | None:
    """None if ``host:port`` can be bound now, else the reason."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            return "it is already in use" if exc.errno == errno.EADDRINUSE else (exc.strerror or str(exc))
    return None


def candidate_ports(requested: int | None) -> tuple[int, ...]:
    """The ports to try for viser, in order: ``requested`` alone, or every browser-blocked port.

    Raises:
        ViserPortError: ``requested`` is not a browser-blocked port.
    """
    if requested is None:
        return BROWSER_BLOCKED_PORTS
    why = port_problem(requested)
    if why is not None:
        raise ViserPortError(why)
    return (requested,)


def no_free_port_message(tried: tuple[int, ...]) -> str:
    """The refusal when none of ``tried`` could be bound."""
    return (f"cannot start the 3D scene: none of the ports {', '.join(map(str, tried))} (ports browsers refuse "
            "to open) is free on 127.0.0.1; stop another explorer or give a free one with --viser-port")
