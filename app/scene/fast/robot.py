"""FAST tab, "Add a robot": uploaded URDF/MJCF legs measured as columns beside DecARt and DecARt-S (several, removable).

The form takes what ``decart fast --urdf`` takes: the file (viser's upload button), the foot frame,
the hip-pitch joint, the leg joints (comma-separated, chain order), the knee joint (blank: the one leg
joint named ``knee``) and ``NAME=VALUE`` parameters (comma-separated, e.g. ``springs=compliant``).
After an upload the leg fields are filled with :func:`decart_kin.fast.leg_guess.guess_leg`'s guesses.

Untrusted input: the same limits as ``POST /api/fast`` (:mod:`app.fast_upload`: size, a bare file
name, no DTD or entities, a temporary folder); every field is checked before anything is replaced
or queued, and a refusal names the field. The run is a job of the tab (:meth:`app.jobs.JobManager.submit`,
the tab's per-client cap), with progress, cancelled by a new run of the same file, its removal or when the
tab closes.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import viser
from pydantic import ValidationError

from decart_kin.errors import DecartError, InvalidInput
from decart_kin.fast import FastParams, FastResult

from ...fast_upload import FILENAME_PATTERN, MAX_UPLOAD_CHARS, ModelUpload, fast_file_job, guess_uploaded_leg
from ...jobs import FastJobResult, client_key
from ..events import LEGS, SessionClosed
from ..session import Session

#: The form's fields: label shown, ModelUpload key.
FIELDS = {"file": "file", "foot_frame": "foot frame", "hip_pitch_joint": "hip-pitch joint",
          "leg_joints": "leg joints", "knee_joint": "knee joint", "params": "params"}
_NAME_OK = re.compile(FILENAME_PATTERN)


class FieldRefused(InvalidInput):
    """A refused form value: ``field`` names the form field (a key of :data:`FIELDS`)."""

    def __init__(self, field: str, message: str):
        """Keep the field and the message."""
        super().__init__(message)
        self.field = field

    def __str__(self) -> str:
        """``<field label>: <message>``."""
        return f"{FIELDS[self.field]}: {self.args[0]}"


def check_file(name: str, content: bytes) -> str:
    """The text of an uploaded model file, or FieldRefused("file") naming what is wrong with it."""
    if not name:
        raise FieldRefused("file", "upload a URDF (.urdf) or MJCF (.xml) file first")
    if not _NAME_OK.match(name):
        raise FieldRefused("file", f"file name {name[:70]!r}: 1-64 letters, digits, '_', '.', '-', "
                                   f"ending in .urdf or .xml")
    if len(content) > MAX_UPLOAD_CHARS:
        raise FieldRefused("file", f"{name} is {len(content)} bytes; at most {MAX_UPLOAD_CHARS} are read")
    try:
        return content.decode("utf-8")
    except UnicodeDecodeError:
        raise FieldRefused("file", f"{name} is not UTF-8 text (a URDF or MJCF XML file is)") from None


def _field_of(message: str) -> str:
    """The form field a library refusal is about (named first, before its list of choices); ``file`` when none."""
    head = message.lower().split(";")[0]
    found = [(head.find(w), field) for words, field in (
        (("leg joint",), "leg_joints"), (("foot frame",), "foot_frame"),
        (("hip pitch joint", "hip_pitch_joint", "hip-pitch joint"), "hip_pitch_joint"),
        (("knee joint", "knee_joint"), "knee_joint")) for w in words if w in head]
    return min(found)[1] if found else "file"


def parse_form(name: str, text: str, foot: str, hip: str, leg: str, knee: str, params: str):
    """The checked FAST job of the form's values; FieldRefused naming the first bad field."""
    joints = [j.strip() for j in re.split(r"[,\s]+", leg[:4096]) if j.strip()]
    if len(joints) < 2:
        raise FieldRefused("leg_joints", f"at least two joints, comma-separated (hip pitch and knee among them); "
                                         f"got {joints}")
    items = [p.strip() for p in params[:4096].split(",") if p.strip()]
    try:
        fp = FastParams.from_items(items)
    except InvalidInput as exc:
        raise FieldRefused("params", str(exc).replace("--param ", "")) from None
    try:
        upload = ModelUpload(filename=name, content=text, foot_frame=foot.strip(), hip_pitch_joint=hip.strip(),
                             leg_joints=joints, knee_joint=knee.strip() or None)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = str(err["loc"][0]) if err.get("loc") else "file"
        field = {"filename": "file", "content": "file"}.get(key, key if key in FIELDS else "file")
        raise FieldRefused(field, str(err.get("msg", exc))) from None
    try:
        return fast_file_job(upload, fp)
    except InvalidInput as exc:
        raise FieldRefused(_field_of(str(exc)), str(exc)) from None


def column_name(filename: str) -> str:
    """The robot's column in the FAST table: the file's stem, never one of the design legs' names.

    At most 20 characters, so the table keeps its width.
    """
    stem = Path(filename).stem or "robot"
    stem = stem if len(stem) <= 20 else stem[:19] + "…"
    return f"{stem} (file)" if stem in LEGS else stem


#: Most uploaded robots side by side in the FAST table (it keeps its width at 1280 px).
MAX_ROBOTS = 4


@dataclass
class Robot:
    """One uploaded robot's column: its name, latest run number, job, status and result."""

    name: str
    run: int = 0
    job: str | None = None
    status: str = ""
    result: FastResult | None = None


class RobotRow:
    """The "Add a robot" folder: the form, and every added robot's job and result (:attr:`robots`, in order added).

    ``name``, ``result`` and ``status`` are those of the robot added last (empty before the first).
    """

    def __init__(self, s: Session, on_change: Callable[[], None]):
        """Add the folder to the current GUI container of ``s``; ``on_change`` redraws the table and chart."""
        self.s = s
        self.on_change = on_change
        #: the added robots by column name, in the order added
        self.robots: dict[str, Robot] = {}
        self._last = ""
        self._file: tuple[str, str] | None = None  # (bare name, text) of the accepted upload
        self._run = 0
        g = s.gui
        with g.add_folder("Add a robot (URDF or MJCF)", expand_by_default=False):
            g.add_markdown("Measure any robot's leg with the same procedure: upload its URDF or MJCF, check the leg "
                           f"(guessed from the names), then **Add as a column**. Up to {MAX_ROBOTS} robots stay "
                           "side by side; uploading the same file again re-measures its column.")
            self.upload = g.add_upload_button("Upload URDF / MJCF", mime_type=".urdf,.xml",
                                              hint="a .urdf or MJCF .xml file, at most 1.5 MB, no meshes needed")
            self.file_note = g.add_markdown("No file yet.")
            self.foot = g.add_text("Foot frame", "", hint="the frame (link/body) whose origin is the foot point")
            self.hip = g.add_text("Hip-pitch joint", "", hint="the joint the leg swings about")
            self.leg = g.add_text("Leg joints", "", hint="comma-separated, root to foot; other joints are locked")
            self.knee = g.add_text("Knee joint", "", hint="blank: the one leg joint whose name contains 'knee'")
            self.params = g.add_text("Params", "", hint="NAME=VALUE, comma-separated, e.g. springs=compliant")
            self.b_add = g.add_button("Add as a column",
                                      hint="measures the robot's FAST and adds it as a column of the table")
            self.progress = g.add_progress_bar(0.0, animated=False)
            self.message = g.add_markdown("")
            self.remove_choice = g.add_dropdown("Robot to remove", ("–",), initial_value="–", visible=False)
            self.b_remove = g.add_button("Remove its column", visible=False)
        self.upload.on_upload(lambda e: self._on_upload(e.target.value))
        self.b_add.on_click(lambda _: self._on_add())
        self.b_remove.on_click(lambda _: self._on_remove())
        s.events.subscribe(SessionClosed, lambda _: self.cancel())

    @property
    def name(self) -> str:
        """The column of the robot added last ('' before the first)."""
        return self._last if self._last in self.robots else ""

    @property
    def result(self) -> FastResult | None:
        """The FAST result of the robot added last (None until it is done)."""
        r = self.robots.get(self.name)
        return None if r is None else r.result

    @property
    def status(self) -> str:
        """The status of the robot added last ('' before the first)."""
        r = self.robots.get(self.name)
        return "" if r is None else r.status

    # the form -----------------------------------------------------------------
    def _refuse(self, exc: Exception) -> None:
        self.message.content = f"**Refused** – {exc}"

    def _on_upload(self, f: viser.UploadedFile) -> None:
        self.accept_file(f.name, f.content)

    def accept_file(self, name: str, content: bytes) -> bool:
        """Check an uploaded file and fill the leg fields with guesses; a refusal keeps the previous file."""
        try:
            text = check_file(name, content)
            guess = guess_uploaded_leg(name, text)  # read in a capped process of its own, never here
        except FieldRefused as exc:
            self._refuse(exc)
            return False
        except DecartError as exc:
            self._refuse(FieldRefused("file", str(exc)))
            return False
        with self.s.lock:
            self._file = (name, text)
            self.foot.value = guess.foot_frame  # type: ignore[misc]  # viser's setter
            self.hip.value = guess.hip_pitch_joint  # type: ignore[misc]  # viser's setter
            self.leg.value = ", ".join(guess.leg_joints)  # type: ignore[misc]  # viser's setter
            self.knee.value = guess.knee_joint  # type: ignore[misc]  # viser's setter
            self.file_note.content = (f"**{name}** ({len(content) / 1000:.1f} kB): {len(guess.joints)} joints. "
                                      f"Leg guessed from the names; correct it if needed.")
            self.message.content = "Press **Add as a row**."
        return True

    def _on_add(self) -> None:
        self.add()

    def add(self) -> str | None:
        """Check the form and start the robot's FAST job as a column beside the others; returns the job id.

        The same file added again re-measures its own column (cancelling its previous job); a further
        robot beyond :data:`MAX_ROBOTS` is refused (remove one first).
        """
        name, text = self._file or ("", "")
        try:
            if not name:
                raise FieldRefused("file", "upload a URDF (.urdf) or MJCF (.xml) file first")
            job = parse_form(name, text, str(self.foot.value), str(self.hip.value), str(self.leg.value),
                             str(self.knee.value), str(self.params.value))
            column = column_name(name)
            if column not in self.robots and len(self.robots) >= MAX_ROBOTS:
                raise FieldRefused("file", f"{len(self.robots)} robots are in the table already (at most "
                                           f"{MAX_ROBOTS}): remove one first ({', '.join(self.robots)})")
        except FieldRefused as exc:
            self._refuse(exc)
            return None
        s = self.s
        with s.lock:
            old = self.robots.get(column)
            if old is not None and old.job is not None:
                s.state.jobs.cancel(old.job)
            self._run += 1
            robot = self.robots[column] = Robot(column, run=self._run, status="queued")
            self._last = column
            try:
                robot.job = s.state.jobs.submit(
                    "fast", column, job, on_change=functools.partial(self._on_job, column, self._run),
                    client=client_key("tab", getattr(s.target, "client_id", "server")))
            except DecartError as exc:  # this tab's job cap or a full queue
                robot.status = "failed"
                self._refuse(exc)
                self._show_removable()
                self.on_change()
                return None
            self.progress.value = 0.0  # type: ignore[misc]  # viser's setter
            self.message.content = f"Running FAST on **{column}**…"
            self._show_removable()
        self.on_change()
        return robot.job

    def _on_remove(self) -> None:
        self.remove(str(self.remove_choice.value))

    def remove(self, column: str) -> bool:
        """Take ``column``'s robot out of the table (cancelling its job); False when there is no such robot."""
        with self.s.lock:
            robot = self.robots.pop(column, None)
            if robot is None:
                return False
            if robot.job is not None:
                self.s.state.jobs.cancel(robot.job)
            self.message.content = f"**{column}** removed."
            self._show_removable()
        self.on_change()
        return True

    def _show_removable(self) -> None:
        names = tuple(self.robots)
        self.remove_choice.options = names or ("–",)
        self.remove_choice.value = names[-1] if names else "–"  # type: ignore[misc]  # viser's setter
        self.remove_choice.visible = self.b_remove.visible = bool(names)

    def _on_job(self, column: str, run: int, snap: dict[str, Any]) -> None:
        with self.s.lock:
            robot = self.robots.get(column)
            if robot is None or run != robot.run or self.s.closed:
                return
            status = snap["status"]
            self.progress.value = 100.0 * float(snap["progress"])  # type: ignore[misc]  # viser's setter
            robot.status = f"{100 * snap['progress']:.0f} %" if status == "running" else status
            line = str(snap.get("message") or "")
            if status == "running" and line:
                self.message.content = f"**{column}**: {line}"
            elif status == "failed":
                self.message.content = f"**Refused** – {column}: {snap['error']}"
            elif status == "done":
                res: FastJobResult = snap["result"]
                robot.result = res.result
                robot.job = None
                fast = "no duration passes" if res.result.fast_s is None else f"FAST {res.result.fast_s:.3f} s"
                self.message.content = f"**{column}** added: {fast}."
            elif status == "cancelled":
                self.message.content = f"**{column}**: cancelled."
            self.on_change()  # under the lock: the table never shows a state older than this one

    def cancel(self) -> None:
        """Cancel every robot's running job."""
        for robot in list(self.robots.values()):
            if robot.job is not None:
                self.s.state.jobs.cancel(robot.job)
                robot.job = None
