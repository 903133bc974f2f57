"""Study results on disk: one Parquet part file per finished batch, compacted into ``DIR/results.parquet``.

Every file is written to a temporary name and renamed into place (``os.replace`` is atomic on POSIX),
so a study killed at any moment (Ctrl-C, ``kill -9``) leaves only complete files. Reading merges
``results.parquet`` and the part files and keeps one row per point id; compaction rewrites
``results.parquet`` in point order and then removes the parts it contains.
"""

from __future__ import annotations

import json
import os
import uuid
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..conventions import MOTORS
from ..design import FIELDS
from ..errors import InvalidInput

RESULTS = "results.parquet"
PARTS = "parts"
_FLOAT = ("fast_decart_s", "fast_serial_s", "ratio", "leg_mass_kg", "swing_length_m", "walking_velocity_decart_mps",
          "walking_velocity_serial_mps", "elapsed_s", "cpu_s")
_STR = ("point_id", "reason", "status_decart", "status_serial", "limiting_decart_kind", "limiting_decart_joint",
        "limiting_serial_kind", "limiting_serial_joint", "worker")
_INT = ("index", "trials_decart", "trials_serial")


def schema(extra_columns: Sequence[str] = (), metadata: Mapping[str, str] | None = None):
    """The Parquet schema of a results table: fixed columns, every design key (float) and the actuator motors.

    ``extra_columns`` are added as float columns (e.g. an optimisation's ``trial``).
    """
    import pyarrow as pa

    fields = [pa.field("index", pa.int64()), pa.field("point_id", pa.string()), pa.field("valid", pa.bool_()),
              pa.field("reason", pa.string())]
    fields += [pa.field(c, pa.float64()) for c in _FLOAT]
    fields += [pa.field(c, pa.string()) for c in _STR if c not in ("point_id", "reason")]
    fields += [pa.field(c, pa.int64()) for c in _INT if c != "index"]
    fields += [pa.field(m, pa.string()) for m in MOTORS]
    fields += [pa.field(f.key, pa.float64()) for f in FIELDS]
    fields += [pa.field(c, pa.float64()) for c in extra_columns]
    meta = {k.encode(): v.encode() for k, v in (metadata or {}).items()}
    return pa.schema(fields, metadata=meta or None)


def _table(rows: Sequence[Mapping[str, Any]], sch):
    import pyarrow as pa

    cols = {f.name: [r.get(f.name) for r in rows] for f in sch}
    return pa.Table.from_pydict(cols, schema=sch)


def _write_atomic(table, path: Path) -> None:
    import pyarrow.parquet as pq

    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    pq.write_table(table, tmp)
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)


class ResultStore:
    """The results directory of one study (``DIR/results.parquet`` and ``DIR/parts/*.parquet``)."""

    def __init__(self, directory: str | Path, sch):
        """Open (and create) ``directory``; ``sch`` is the study's :func:`schema`."""
        self.dir = Path(directory)
        if self.dir.exists() and not self.dir.is_dir():
            raise InvalidInput(f"-o {str(directory)!r} exists and is not a directory")
        for name in (RESULTS, PARTS):  # never written over, never read as something they are not
            there = self.dir / name
            if there.is_symlink() or (there.exists() and there.is_dir() != (name == PARTS)):
                kind = "a symbolic link" if there.is_symlink() else ("a file" if name == PARTS else "not a file")
                raise InvalidInput(f"-o {str(directory)!r}: {name} is {kind}; remove it or use another -o directory")
        try:
            (self.dir / PARTS).mkdir(parents=True, exist_ok=True)
            probe = self.dir / PARTS / f".write-test-{uuid.uuid4().hex}"
            probe.touch()
            probe.unlink()
        except OSError as exc:
            raise InvalidInput(f"-o {str(directory)!r}: cannot write there ({exc.strerror or exc}); "
                               "give a directory you may write") from None
        self.schema = sch

    @property
    def results_path(self) -> Path:
        """``DIR/results.parquet``."""
        return self.dir / RESULTS

    def write_part(self, rows: Sequence[Mapping[str, Any]]) -> Path:
        """Store finished rows as a new part file (atomic)."""
        path = self.dir / PARTS / f"part-{uuid.uuid4().hex}.parquet"
        _write_atomic(_table(rows, self.schema), path)
        return path

    def _files(self) -> list[Path]:
        files = sorted((self.dir / PARTS).glob("part-*.parquet"))
        return ([self.results_path] if self.results_path.is_file() else []) + files

    def read_rows(self, foreign_ok: bool = False) -> dict[str, dict[str, Any]]:
        """Every stored row, one per point id (later files win), as plain dicts.

        Each file is checked first (:func:`~decart_kin.study.stored_rows.check_stored_file`): a damaged,
        foreign or out-of-range file is refused with InvalidInput naming it (with ``foreign_ok`` the
        rows of another study's readable files are dropped instead).
        """
        from .stored_rows import check_stored_file

        out: dict[str, dict[str, Any]] = {}
        for f in self._files():
            for r in check_stored_file(f, self.schema, foreign_ok=foreign_ok):
                out[r["point_id"]] = r
        return out

    def compact(self, point_ids: Iterable[str], rows: Mapping[str, Mapping[str, Any]]) -> int:
        """Rewrite ``results.parquet`` with the rows of ``point_ids`` that exist (in that order); drop parts."""
        parts = sorted((self.dir / PARTS).glob("part-*.parquet"))
        ordered = [rows[p] for p in point_ids if p in rows]
        _write_atomic(_table(ordered, self.schema), self.results_path)
        for p in parts:
            p.unlink(missing_ok=True)
        return len(ordered)

    def metadata(self) -> dict[str, Any] | None:
        """The study description stored in ``results.parquet`` (None when there is none)."""
        import pyarrow.parquet as pq

        if not self.results_path.is_file():
            return None
        meta = pq.read_schema(self.results_path).metadata or {}
        raw = meta.get(b"decart_study")
        return json.loads(raw) if raw else None
