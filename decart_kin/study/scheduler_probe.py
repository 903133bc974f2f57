"""Check a ``--scheduler`` address before Dask's client trusts it: scheme, bounded connect, bounded handshake.

``distributed.Client`` waits for the scheduler's handshake without a deadline (a listener that never
answers hangs ``decart study`` forever) and allocates whatever length the first frame header announces
(eight garbage bytes asked for 2 EiB). :func:`probe_scheduler` opens its own TCP connection first,
with a connect timeout, and reads the handshake a Dask scheduler sends at once on every connection
(an 8-byte length, then a msgpack map with ``python`` and ``pickle-protocol``) under a deadline and a
size bound; anything else is one :class:`~decart_kin.errors.InvalidInput` line naming the address.

Only ``tcp://`` is supported (``tls://`` needs certificates decart does not take; ``ucx://``,
``ws://`` and ``inproc://`` need other transports).
"""

from __future__ import annotations

import socket
import struct
import time
from dataclasses import dataclass

from ..errors import InvalidInput

#: Seconds to wait for the TCP connection.
CONNECT_TIMEOUT_S = 5.0
#: Seconds to wait for the scheduler's whole handshake once connected.
HANDSHAKE_TIMEOUT_S = 5.0
#: Largest handshake accepted [bytes] (a real one is under 100 bytes).
MAX_HANDSHAKE_BYTES = 64 * 1024
#: Dask's default scheduler port, used when the address has none.
DEFAULT_PORT = 8786
_FRAME_HEADER = struct.Struct("Q")  # distributed.comm.tcp: the byte count of the message's frames


@dataclass(frozen=True)
class SchedulerAddress:
    """A checked ``tcp://HOST:PORT``."""

    host: str
    port: int

    @property
    def url(self) -> str:
        """The address as Dask takes it."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"tcp://{host}:{self.port}"


def parse_address(address: str) -> SchedulerAddress:
    """``tcp://HOST:PORT`` (or ``HOST:PORT``, or ``HOST``: port 8786) -> its parts; InvalidInput otherwise."""
    shown = repr(address[:100])
    if not isinstance(address, str) or not address.strip() or any(c.isspace() for c in address.strip()):
        raise InvalidInput(f"--scheduler {shown}: give tcp://HOST:PORT of a running `dask scheduler`")
    scheme, sep, rest = address.strip().partition("://")
    if not sep:
        scheme, rest = "tcp", address.strip()
    if scheme.lower() != "tcp":
        raise InvalidInput(f"--scheduler {shown}: the {scheme}:// transport is not supported; only tcp://HOST:PORT "
                           "(tls:// needs certificates decart does not take)")
    rest = rest.rstrip("/")
    if rest.startswith("["):  # [IPv6]:port
        host, _, tail = rest[1:].partition("]")
        port_text = tail[1:] if tail.startswith(":") else ("" if not tail else None)
    else:
        host, _, port_text = rest.rpartition(":") if ":" in rest else (rest, "", "")
    if port_text is None or not host or "/" in host:
        raise InvalidInput(f"--scheduler {shown}: not an address; give tcp://HOST:PORT")
    if not port_text:
        return SchedulerAddress(host, DEFAULT_PORT)
    if not port_text.isdigit() or not 1 <= int(port_text) <= 65535:
        raise InvalidInput(f"--scheduler {shown}: port {port_text[:20]!r} is not a port number (1-65535)")
    return SchedulerAddress(host, int(port_text))


def _recv_exactly(sock: socket.socket, n: int, deadline: float, timeout_s: float, shown: str) -> bytes:
    chunks: list[bytes] = []
    got = 0
    while got < n:
        left = deadline - time.monotonic()
        if left <= 0:
            raise InvalidInput(f"--scheduler {shown}: connected, but no Dask handshake within {timeout_s:g} s; "
                               "is it a `dask scheduler`?")
        sock.settimeout(left)
        try:
            chunk = sock.recv(min(n - got, 65536))
        except TimeoutError:
            continue  # the deadline check above refuses
        except OSError as exc:
            raise InvalidInput(f"--scheduler {shown}: the connection failed during the handshake "
                               f"({exc.strerror or exc})") from None
        if not chunk:
            raise InvalidInput(f"--scheduler {shown}: closed the connection before a Dask handshake; "
                               "is it a `dask scheduler`?")
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def _check_handshake(body: bytes, shown: str) -> None:
    import msgpack

    bad = InvalidInput(f"--scheduler {shown}: answered with something that is not a Dask handshake; "
                       "is it a `dask scheduler`?")
    if len(body) < 8:
        raise bad
    (n_frames,) = _FRAME_HEADER.unpack_from(body)
    if not 1 <= n_frames <= 16 or len(body) < 8 * (1 + n_frames):
        raise bad
    lengths = struct.unpack_from(f"{n_frames}Q", body, 8)
    start = 8 * (1 + n_frames)
    if sum(lengths) != len(body) - start:
        raise bad
    try:
        msg = msgpack.unpackb(body[start:start + lengths[0]], raw=False)  # at most MAX_HANDSHAKE_BYTES
    except Exception:  # noqa: BLE001 - msgpack raises many kinds on garbage; every one is the same refusal
        raise bad from None
    if not isinstance(msg, dict) or "python" not in msg or "pickle-protocol" not in msg:
        raise bad


def timeouts(connect_timeout_s: float | None = None, handshake_timeout_s: float | None = None) -> tuple[float, float]:
    """The two bounds [s]: those given, else :data:`CONNECT_TIMEOUT_S` and :data:`HANDSHAKE_TIMEOUT_S` (read now)."""
    return (CONNECT_TIMEOUT_S if connect_timeout_s is None else connect_timeout_s,
            HANDSHAKE_TIMEOUT_S if handshake_timeout_s is None else handshake_timeout_s)


def probe_scheduler(address: str, connect_timeout_s: float | None = None,
                    handshake_timeout_s: float | None = None) -> SchedulerAddress:
    """The checked address of a Dask scheduler that answered a handshake in time; InvalidInput otherwise.

    Args:
        address: ``--scheduler``'s value.
        connect_timeout_s: bound on the TCP connect [s] (default :data:`CONNECT_TIMEOUT_S`).
        handshake_timeout_s: bound on receiving the whole handshake once connected [s]
            (default :data:`HANDSHAKE_TIMEOUT_S`).
    """
    connect_timeout_s, handshake_timeout_s = timeouts(connect_timeout_s, handshake_timeout_s)
    addr = parse_address(address)
    shown = repr(address[:100])
    try:
        sock = socket.create_connection((addr.host, addr.port), timeout=connect_timeout_s)
    except TimeoutError:
        raise InvalidInput(f"--scheduler {shown}: no connection within {connect_timeout_s:g} s") from None
    except OSError as exc:
        raise InvalidInput(f"--scheduler {shown}: cannot connect to a Dask scheduler there ({exc.strerror or exc}); "
                           "give tcp://HOST:PORT "
                           "of a running `dask scheduler`") from None
    try:
        deadline = time.monotonic() + handshake_timeout_s
        (n,) = _FRAME_HEADER.unpack(_recv_exactly(sock, _FRAME_HEADER.size, deadline, handshake_timeout_s, shown))
        if n > MAX_HANDSHAKE_BYTES:
            raise InvalidInput(f"--scheduler {shown}: announced a first message of {n} bytes; a Dask handshake has "
                               f"at most {MAX_HANDSHAKE_BYTES}: not a Dask scheduler")
        body = _recv_exactly(sock, n, deadline, handshake_timeout_s, shown)
        _check_handshake(body, shown)
    finally:
        sock.close()
    return addr
