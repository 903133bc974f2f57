"""Server-wide explorer state: the current design (shared by the REST API; new browser tabs start from it).

Guarded by one lock: REST requests run on uvicorn's threads and viser callbacks on
viser's thread pool. A failed update leaves the previous design in place.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping

from decart_kin.design import Design, default_design
from decart_kin.design.check import check_design, loads_checked

from .jobs import JobManager


class ExplorerState:
    """The current design and the background jobs of one server."""

    def __init__(self, design: Design | None = None, jobs: JobManager | None = None):
        self._lock = threading.Lock()
        self._design = design or default_design()
        self.jobs = jobs or JobManager()
        self.viser_port: int | None = None
        self.viser_host: str | None = None

    @property
    def design(self) -> Design:
        """The current design (thread-safe read)."""
        with self._lock:
            return self._design

    def update_values(self, changes: Mapping[str, float]) -> Design:
        """Change some flat keys of the current design; raises InvalidDesign (every bad key) and keeps the old one."""
        with self._lock:
            new = self._design.with_values(dict(changes))
            check_design(new, source="changed design")
            self._design = new
            return new

    def replace_from_text(self, text: str) -> Design:
        """Replace the design by a TOML design file's text; raises InvalidDesign and keeps the old one."""
        new = loads_checked(text, source="uploaded design")
        with self._lock:
            self._design = new
            return new

    def reset(self) -> Design:
        """Go back to the shipped default design."""
        with self._lock:
            self._design = default_design()
            return self._design
