"""Rows read back on resume (``results.parquet`` and part files): every file is checked before a row is reused.

A study or optimisation that is re-run reuses the rows of its results directory, so what is on disk is
input like any other: :func:`check_stored_file` refuses a file that is not this tool's (no or foreign
``decart_study``/``decart_optimize`` metadata, unless the caller drops foreign rows anyway), a column of the
wrong type, too many rows, NaN or out-of-range numbers, empty or repeated point ids and repeated
indices, each with an :class:`~decart_kin.errors.InvalidInput` naming the file, the column and the row.
Nothing is ever written over a file that failed these checks (the caller stops first).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..design import FIELD_MAP
from ..errors import InvalidInput
from ._space import MAX_POINTS

#: Metadata keys that say which tool wrote a results file (and with which arguments).
META_KEYS = (b"decart_study", b"decart_optimize")
#: Entries of the metadata that may change between two runs of the same study (a grid that grew).
_MUTABLE = ("points",)
#: Largest stored results file [bytes] (its footer is read whole).
MAX_FILE_BYTES = 2**30
#: Most bytes of the data a stored file may unpack into.
MAX_UNCOMPRESSED_BYTES = 2**30
MAX_METADATA_BYTES = 1 << 20
_REQUIRED = ("index", "point_id", "valid")


class ForeignFile(InvalidInput):
    """A readable results file of another study (other base design, FAST parameters or tool)."""


def _identity(meta: Mapping[bytes, bytes] | None) -> tuple[bytes, dict[str, Any]] | None:
    for key in META_KEYS:
        raw = (meta or {}).get(key)
        if raw is None:
            continue
        if len(raw) > MAX_METADATA_BYTES:
            return key, {"<too large>": len(raw)}
        try:
            info = json.loads(raw)
        except (ValueError, UnicodeDecodeError):
            return key, {"<not JSON>": True}
        if not isinstance(info, dict):
            return key, {"<not a JSON object>": True}
        return key, {k: v for k, v in info.items() if k not in _MUTABLE}
    return None


def _bad(path: Path, what: str) -> InvalidInput:
    return InvalidInput(f"{path}: {what}; the file was not changed: remove it or use another -o directory")


def _check_value(path: Path, col: str, kind: str, v: Any, n: int) -> None:
    if v is None:
        return
    if kind == "float":
        if not math.isfinite(v):
            raise _bad(path, f"column {col!r}, row {n}: {v!r} is not a finite number")
        spec = FIELD_MAP.get(col)
        if spec is not None and not spec.lower <= v <= spec.upper:
            raise _bad(path, f"column {col!r}, row {n}: {v!r} is outside the key's valid range "
                             f"[{spec.lower:g}, {spec.upper:g}] {spec.unit}")
        if spec is None and v < 0:
            raise _bad(path, f"column {col!r}, row {n}: {v!r} is negative (times, masses, ratios and speeds "
                             "are not)")
    elif kind == "int" and v < 0:
        raise _bad(path, f"column {col!r}, row {n}: {v!r} is negative")


def _kind(t: Any) -> str:
    import pyarrow as pa

    if pa.types.is_floating(t):
        return "float"
    if pa.types.is_integer(t):
        return "int"
    return "other"


def check_stored_file(path: Path, expected: Any, foreign_ok: bool = False) -> list[dict[str, Any]]:
    """The rows of one stored file, checked against ``expected`` (the study's Parquet schema with its metadata).

    Raises :class:`ForeignFile` for a readable file of another study (when ``foreign_ok`` is False;
    otherwise its rows are dropped: an empty list), :class:`InvalidInput` for anything unreadable or wrong.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        size = path.stat().st_size
    except OSError as exc:
        raise _bad(path, f"cannot read ({exc.strerror or exc})") from None
    if size > MAX_FILE_BYTES:
        raise _bad(path, f"{size} bytes; a stored results file has at most {MAX_FILE_BYTES}")
    try:
        pf = pq.ParquetFile(path)
        md = pf.metadata
        unpacked = sum(md.row_group(i).total_byte_size for i in range(md.num_row_groups))
        file_schema = pf.schema_arrow
    except (pa.ArrowException, OSError, ValueError, IndexError, TypeError, MemoryError) as exc:
        raise _bad(path, f"not a readable Parquet file ({type(exc).__name__}: {str(exc)[:160]})") from None
    if md.num_rows > MAX_POINTS:
        raise _bad(path, f"{md.num_rows} rows; a study has at most {MAX_POINTS} points")
    if unpacked > MAX_UNCOMPRESSED_BYTES:
        raise _bad(path, f"{unpacked} bytes of data once unpacked; at most {MAX_UNCOMPRESSED_BYTES}")
    ours, theirs = _identity(expected.metadata), _identity(file_schema.metadata)
    if theirs is None:
        raise _bad(path, "has no decart_study/decart_optimize metadata: it was not written by `decart study` "
                         "or `decart optimize`")
    if ours is not None and theirs != ours:
        if foreign_ok:
            return []
        what = "another optimisation" if theirs[0] == b"decart_optimize" else "another study"
        raise ForeignFile(f"{path}: holds the rows of {what} (other base design, FAST parameters, varied keys or "
                          "search space); use another -o directory" +
                          (" or --overwrite" if ours[0] == b"decart_study" else ""))
    names = set(file_schema.names)
    missing = [c for c in _REQUIRED if c not in names]
    if missing:
        raise _bad(path, f"missing column(s) {', '.join(missing)}")
    kinds: dict[str, str] = {}
    for field in expected:
        if field.name not in names:
            continue
        got = file_schema.field(field.name).type
        if got != field.type and not pa.types.is_null(got):
            raise _bad(path, f"column {field.name!r} holds {got} values; it must hold {field.type}")
        kinds[field.name] = _kind(field.type)
    try:
        rows = pf.read(columns=[c for c in expected.names if c in names]).to_pylist()
    except (pa.ArrowException, OSError, ValueError, IndexError, TypeError, MemoryError) as exc:
        raise _bad(path, f"its data cannot be read ({type(exc).__name__}: {str(exc)[:160]})") from None
    ids: set[str] = set()
    indices: set[int] = set()
    for n, r in enumerate(rows):
        pid, i = r.get("point_id"), r.get("index")
        if not isinstance(pid, str) or not pid or pid in ids:
            raise _bad(path, f"column 'point_id', row {n}: {str(pid)[:40]!r} is empty or repeated")
        if i is None or i in indices:
            raise _bad(path, f"column 'index', row {n}: {i!r} is empty or repeated")
        if r.get("valid") is None:
            raise _bad(path, f"column 'valid', row {n}: empty; each row is valid (true) or not (false)")
        ids.add(pid)
        indices.add(i)
        for col, kind in kinds.items():
            _check_value(path, col, kind, r.get(col), n)
    return rows
