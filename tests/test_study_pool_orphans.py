"""A study pool's workers leave with their coordinator, even when it is killed (``kill -9``) mid-study.

A ``ProcessPoolExecutor`` worker holds both ends of its call-queue pipe, so it never sees the coordinator go:
before the fix a server killed while its Study tab's pool was up left the worker sleeping as an orphan
(180 MB each, seen after an e2e run).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

COORDINATOR = textwrap.dedent("""
    import os, signal, sys
    from decart_kin.study import LocalPool

    if __name__ == "__main__":
        pool = LocalPool(1)
        print(pool.submit(os.getpid).result(), flush=True)  # the worker's pid
        os.kill(os.getpid(), signal.SIGKILL)
""")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as fh:  # a zombie is gone for our purpose (nothing runs, no memory held)
        return fh.read().rsplit(")", 1)[1].split()[0] != "Z"


def test_pool_worker_exits_when_its_coordinator_is_killed(tmp_path):
    script = tmp_path / "coordinator.py"
    script.write_text(COORDINATOR)
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    log = tmp_path / "out.txt"
    with log.open("w") as fh:  # a file, not a pipe: an orphaned worker would hold a pipe open
        code = subprocess.run([sys.executable, str(script)], stdout=fh, stderr=subprocess.STDOUT, env=env,
                              timeout=120).returncode
    assert code == -9, log.read_text()  # the coordinator really died by SIGKILL, no clean shutdown
    worker = int(log.read_text().split()[0])
    deadline = time.monotonic() + 60  # a failure bound, not a speed claim: the watch polls every 0.5 s
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.1)
    alive = _alive(worker)
    if alive:
        os.kill(worker, 9)
    assert not alive, f"pool worker {worker} outlived its killed coordinator"
