"""Item 9 of issue 21: the server's temporary files go on every exit path, and a start sweeps dead processes' ones.

Before: a crash left the uploaded file in the temporary directory, and a SIGTERM with a Study tab open
left its run parts. Each test points the temporary directory at its own folder (``TMPDIR`` for a child
process, ``tempfile.tempdir`` in this one) and makes the leftovers with a real process that dies.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import pytest

from app import tempdirs
from tests.e2e.helpers import free_port

REPO = Path(__file__).resolve().parents[2]

_CRASH = """
import os, signal, sys
from app.tempdirs import temp_dir
d = temp_dir("upload")
open(os.path.join(d.name, "leg.urdf"), "w").write("<robot name='r'/>")
print(d.name, flush=True)
os.kill(os.getpid(), signal.SIGKILL)  # a crash: no finaliser, no atexit
"""


def _crashed_leftover(tmp: Path) -> Path:
    env = dict(os.environ, TMPDIR=str(tmp), PYTHONPATH=str(REPO))
    res = subprocess.run([sys.executable, "-c", _CRASH], env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == -signal.SIGKILL, res.stderr
    left = Path(res.stdout.strip())
    assert left.parent == tmp and (left / "leg.urdf").is_file()  # the crash left it, as the issue says
    return left


@pytest.fixture()
def tmp_root(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    return tmp_path


def test_sweep_removes_only_dead_processes_directories(tmp_root: Path):
    dead = _crashed_leftover(tmp_root)
    held = tempdirs.temp_dir("study_tab")  # held by this (live) process: kept
    mine = Path(held.name)
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        live = tmp_root / f"decart-upload-{sleeper.pid}-x"
        live.mkdir()
        other = tmp_root / "decart-notes"
        other.mkdir()
        assert tempdirs.sweep() == [dead]
        assert not dead.exists()
        assert mine.is_dir() and live.is_dir() and other.is_dir()
    finally:
        sleeper.kill()
        sleeper.wait()
    assert tempdirs.sweep() == [live]  # its owner is gone now
    held.cleanup()


def test_the_app_sweeps_at_start_and_removes_its_own_at_stop(tmp_root: Path):
    from fastapi.testclient import TestClient

    from app.main import create_app

    dead = _crashed_leftover(tmp_root)
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
        assert not dead.exists()  # swept at start
        tab = tempdirs.temp_dir("study_tab")  # e.g. an open Study tab's run parts
        held = Path(tab.name)
        (held / "run1" / "parts").mkdir(parents=True)
        (held / "run1" / "parts" / "part-1.parquet").write_bytes(b"PAR1")
        assert c.get("/api/health").status_code == 200
    assert not held.exists()  # removed when the app stopped, while the tab still held it
    del tab


def test_sigterm_stops_decart_serve_without_leftovers(tmp_path: Path):
    leftover = _crashed_leftover(tmp_path)
    port = free_port()
    env = dict(os.environ, TMPDIR=str(tmp_path), PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, "-m", "app", "serve", "--port", str(port)], cwd=REPO, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            line = proc.stdout.readline() if proc.stdout else ""
            if not line or "open http" in line:
                break
        assert httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=10).status_code == 200
        assert not leftover.exists()  # the start swept the crashed process's upload
        # what a Study tab open in the server holds: a directory of the server's own, with run parts
        held = tmp_path / f"decart-study_tab-{proc.pid}-test" / "run1" / "parts"
        held.mkdir(parents=True)
        (held / "part-1.parquet").write_bytes(b"PAR1")
        proc.send_signal(signal.SIGTERM)
        proc.wait(60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert not (tmp_path / f"decart-study_tab-{proc.pid}-test").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith("decart-")]


def hold_a_temp_dir(tmp: str, ready) -> None:
    """A job worker's work: a temporary directory with the uploaded file, then it waits to be killed."""
    tempfile.tempdir = tmp
    d = tempdirs.temp_dir("upload")
    (Path(d.name) / "leg.urdf").write_text("<robot name='r'/>")
    ready.send(d.name)
    time.sleep(120)


def test_a_killed_job_worker_leaves_nothing_once_reaped(tmp_root: Path):
    from app.jobs._worker import Worker, context

    ctx = context()
    ours, theirs = ctx.Pipe(duplex=True)
    proc = ctx.Process(target=hold_a_temp_dir, args=(str(tmp_root), theirs), daemon=True)
    proc.start()
    assert ours.poll(120)
    held = Path(ours.recv())
    assert held.is_dir()
    Worker(proc, ours).close()  # SIGKILL (a cancel), then reap: its directory goes
    assert not held.exists()
