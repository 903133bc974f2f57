"""Who may talk to the server: ``Host`` and ``Origin`` checks always, a token when bound beyond loopback.

An ASGI middleware (:class:`AccessGuard`) applies an :class:`AccessPolicy` to every HTTP request and every
websocket handshake (the 3D scene's websocket is relayed through this app, see :mod:`app.viser_relay`):

- ``Host`` must name this server: ``localhost``, ``127.0.0.1``, ``::1``, the bound address, the machine's
  own names and addresses when bound to all interfaces, and names given with ``--allow-host``. Anything else
  is answered 400 (this defeats DNS rebinding, which targets loopback servers too).
- A request that changes state (POST, PUT, PATCH, DELETE, and every websocket) whose ``Origin`` is not this
  server's is answered 403 (a cross-site form or script cannot reset the design or drive the scene).
- Bound beyond loopback, every request needs the token: ``Authorization: Bearer <token>``, the
  ``X-Decart-Token`` header, a ``?token=`` query parameter (the printed address has it; the page then keeps
  it in an HttpOnly, SameSite=Strict cookie) or that cookie. Otherwise 401. Loopback use needs no set-up.
  A browser opening a page with ``?token=`` is sent to the same address without it (303, the cookie set),
  so the token does not stay in the address bar.
"""

from __future__ import annotations

import hmac
import ipaddress
import secrets
import socket
from collections.abc import Iterable
from dataclasses import dataclass, field
from http.cookies import SimpleCookie
from urllib.parse import parse_qs, parse_qsl, quote, urlencode, urlsplit

from starlette.responses import RedirectResponse, Response
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .api.errors import SafeJSONResponse, error_body

TOKEN_COOKIE = "decart_token"
TOKEN_HEADER = "x-decart-token"
TOKEN_ENV = "DECART_TOKEN"
LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
_SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
#: Methods no route of the app answers, ever: they get their 405 (with ``Allow``) without a token, as a
#: method error comes before an authorisation one (no route runs, nothing is read or changed).
_UNROUTED_METHODS = frozenset({"TRACE", "CONNECT"})


def is_loopback(host: str) -> bool:
    """Whether binding ``host`` keeps the server on this machine (``localhost``, 127.0.0.0/8, ``::1``)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def is_wildcard(host: str) -> bool:
    """Whether ``host`` binds every interface (``0.0.0.0``, ``::`` or empty)."""
    return host in ("", "0.0.0.0", "::")


def machine_addresses() -> list[str]:
    """This machine's name and its IP addresses (the outward one first), for a server bound to every interface."""
    out: list[str] = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:  # no packet is sent: picks the outward route
        try:
            s.connect(("192.0.2.1", 9))  # TEST-NET-1 (RFC 5737): never routed anywhere real
            out.append(s.getsockname()[0])
        except OSError:
            pass
    name = socket.gethostname()
    out.append(name)
    try:
        for info in socket.getaddrinfo(name, None):
            out.append(str(info[4][0]))
    except OSError:
        pass
    seen: list[str] = []
    for a in out:
        if a and a not in seen and not a.startswith("0."):
            seen.append(a)
    return seen


def public_address(host: str) -> str:
    """The address to print for a server bound to ``host`` (the real one for ``0.0.0.0``/``::``)."""
    if not is_wildcard(host):
        return host
    outward = [a for a in machine_addresses() if _is_ip(a) and not ipaddress.ip_address(a).is_loopback]
    return outward[0] if outward else "127.0.0.1"


def _is_ip(text: str) -> bool:
    try:
        ipaddress.ip_address(text)
    except ValueError:
        return False
    return True


def _hostname(host_header: str) -> str:
    """The host part of a ``Host`` header or URL netloc (no port; IPv6 without brackets), lower case."""
    h = host_header.strip().lower()
    if h.startswith("["):
        return h[1:].split("]", 1)[0]
    if h.count(":") == 1:
        return h.split(":", 1)[0]
    return h


@dataclass(frozen=True)
class AccessPolicy:
    """Which ``Host`` names and ``Origin`` s the server answers, and its token (None on loopback)."""

    hosts: frozenset[str]
    token: str | None = None
    public: bool = False  #: bound beyond loopback
    names: tuple[str, ...] = field(default=(), compare=False)  #: the names, in the order shown in errors

    @classmethod
    def for_bind(cls, host: str, extra_hosts: Iterable[str] = (), token: str | None = None) -> AccessPolicy:
        """The policy of a server bound to ``host``; a public one gets ``token`` or a generated one."""
        names = list(LOOPBACK_NAMES)
        if is_wildcard(host):
            names += machine_addresses()
        elif host:
            names.append(host)
        names += [h.strip() for h in extra_hosts if h.strip()]
        ordered = list(dict.fromkeys(_hostname(n) if ":" not in n or n.startswith("[") else n.lower()
                                     for n in names))
        public = not is_loopback(host) or is_wildcard(host)
        if public and not token:
            token = secrets.token_urlsafe(24)
        return cls(hosts=frozenset(ordered), token=token if public else None, public=public, names=tuple(ordered))

    def host_ok(self, host_header: str | None) -> bool:
        """Whether a ``Host`` header names this server."""
        return bool(host_header) and _hostname(host_header or "") in self.hosts

    def origin_ok(self, origin: str | None, host_header: str | None) -> bool:
        """Whether an ``Origin`` is this server's (same host name and port as the request's ``Host``)."""
        if origin is None:
            return True  # not a browser (curl, scripts): Host and token still apply
        parts = urlsplit(origin)
        if parts.scheme not in ("http", "https") or not parts.netloc:
            return False  # "null" (sandboxed pages, file:) and anything else
        return _hostname(parts.netloc) in self.hosts and (
            host_header is not None and parts.netloc.lower() == host_header.strip().lower())

    def token_ok(self, given: str | None) -> bool:
        """Whether ``given`` is the token (always True without one)."""
        if self.token is None:
            return True
        return given is not None and hmac.compare_digest(given.encode(), self.token.encode())


def _headers(scope: Scope) -> dict[str, str]:
    out: dict[str, str] = {}
    for k, v in scope.get("headers", ()):
        out.setdefault(k.decode("latin-1").lower(), v.decode("latin-1"))
    return out


def presented_token(scope: Scope, headers: dict[str, str]) -> tuple[str | None, bool]:
    """The token a request presents and whether it came in the query string (then a cookie is set)."""
    auth = headers.get("authorization", "")
    if auth.lower().startswith("bearer "):
        return auth[7:].strip(), False
    if TOKEN_HEADER in headers:
        return headers[TOKEN_HEADER].strip(), False
    query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
    if query.get("token"):
        return query["token"][0], True
    cookie = SimpleCookie()
    try:
        cookie.load(headers.get("cookie", ""))
    except Exception:  # a malformed Cookie header is no token
        return None, False
    morsel = cookie.get(TOKEN_COOKIE)
    return (morsel.value if morsel else None), False


class AccessGuard:
    """ASGI middleware applying an :class:`AccessPolicy` to HTTP requests and websocket handshakes."""

    def __init__(self, app: ASGIApp, policy: AccessPolicy):
        self.app = app
        self.policy = policy

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """ASGI entry point."""
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        p = self.policy
        headers = _headers(scope)
        host = headers.get("host")
        websocket = scope["type"] == "websocket"
        refusal: tuple[int, str, str] | None = None
        if not p.host_ok(host):
            refusal = (400, "BadHost", f"Host {(host or '')[:100]!r} is not a name of this server; it answers to "
                       f"{', '.join(p.names)} (add names with --allow-host)")
        elif (websocket or scope.get("method", "GET") not in _SAFE_METHODS) and not p.origin_ok(
                headers.get("origin"), host):
            refusal = (403, "ForeignOrigin", f"Origin {headers.get('origin', '')[:100]!r} may not change this "
                       "server's state (only pages served by this server may)")
        if refusal is None and not websocket and scope.get("method") in _UNROUTED_METHODS:
            await self.app(scope, receive, send)  # the app's 405 handler answers, naming the allowed methods
            return
        token, from_query = presented_token(scope, headers)
        if refusal is None and not p.token_ok(token):
            refusal = (401, "TokenRequired", "this server is reachable from the network: give the token it printed "
                       "at start (?token=..., 'Authorization: Bearer ...' or the X-Decart-Token header)")
        if refusal is not None:
            status, kind, message = refusal
            if websocket:
                await send({"type": "websocket.http.response.start", "status": status,
                            "headers": [(b"content-type", b"application/json")]})
                body = SafeJSONResponse(error_body(message, kind)).body
                await send({"type": "websocket.http.response.body", "body": body})
                return
            await SafeJSONResponse(status_code=status, content=error_body(message, kind))(scope, receive, send)
            return
        if p.token is not None and from_query and not websocket:
            secure = scope.get("scheme") == "https"
            if scope.get("method") == "GET" and "text/html" in headers.get("accept", ""):
                # A browser opening the printed address: keep the token in a cookie, not in the address bar
                # (where it stayed after login, for the history, screenshots and anyone looking on).
                await _without_token(scope, p.token, secure)(scope, receive, send)
                return
            await self.app(scope, receive, _with_cookie(send, p.token, secure))
            return
        await self.app(scope, receive, send)


def _without_token(scope: Scope, token: str, secure: bool) -> Response:
    """A redirect to the request's own path and query without ``token=``, setting the token cookie."""
    kept = [(k, v) for k, v in parse_qsl(scope.get("query_string", b"").decode("latin-1"), keep_blank_values=True)
            if k != "token"]
    path = scope.get("root_path", "") + scope.get("path", "/")
    location = quote(path, safe="/:@!$&'()*+,;=-._~") + (f"?{urlencode(kept)}" if kept else "")
    response = RedirectResponse(location, status_code=303)
    response.headers.append("set-cookie", _cookie(token, secure))
    return response


def _cookie(token: str, secure: bool) -> str:
    """The ``Set-Cookie`` value that keeps ``token`` for the page's later requests."""
    return f"{TOKEN_COOKIE}={token}; Path=/; HttpOnly; SameSite=Strict" + ("; Secure" if secure else "")


def _with_cookie(send: Send, token: str, secure: bool) -> Send:
    """``send`` that adds the token cookie to the response (the page keeps working after ``?token=``)."""
    cookie = _cookie(token, secure)

    async def wrapped(message: Message) -> None:
        if message["type"] == "http.response.start":
            message = dict(message)
            message["headers"] = [*message.get("headers", []), (b"set-cookie", cookie.encode("latin-1"))]
        await send(message)

    return wrapped


def serve_access(host: str, port: int, allow_hosts: Iterable[str] = (),
                 token: str | None = None) -> tuple[AccessPolicy, str]:
    """The access policy of ``decart serve --host HOST --port PORT`` and the address to print.

    Bound beyond loopback, the token is ``token``, else the ``DECART_TOKEN`` environment variable, else a
    generated one; the printed address carries it (``?token=...``), so opening it needs no set-up.
    """
    import os

    policy = AccessPolicy.for_bind(host, allow_hosts, token or os.environ.get(TOKEN_ENV) or None)
    shown = public_address(host)
    netloc = f"[{shown}]" if ":" in shown else shown
    url = f"http://{netloc}:{port}/" + (f"?token={policy.token}" if policy.token else "")
    return policy, url
