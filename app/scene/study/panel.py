"""Study: FAST of DecARt and DecARt-S over one or two design keys, run in the background with a live map.

The study runs in a worker process (one shared local pool for the server, so the scene's own threads
stay responsive), batch by batch; the ratio map (two keys) or the FAST lines (one key) are redrawn
as rows arrive. Capped at :data:`MAX_POINTS` points and one running study per tab; refusals name the
cap. A results file of ``decart study`` can be loaded instead (checked by
:func:`decart_kin.study.results_file.read_results`). The picture also stands in the 3D scene beside
the leg (:mod:`app.scene.study.map`): clicking a point there loads that design into the tab (leg,
rods, FAST follow it), as does picking it by number; the picture marks the loaded point.
"""

from __future__ import annotations

import atexit
import threading
from pathlib import Path
from typing import Any

import numpy as np

from decart_kin.design import FIELD_MAP, Design
from decart_kin.errors import DecartError, InvalidInput, UnreachableTarget
from decart_kin.study import LocalPool, StudyInterrupted, run_study, space_from_args
from decart_kin.study.evaluate import apply_changes
from decart_kin.study.picture import Picture, render_picture
from decart_kin.study.results_file import MAX_BYTES, read_results, row_changes

from ...tempdirs import temp_dir
from ..events import SessionClosed
from ..session import Session
from .map import StudyMap

#: Most points of a study started from the explorer, and most values along one axis.
MAX_POINTS = 64
MAX_AXIS = 8
#: The keys offered (the motor limits and the link masses that docs/study.md shows matter).
KEYS = ("leg_pitch_motor.effort", "leg_pitch_motor.velocity", "leg_length_motor.effort",
        "leg_length_motor.velocity", "thigh_mass", "shin_mass", "hip_link_mass", "foot_mass")
NONE = "(none)"
#: Most rows of the table under the picture (a results file may hold many more points: all are on the map).
MAX_TABLE_ROWS = 64

_POOL: LocalPool | None = None
_POOL_LOCK = threading.Lock()
#: pyplot is not thread-safe, and every tab draws its pictures on its own thread.
_PLOT_LOCK = threading.Lock()


def shared_pool() -> LocalPool:
    """The server's one study worker process (started on first use, shared by every tab)."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            _POOL = LocalPool(1)
            atexit.register(_POOL.close)  # stop the worker before the interpreter tears down
        return _POOL


class StudyPanel:
    """Keys, ranges, Run/Cancel, the live picture and the table of one tab's study."""

    def __init__(self, s: Session):
        """Add the panel's controls to the current GUI container of ``s``."""
        self.s = s
        g = s.gui
        g.add_markdown(f"DecARt-S / DecARt over one or two design keys (at most {MAX_POINTS} points, "
                       f"{MAX_AXIS} per key). Runs on the server's study worker; the map fills in as points arrive.")
        self.x_key = g.add_dropdown("x key", KEYS, initial_value="leg_pitch_motor.effort")
        self.x_lo = g.add_number("x from", 60.0)
        self.x_hi = g.add_number("x to", 240.0)
        self.x_n = g.add_number("x points", 4, min=1, max=MAX_AXIS, step=1)
        self.y_key = g.add_dropdown("y key", (NONE, *KEYS), initial_value="leg_length_motor.velocity")
        self.y_lo = g.add_number("y from", 10.0)
        self.y_hi = g.add_number("y to", 30.0)
        self.y_n = g.add_number("y points", 3, min=1, max=MAX_AXIS, step=1)
        self.b_run = g.add_button("Run study")
        self.b_cancel = g.add_button("Cancel study", disabled=True)
        self.upload = g.add_upload_button("Load a results file (results.parquet)", icon=None,
                                          hint=f"a results.parquet of `decart study`, at most {MAX_BYTES >> 20} MB")
        self.status = g.add_markdown("")
        g.add_markdown("**Click a point of the map in the 3D scene** (left of the leg) to load its design "
                       "into this tab; the map marks it in red.")
        self.show_map = g.add_checkbox("Map in the 3D scene", True)
        self.image = g.add_image(np.full((8, 8, 3), 255, dtype=np.uint8), label="study")
        self.table = g.add_markdown("")
        self.pick = g.add_number("point #", 0, min=0, step=1)
        self.b_load = g.add_button("Load point into this tab")
        self.rows: list[dict[str, Any]] = []
        self.keys: tuple[str, ...] = ()
        self.base: Design | None = None
        self.source = ""  #: where the rows came from: "study" (run here) or the results file's name
        self.selected: int | None = None  #: the point loaded into the tab (marked on the map)
        self.picture: Picture | None = None
        self.map = StudyMap(s, self._picked)
        self._frame_next = False
        self._cancel = threading.Event()
        self._thread: threading.Thread | None = None
        self._busy = False  #: a study started and its final status is not shown yet
        self._dir = temp_dir("study_tab")
        self._runs = 0
        self.b_run.on_click(lambda _: None if self.start() else None)
        self.b_cancel.on_click(lambda _: self.cancel())
        self.b_load.on_click(lambda _: None if self.load(int(self.pick.value)) else None)
        self.upload.on_upload(lambda _: self._on_upload())
        self.show_map.on_update(lambda _: self.map.set_enabled(bool(self.show_map.value)))
        s.events.subscribe(SessionClosed, lambda _: self.close())

    # -- actions ------------------------------------------------------------------------------
    def axes(self) -> list[str]:
        """The ``--vary`` strings of the current controls (InvalidInput naming a bad value or the cap)."""
        out = []
        for key, lo, hi, n in ((self.y_key.value, self.y_lo.value, self.y_hi.value, self.y_n.value),
                               (self.x_key.value, self.x_lo.value, self.x_hi.value, self.x_n.value)):
            if key == NONE:
                continue
            if key not in FIELD_MAP:
                raise InvalidInput(f"key {key!r}: choose one of {', '.join(KEYS)}")
            n = int(n)
            if not 1 <= n <= MAX_AXIS:
                raise InvalidInput(f"{key}: {n} points; valid range [1, {MAX_AXIS}] per key")
            out.append(f"{key}={float(lo)!r}:{float(hi)!r}:{n}")
        if len(out) == 2 and self.x_key.value == self.y_key.value:
            raise InvalidInput("x key and y key are the same; pick two keys or y = (none)")
        return out

    def start(self) -> bool:
        """Start a study of the controls' grid on this tab's design; False (with a message) if refused."""
        if self.running:
            self._say("Refused: a study is already running in this tab (one per tab); cancel it first.")
            return False
        try:
            space = space_from_args(vary=self.axes())
            if space.size > MAX_POINTS:
                raise InvalidInput(f"{space.size} points; the explorer runs at most {MAX_POINTS} per study "
                                   "(use `decart study` for more)")
        except DecartError as exc:
            self._say(f"Refused: {exc}")
            return False
        self.base = self.s.design
        self.keys = space.columns
        self.rows = []
        self.source, self.selected, self._frame_next = "study", None, True
        self._cancel.clear()
        self._runs += 1
        out = Path(self._dir.name) / f"run{self._runs}"
        self.b_run.disabled, self.b_cancel.disabled = True, False
        self._say(f"Running {space.size} points ...")
        self._thread = threading.Thread(target=self._run, args=(space, out), daemon=True, name="study-tab")
        self._busy = True
        self._thread.start()
        return True

    def cancel(self) -> None:
        """Stop the running study after the batch in progress (its finished rows stay)."""
        self._cancel.set()

    @property
    def running(self) -> bool:
        """Whether a study runs in this tab (until its final status is shown, so nothing overwrites a later one)."""
        return self._busy

    def load_results(self, name: str, data: bytes) -> bool:
        """Show a results file's map or lines (its points then load like a study's); False (and why) if refused.

        The file is checked completely (:func:`~decart_kin.study.results_file.read_results`) before it
        replaces the tab's table; a running study is not interrupted (the file is refused instead).
        """
        if self.running:
            self._say("Refused results file: a study is running in this tab; cancel it first.")
            return False
        try:
            res = read_results(data, name)
        except DecartError as exc:
            self._say(f"Refused results file: {exc}")
            return False
        self.rows, self.keys, self.base = list(res.rows), res.keys, self.s.design
        self.source, self.selected, self._frame_next = res.name, None, True
        n_bad = sum(1 for r in self.rows if not r["valid"])
        self.s.defer("study.rows", lambda: self._draw(
            f"Loaded {res.name}: {len(self.rows)} points ({n_bad} invalid) over {', '.join(self.keys)}."))
        return True

    def _on_upload(self) -> None:
        f = self.upload.value
        if f is not None:
            self.load_results(f.name, f.content)

    def _picked(self, index: int) -> None:
        """A point of the scene map was clicked."""
        self.pick.value = index  # type: ignore[misc]  # viser's setter
        self.load(index)

    def load(self, index: int) -> bool:
        """Load row ``index`` of the table (a study's or a results file's) into this tab and mark it on the map."""
        row = next((r for r in self.rows if r["index"] == index), None)
        if row is None or self.base is None:
            last = max((r["index"] for r in self.rows), default=-1)
            self._say(f"No point #{index}: the table has points 0 to {last}.")
            return False
        if not row["valid"]:
            self._say(f"Point #{index} is invalid: {row['reason']}")
            return False
        changes = {k: row[k] for k in self.keys} if self.source == "study" else row_changes(row)
        try:
            design = apply_changes(self.base, changes)
        except DecartError as exc:
            self._say(f"Point #{index} cannot be loaded: {exc}")
            return False
        try:
            self.s.set_design(design)
        except UnreachableTarget as exc:  # no pose to show: the tab keeps its design
            self._say(f"Point #{index} cannot be shown: {exc}")
            return False
        self.selected = index
        msg = f"Loaded point #{index}: " + ", ".join(f"{k} = {_fmt(row[k])}" for k in self.keys) + why(row)
        self._say(msg)
        self.s.defer("study.rows", lambda: self._draw(msg))
        return True

    def close(self) -> None:
        """The tab went: stop the study and drop its files."""
        self._cancel.set()
        self.map.picture = None
        if self._thread is not None:
            self._thread.join(timeout=30)
        self._dir.cleanup()

    # -- background -----------------------------------------------------------------------------
    def _run(self, space: Any, out: Path) -> None:
        try:
            s = run_study(space, out, base=self.base, backend=shared_pool(), progress=False,
                          cancel=self._cancel.is_set, on_rows=lambda rows, done, total: self._got(rows, done, total))
            msg = f"Done: {s.points} points ({s.invalid} invalid) in {s.elapsed_s:.1f} s."
            if s.best:
                msg += f" Largest DecARt-S/DecARt ratio {s.best['ratio']:.2f} at point #{s.best['index']}."
        except StudyInterrupted as exc:
            msg = f"Cancelled: {exc.summary.stored} of {exc.summary.points} points computed."
        except DecartError as exc:
            msg = f"Failed: {exc}"
        self.s.defer("study.done", lambda: self._finish(msg))

    def _got(self, rows: list[dict[str, Any]], done: int, total: int) -> None:
        self.rows = sorted(self.rows + rows, key=lambda r: r["index"])
        self.s.defer("study.rows", lambda: self._draw(f"{done} of {total} points ..."))

    def _finish(self, msg: str) -> None:
        try:
            self.b_run.disabled, self.b_cancel.disabled = False, True
            self._draw(msg)
        finally:
            self._busy = False

    def _draw(self, msg: str) -> None:
        self._say(msg)
        lines = ["| # | " + " | ".join(self.keys) + " | DecARt [s] | DecARt-S [s] | ratio | DecARt limited by "
                 "| DecARt-S limited by |",
                 "|---|" + "---|" * (len(self.keys) + 5)]
        for r in self.rows[:MAX_TABLE_ROWS]:
            vals = " | ".join(_fmt(r[k]) for k in self.keys)
            if r["valid"]:
                f = [("-" if r[c] is None else f"{r[c]:.3f}") for c in ("fast_decart_s", "fast_serial_s", "ratio")]
                f += [_limit(r, "decart"), _limit(r, "serial")]
                lines.append(f"| {r['index']} | {vals} | {' | '.join(f)} |")
            else:
                lines.append(f"| {r['index']} | {vals} | invalid | | | | |")
        if len(self.rows) > MAX_TABLE_ROWS:
            lines.append(f"\n({len(self.rows) - MAX_TABLE_ROWS} more points on the map)")
        lines.append(f"\n{LIMITS_NOTE}")
        self.table.content = "\n".join(lines)
        try:
            with _PLOT_LOCK:
                picture = render_picture(self.rows, self.keys, selected=self.selected)
        except (ImportError, InvalidInput, ValueError):
            return  # matplotlib missing or too few points to draw: the table still shows every row
        self.image.image = np.ascontiguousarray(picture.image[..., :3])
        self.map.show(picture, frame_camera=self._frame_next)
        self._frame_next = False
        self.picture = picture

    def _say(self, text: str) -> None:
        self.status.content = text


#: Under the table: how to read the limit columns and the map cells' D:/S: lines.
LIMITS_NOTE = (
    "*Limited by*: what stopped that leg's FAST search, the limit its first failing trial hit (τ: a joint's "
    "torque, q̇: its speed, motor τ / q̇: an ankle motor's; none: the foot's tracking error alone). The map's "
    "cells say the same (D: DecARt, S: DecARt-S). A ratio below 1 means DecARt-S is the faster there."
)
_KINDS = {"torque": "torque", "velocity": "speed", "motor_torque": "motor torque",
          "motor_velocity": "motor speed"}


def _limit(row: dict[str, Any], leg: str) -> str:
    """A table cell: the limit that stopped ``leg`` ("decart" or "serial") at this row."""
    kind, joint = row.get(f"limiting_{leg}_kind"), row.get(f"limiting_{leg}_joint")
    if kind is None:
        return "-"
    return "none (tracking error)" if kind == "none" else f"{joint} {_KINDS.get(kind, kind)}"


def why(row: dict[str, Any]) -> str:
    """What limits each leg at ``row``, and which is the faster: the sentence after "Loaded point #k ..."."""
    fd, fs = row.get("fast_decart_s"), row.get("fast_serial_s")
    if not row.get("valid") or fd is None or fs is None:
        return ""
    faster = "DecARt-S is the faster here" if fs < fd else "DecARt is the faster here"

    def stopped(leg: str) -> str:
        kind = row.get(f"limiting_{leg}_kind")
        if kind is None:
            return "limit not recorded"
        if kind == "none":
            return "stopped by its foot tracking error (no limit saturated)"
        return f"stopped by its {_limit(row, leg)} limit"

    return f". {faster}: DecARt {fd:.3f} s, {stopped('decart')}; DecARt-S {fs:.3f} s, {stopped('serial')}."


def _fmt(v: Any) -> str:
    return f"{v:g}" if isinstance(v, (int, float)) else str(v)
