"""Compare: pin the tab's design as A, keep changing it (B), see A as a ghost leg and a table of both.

"Pin as A" freezes the current design. A is drawn as a translucent ghost overlaid on
the leg, its sole at the same target by its own IK (the geometry difference shows);
the table compares A and B: FAST of both legs and their limits, reach, rod margins,
leg mass and motor limits. FAST of A is taken from the tab's runs of that design, or
run once when it has none. A's files can be downloaded here (B's in the Export tab).
"""

from __future__ import annotations

import functools
from typing import Any

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import Design
from decart_kin.errors import DecartError, UnreachableTarget
from decart_kin.fast import FastResult

from ...files import FileKind, model_file
from ...jobs import FastJobResult, fast_job
from ..downloads import send_download
from ..events import LEGS, DesignChanged, FastFinished, LegName, PoseChanged, SessionClosed
from ..session import Session
from ..target import PoseUpdate
from ..theme import GHOST_RGB
from ..views.leg import LegView
from ..views.urdf_scene import decart_urdf
from .figures import DesignFigures, ab_table, changed_keys, figures

GHOST_OPACITY = 0.35


class ComparePanel:
    """Pin as A, the ghost of A, the A/B table and A's downloads."""

    def __init__(self, s: Session):
        """Add the panel's controls to the current GUI container of ``s``."""
        self.s = s
        g = s.gui
        self.a: Design | None = None
        self.ghost: LegView | None = None
        self.fast: dict[str, dict[LegName, FastResult | None]] = {}  #: design digest -> each leg's FAST
        self._figures: dict[str, DesignFigures] = {}
        self._jobs: list[str] = []
        g.add_markdown("**A/B**: pin the design as **A**, change it (**B**), compare. A stays in the scene as a "
                       "translucent ghost with its sole where B's is.")
        self.b_pin = g.add_button("Pin as A")
        self.show_ghost = g.add_checkbox("Show the ghost of A", True)
        self.table = g.add_markdown("Nothing pinned yet.")
        self.changes = g.add_markdown("")
        #: why the ghost is not where B's sole is ('' when it is)
        self.ghost_note = g.add_markdown("")
        self.b_a_design = g.add_button("Download A: design file (.toml)", disabled=True)
        self.b_a_urdf = g.add_button("Download A: URDF (DecARt)", disabled=True)
        self.message = g.add_markdown("")
        self.b_pin.on_click(lambda _: self.pin())
        self.show_ghost.on_update(lambda _: self._ghost_visibility())
        self.b_a_design.on_click(lambda e: self._send(e, "design"))
        self.b_a_urdf.on_click(lambda e: self._send(e, "urdf"))
        s.events.subscribe(FastFinished, self._on_fast)
        s.events.subscribe(DesignChanged, lambda _: self._redraw())
        s.events.subscribe(PoseChanged, lambda e: self._pose_ghost(e.update))
        s.events.subscribe(SessionClosed, lambda _: self._cancel())

    def pin(self) -> None:
        """Freeze the current design as A (replacing an earlier A), draw its ghost and its column."""
        s = self.s
        with s.lock:
            self.a = s.design
            if self.ghost is not None:
                self.ghost.remove()
            self.ghost = LegView(s.target, decart_urdf(self.a), "/ghost_a", color=GHOST_RGB, opacity=GHOST_OPACITY)
            self._ghost_visibility()
            if s.last is not None:
                self._pose_ghost(s.last)
            self.b_a_design.disabled = self.b_a_urdf.disabled = False
            if self.a.digest() not in self.fast:
                self._run_fast(self.a)
            self.message.content = f"Pinned A = design {self.a.digest()[:8]}."
            self._redraw()

    def _run_fast(self, design: Design) -> None:
        """FAST of both legs of A, once (its results go to this panel only)."""
        self._cancel()
        digest = design.digest()
        self.fast[digest] = {leg: None for leg in LEGS}
        for leg in LEGS:
            self._jobs.append(self.s.state.jobs.submit(
                "fast", f"{leg} (A)", fast_job(design, serial=leg == "DecARt-S"),
                on_change=functools.partial(self._on_job, digest, leg)))

    def _on_job(self, digest: str, leg: LegName, snap: dict[str, Any]) -> None:
        with self.s.lock:
            if self.s.closed:
                return
            if snap["status"] == "done":
                job: FastJobResult = snap["result"]
                self.fast.setdefault(digest, {})[leg] = job.result
                self._redraw()
            elif snap["status"] == "failed":
                self.message.content = f"Warning: FAST of A ({leg}): {snap['error']}"

    def _on_fast(self, e: FastFinished) -> None:
        self.fast[e.design_digest] = dict(e.results)
        self._redraw()

    def _fig(self, d: Design) -> DesignFigures:
        key = d.digest()
        if key not in self._figures:
            self._figures[key] = figures(d)
        return self._figures[key]

    def _redraw(self) -> None:
        if self.a is None:
            return
        b = self.s.design
        self.table.content = ab_table(self._fig(self.a), self._fig(b), self.fast.get(self.a.digest(), {}),
                                      self.fast.get(b.digest(), {}))
        self.changes.content = changed_keys(self.a, b)

    def _ghost_visibility(self) -> None:
        if self.ghost is not None:
            self.ghost.frame.visible = bool(self.show_ghost.value)

    def _pose_ghost(self, u: PoseUpdate) -> None:
        """A's leg with its sole at B's sole pose (A's own closed-form IK); out of A's reach it stays."""
        if self.ghost is None or self.a is None:
            return
        r = u.reached
        try:
            q = r.solve(self.a)
        except UnreachableTarget as exc:
            self.ghost_note.content = (
                f"**The ghost of A stays at its last pose:** A cannot put its sole where B's is "
                f"(x {r.x:+.3f} m, y {r.y:+.3f} m, height {r.height:.3f} m): {exc}.")
            return
        if self.ghost_note.content:
            self.ghost_note.content = ""
        self.ghost.set_joints(dict(zip(ACTUATED_JOINTS, q, strict=True)))

    def files(self, kind: FileKind) -> tuple[str, bytes]:
        """(file name, bytes) of A as ``kind`` ("design" or "urdf")."""
        if self.a is None:
            raise DecartError("nothing pinned as A yet")
        return model_file(self.a, kind)

    def _send(self, event: Any, kind: FileKind) -> None:
        sent = send_download(event, kind, self.files, self.message)
        if sent is not None:
            self.message.content = f"Downloaded A: {sent[0]} ({len(sent[1])} bytes)"

    def _cancel(self) -> None:
        for job_id in self._jobs:
            self.s.state.jobs.cancel(job_id)
        self._jobs = []
