"""The server's temporary directories: named by owner process, removed on every exit path, swept at start.

Every temporary directory of the app (an uploaded model being checked, a Study tab's run parts, a FAST
job's copy of its upload in a worker) is made by :func:`temp_dir`, named
``decart-<kind>-<pid>-<random>`` in the system temporary directory. Three paths remove them:

* the ``with`` block (or the owner's ``cleanup()``) that made it, on success and on error;
* :func:`remove_own` on a clean stop (the app's lifespan end: Ctrl-C or SIGTERM), for the ones still
  held (a Study tab open at the time), and at interpreter exit;
* :func:`remove_of` when the server reaps a job worker it killed (a cancel, a time-out), and
  :func:`sweep` at start-up and after the job workers stop, for what a process left when it could not
  clean up (``kill -9``, a segfault): every such directory whose owner process is gone and that belongs
  to this user is removed. A live owner's directories are never touched.
"""

from __future__ import annotations

import atexit
import os
import re
import shutil
import tempfile
from pathlib import Path

#: ``decart-<kind>-<pid>-...``: the names :func:`temp_dir` makes.
NAME_PATTERN = re.compile(r"decart-(?P<kind>[a-z_]{1,32})-(?P<pid>[0-9]{1,10})-")


def temp_dir(kind: str) -> tempfile.TemporaryDirectory[str]:
    """A new temporary directory owned by this process (use as a context manager, or ``cleanup()`` it)."""
    if not re.fullmatch(r"[a-z_]{1,32}", kind):
        raise ValueError(f"temp dir kind {kind!r}: lower-case letters and '_'")
    return tempfile.TemporaryDirectory(prefix=f"decart-{kind}-{os.getpid()}-")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except OverflowError:
        return False
    return True


def _ours(entry: Path, pid: int | None = None) -> int | None:
    """The owner pid of one of our directories (None when the entry is not one, or belongs to another user)."""
    m = NAME_PATTERN.match(entry.name)
    if m is None or (pid is not None and int(m["pid"]) != pid):
        return None
    try:
        st = entry.lstat()
    except OSError:
        return None
    import stat

    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid():
        return None
    return int(m["pid"])


def _entries(root: str | Path | None) -> list[Path]:
    try:
        return list(Path(root or tempfile.gettempdir()).iterdir())
    except OSError:
        return []


def sweep(root: str | Path | None = None) -> list[Path]:
    """Remove the directories :func:`temp_dir` made in processes that are gone; returns those removed."""
    removed = []
    for entry in _entries(root):
        pid = _ours(entry)
        if pid is None or pid == os.getpid() or _alive(pid):
            continue
        shutil.rmtree(entry, ignore_errors=True)
        if not entry.exists():
            removed.append(entry)
    return removed


def remove_of(pid: int, root: str | Path | None = None) -> list[Path]:
    """Remove the directories of process ``pid`` once it is gone (a job worker just reaped); returns those removed."""
    if pid == os.getpid() or _alive(pid):
        return []
    removed = []
    for entry in _entries(root):
        if _ours(entry, pid) is not None:
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed


def remove_own(root: str | Path | None = None) -> list[Path]:
    """Remove every directory this process made with :func:`temp_dir` and still holds; returns those removed."""
    removed = []
    for entry in _entries(root):
        if _ours(entry, os.getpid()) is not None:
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed


_registered = False


def install() -> None:
    """Sweep dead processes' leftovers now and remove this process's directories at interpreter exit."""
    global _registered
    sweep()
    if not _registered:
        atexit.register(remove_own)
        _registered = True
