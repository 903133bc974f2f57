"""FAST of an uploaded URDF/MJCF leg (``POST /api/fast`` with ``model``): the request part and the job.

Untrusted input: the file travels as text in the JSON body (the body limit applies), its name is a
bare file name (no folders), its size is bounded, and :func:`decart_kin.model_prescan.prescan` (with
``uploaded=True``) refuses, before any C++ reader sees the text, DTDs, entities, trees and chains past
the stated bounds, MJCF generators, includes and attachments, every file reference and every non-finite
number. The text is written into a fresh temporary folder under its bare name. The leg is loaded once to
refuse a bad file with 422 before a job is queued, in a capped process of its own
(:func:`app.model_parse.run_isolated`, never the server's process), and again in the job's worker process.
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from pydantic import BaseModel, ConfigDict, Field

from decart_kin.errors import InvalidInput
from decart_kin.fast import FastParams
from decart_kin.model_prescan import prescan

from .model_parse import run_isolated
from .tempdirs import temp_dir

#: Largest uploaded model text [characters] (the peer models are 19-60 kB; the body limit is 2 MB).
MAX_UPLOAD_CHARS = 1_500_000
#: An uploaded model's file name: a bare name ending in .urdf or .xml.
FILENAME_PATTERN = r"^[A-Za-z0-9_.-]{1,64}\.(urdf|xml)$"


class ModelUpload(BaseModel):
    """A URDF or MJCF file and the leg to measure in it (the arguments of ``decart fast --urdf``)."""

    model_config = ConfigDict(extra="forbid")
    filename: str = Field(pattern=FILENAME_PATTERN, max_length=70,
                          description="a bare file name ending in .urdf or .xml (MJCF), no folders",
                          examples=["cassie_fixed.xml"])
    content: str = Field(max_length=MAX_UPLOAD_CHARS, description="the file's text (URDF or MJCF XML)")
    foot_frame: str = Field(min_length=1, max_length=128, description="frame whose origin is the foot point")
    hip_pitch_joint: str = Field(min_length=1, max_length=128, description="the joint the leg swings about")
    leg_joints: list[str] = Field(min_length=2, max_length=32, description="joints left free (the leg)")
    knee_joint: str | None = Field(None, max_length=128, description="joint that changes the leg length")


@dataclass(frozen=True)
class FastFileJob:
    """A picklable FAST job on an uploaded model file (see the module docstring)."""

    filename: str
    content: str
    foot_frame: str
    hip_pitch_joint: str
    leg_joints: tuple[str, ...]
    knee_joint: str | None
    params: FastParams
    #: the worker that parsed an untrusted file is replaced after the job (see :mod:`app.jobs`)
    retire_worker: ClassVar[bool] = True

    @property
    def digest(self) -> str:
        """``file:<sha256 of the text, 16 hex>`` (stands where a design job has its design digest)."""
        return "file:" + hashlib.sha256(self.content.encode("utf-8")).hexdigest()[:16]

    def leg(self, folder: Path):
        """The LegSpec of the file written into ``folder`` (raises InvalidInput for a file FAST cannot take)."""
        from decart_kin.fast import leg_from_urdf

        name = Path(self.filename).name
        if name != self.filename or name in ("", ".", ".."):
            raise InvalidInput(f"filename {self.filename[:70]!r}: a bare file name is needed")
        prescan(self.content.encode("utf-8"), name, uploaded=True)
        path = folder / name
        path.write_text(self.content, encoding="utf-8")
        return leg_from_urdf(path, self.foot_frame, self.hip_pitch_joint, self.leg_joints, self.knee_joint,
                             springs=self.params.springs)

    def check(self) -> None:
        """Load the leg and bound the work now (InvalidInput -> 422), in a capped process of its own."""
        name = Path(self.filename).name
        prescan(self.content.encode("utf-8"), name, uploaded=True)  # the bounds, before a process starts
        run_isolated(_check_in_child, self, source=f"model file {name!r}")

    def check_here(self) -> None:
        """Load the leg and bound the work in this process (what :meth:`check`'s child process runs)."""
        from decart_kin.fast._params import check_work

        with temp_dir("upload") as tmp:
            leg = self.leg(Path(tmp))
            check_work(self.params, nv=leg.model.nv)

    def __call__(self, progress: Callable[[float, str], None], cancel: threading.Event):
        """Run FAST on the file (in the worker process); returns a :class:`app.jobs.FastJobResult`."""
        from decart_kin.fast import fast_for_leg

        from .jobs import FastJobResult

        with temp_dir("upload") as tmp:
            leg = self.leg(Path(tmp))
            res = fast_for_leg(leg, self.params, progress=progress, cancel=cancel)
        return FastJobResult(result=res, design_digest=self.digest, serial=False)


def _check_in_child(job: FastFileJob) -> None:
    job.check_here()


def _guess_in_child(name: str, text: str):
    from decart_kin.fast.leg_guess import guess_leg

    with temp_dir("upload") as tmp:
        path = Path(tmp) / name
        path.write_text(text, encoding="utf-8")
        return guess_leg(path)


def guess_uploaded_leg(name: str, text: str):
    """The :class:`~decart_kin.fast.leg_guess.LegGuess` of an uploaded file, read in a capped process of its own.

    ``name`` is a checked bare file name. Raises InvalidModelFile (pre-scan, reader, or a bound of
    :func:`app.model_parse.run_isolated`).
    """
    prescan(text.encode("utf-8"), name, uploaded=True)
    return run_isolated(_guess_in_child, name, text, source=f"model file {name!r}")


def fast_file_job(upload: ModelUpload, params: FastParams) -> FastFileJob:
    """The job of an upload, checked (the model loads, the work is bounded); InvalidInput otherwise."""
    job = FastFileJob(filename=upload.filename, content=upload.content, foot_frame=upload.foot_frame,
                      hip_pitch_joint=upload.hip_pitch_joint, leg_joints=tuple(upload.leg_joints),
                      knee_joint=upload.knee_joint, params=params)
    job.check()
    return job
