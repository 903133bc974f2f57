"""Item 16 of issue 21: a hostile or silent ``--scheduler`` is refused in one line, in bounded time.

Before: a listener that never answers hung ``decart study`` forever (Dask waits for the handshake
without a deadline), eight garbage bytes made Dask allocate 2 EiB, and ``tls://``/``ucx://`` gave
TypeErrors. Every listener here is on 127.0.0.1 and built by the test; the timeouts are shrunk.
"""

from __future__ import annotations

import contextlib
import socket
import struct
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from decart_kin.cli import main
from decart_kin.errors import InvalidInput
from decart_kin.study import scheduler_probe
from decart_kin.study.scheduler_probe import parse_address, probe_scheduler

#: Longest a refusal may take here [s] (the shrunk timeouts are 0.3 s).
BOUND_S = 10.0


@contextlib.contextmanager
def listener(behaviour: Callable[[socket.socket], None]) -> Iterator[int]:
    """A TCP listener on 127.0.0.1 that runs ``behaviour`` on each accepted connection; yields its port."""
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    srv.settimeout(0.1)
    stop = threading.Event()
    conns: list[socket.socket] = []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = srv.accept()
            except (TimeoutError, OSError):
                continue
            conns.append(conn)
            with contextlib.suppress(OSError):
                behaviour(conn)

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    try:
        yield srv.getsockname()[1]
    finally:
        stop.set()
        t.join(2)
        for c in conns:
            c.close()
        srv.close()


def silent(conn: socket.socket) -> None:
    """Accept and never send a byte."""


def garbage_huge(conn: socket.socket) -> None:
    """A frame header announcing 2**61 bytes (what made Dask allocate exabytes)."""
    conn.sendall(struct.pack("Q", 2**61) + b"\x00" * 64)


def garbage_small(conn: socket.socket) -> None:
    """A plausible header, then bytes that are no handshake."""
    conn.sendall(struct.pack("Q", 40) + b"\x07" * 40)


def closes(conn: socket.socket) -> None:
    conn.close()


def handshake(conn: socket.socket) -> None:
    """What a Dask scheduler sends first (one msgpack frame: compression, python, pickle-protocol)."""
    import msgpack

    frame = msgpack.packb({"compression": None, "python": [3, 11, 7], "pickle-protocol": 5})
    body = struct.pack("QQ", 1, len(frame)) + frame
    conn.sendall(struct.pack("Q", len(body)) + body)


@pytest.fixture()
def short_timeouts(monkeypatch):
    monkeypatch.setattr(scheduler_probe, "CONNECT_TIMEOUT_S", 0.3)
    monkeypatch.setattr(scheduler_probe, "HANDSHAKE_TIMEOUT_S", 0.3)


def _study(address: str, out: Path, capsys) -> tuple[int, str, float]:
    """``decart study --scheduler address`` in a thread with a deadline (the old code never returned)."""
    result: list[int] = []
    argv = ["study", "--vary", "thigh_length=0.25:0.3:2", "--scheduler", address, "-o", str(out)]
    t0 = time.monotonic()
    th = threading.Thread(target=lambda: result.append(main(argv)), daemon=True)
    th.start()
    th.join(BOUND_S)
    elapsed = time.monotonic() - t0
    assert not th.is_alive(), f"decart study --scheduler {address} still running after {BOUND_S} s"
    return result[0], capsys.readouterr().err, elapsed


def _one_line(rc: int, err: str) -> str:
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("study:")]
    assert len(lines) == 1, err
    assert lines[0].startswith("decart study: error: --scheduler "), lines[0]
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(("behaviour", "words"), [
    (silent, "no Dask handshake within 0.3 s"),
    (garbage_huge, "not a Dask scheduler"),
    (garbage_small, "not a Dask handshake"),
    (closes, "closed the connection"),
], ids=["silent", "garbage-huge-frame", "garbage-small-frame", "closes"])
def test_study_refuses_a_hostile_scheduler_in_bounded_time(behaviour, words, short_timeouts, tmp_path, capsys):
    with listener(behaviour) as port:
        rc, err, elapsed = _study(f"tcp://127.0.0.1:{port}", tmp_path / "out", capsys)
    line = _one_line(rc, err)
    assert words in line
    assert elapsed < BOUND_S


@pytest.mark.parametrize("address", ["tls://127.0.0.1:1", "ucx://127.0.0.1:1", "ws://127.0.0.1:1",
                                     "inproc://127.0.0.1/1/2"])
def test_unsupported_schemes_are_one_line(address, short_timeouts, tmp_path, capsys):
    rc, err, _ = _study(address, tmp_path / "out", capsys)
    assert "transport is not supported" in _one_line(rc, err)


def test_a_closed_port_is_one_line(short_timeouts, tmp_path, capsys):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    rc, err, _ = _study(f"tcp://127.0.0.1:{port}", tmp_path / "out", capsys)
    assert "cannot connect" in _one_line(rc, err)


def test_the_probe_accepts_a_dask_handshake_and_parses_addresses():
    with listener(handshake) as port:
        addr = probe_scheduler(f"tcp://127.0.0.1:{port}", 0.5, 0.5)
    assert addr.url == f"tcp://127.0.0.1:{port}"
    assert parse_address("127.0.0.1:8786").url == "tcp://127.0.0.1:8786"
    assert parse_address("[::1]:9000").url == "tcp://[::1]:9000"
    assert parse_address("tcp://localhost").port == 8786
    for bad in ("tcp://127.0.0.1:0", "tcp://127.0.0.1:99999", "tcp://127.0.0.1:x", "tcp://:1", "a b:1", ""):
        with pytest.raises(InvalidInput, match="--scheduler"):
            parse_address(bad)


def test_a_scheduler_silent_after_the_first_handshake_is_refused_in_bounded_time(short_timeouts, tmp_path, capsys):
    seen: list[int] = []

    def once_then_silent(conn: socket.socket) -> None:
        seen.append(1)
        if len(seen) == 1:
            handshake(conn)  # the probe's connection gets a real handshake; Dask's own gets nothing

    with listener(once_then_silent) as port:
        rc, err, elapsed = _study(f"tcp://127.0.0.1:{port}", tmp_path / "out", capsys)
    assert "no complete Dask handshake within" in _one_line(rc, err)
    assert len(seen) >= 2 and elapsed < BOUND_S
