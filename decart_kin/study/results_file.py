"""Read a study's ``results.parquet`` handed in from outside (an upload): bounded, checked, never trusted.

:func:`read_results` checks the file before it reads any data: its size, then the Parquet footer
(row count, column count, the uncompressed size of the data), then the columns a picture and a
point's design need and their types, then the values. Every refusal is an
:class:`~decart_kin.errors.InvalidInput` naming what is wrong (the column, the value, the bound).
The rows carry every design key of their point (see :mod:`decart_kin.study.evaluate`), so
:func:`row_changes` rebuilds a point's design from its row alone.
"""

from __future__ import annotations

import io
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..conventions import MOTORS
from ..design import FIELD_MAP
from ..errors import InvalidInput

#: Largest results file [bytes].
MAX_BYTES = 16 * 2**20
#: Most rows (points) of a results file.
MAX_ROWS = 10_000
#: Most columns (a study's table has under 100).
MAX_COLUMNS = 400
#: Most uncompressed bytes of the data the footer announces (a small file cannot unpack into gigabytes).
MAX_UNCOMPRESSED_BYTES = 128 * 2**20
#: Largest ``decart_study`` metadata entry [bytes].
MAX_METADATA_BYTES = 64 * 2**10
#: Most varied keys a picture shows.
MAX_KEYS = 2

_INT, _BOOL, _STR, _FLOAT = "integer", "boolean", "string", "floating-point number"
#: Columns every results file must have, and their kind.
REQUIRED: dict[str, str] = {"index": _INT, "valid": _BOOL, "reason": _STR, "fast_decart_s": _FLOAT,
                            "fast_serial_s": _FLOAT, "ratio": _FLOAT, "leg_mass_kg": _FLOAT}

#: Optional columns read when present: what limited each leg (:data:`decart_kin.fast.LimitKind`, a joint).
LIMIT_COLUMNS: dict[str, str] = {f"limiting_{leg}_{part}": _STR for leg in ("decart", "serial")
                                 for part in ("kind", "joint")}
_LIMIT_KINDS = ("torque", "velocity", "motor_torque", "motor_velocity", "none")
_JOINT_NAME = re.compile(r"[A-Za-z0-9_]{1,64}")


@dataclass(frozen=True)
class StudyResults:
    """The checked rows of a results file.

    Attributes:
        rows: one dict per point (every column of the file), in index order.
        keys: the varied keys (outermost first): one or two design keys or motors.
        name: the file's name as given.
    """

    rows: tuple[dict[str, Any], ...]
    keys: tuple[str, ...]
    name: str


def _kind(t: Any) -> str | None:
    import pyarrow as pa

    if pa.types.is_integer(t):
        return _INT
    if pa.types.is_boolean(t):
        return _BOOL
    if pa.types.is_string(t) or pa.types.is_large_string(t):
        return _STR
    if pa.types.is_floating(t):
        return _FLOAT
    if pa.types.is_null(t):
        return "null"
    return None


def _fits(kind: str | None, want: str) -> bool:
    # A column of nulls only (no value at all) fits any kind; integers are numbers too.
    return kind == want or kind == "null" or (want == _FLOAT and kind == _INT)


def _declared_keys(meta: Mapping[bytes, bytes] | None) -> list[str] | None:
    raw = (meta or {}).get(b"decart_study")
    if raw is None:
        return None
    if len(raw) > MAX_METADATA_BYTES:
        raise InvalidInput(f"the decart_study metadata is {len(raw)} bytes; at most {MAX_METADATA_BYTES}")
    try:
        info = json.loads(raw)
    except (ValueError, UnicodeDecodeError):
        raise InvalidInput("the decart_study metadata is not JSON") from None
    cols = info.get("columns") if isinstance(info, dict) else None
    if not isinstance(cols, list) or not all(isinstance(c, str) for c in cols):
        raise InvalidInput("the decart_study metadata has no list of column names under 'columns'")
    return cols


def _varied(rows: Sequence[Mapping[str, Any]], names: Sequence[str]) -> list[str]:
    """Varied design keys and motors (a motor's own keys are not counted when it varies), outermost first.

    ``rows`` in index order: the outermost key changes least often from one row to the next.
    """
    motors = [m for m in MOTORS if m in names and len({r.get(m) for r in rows}) > 1]
    keys = [k for k in names if k in FIELD_MAP and k.split(".", 1)[0] not in motors
            and len({r.get(k) for r in rows}) > 1]
    changes = {k: sum(1 for a, b in zip(rows, rows[1:], strict=False) if a.get(k) != b.get(k)) for k in motors + keys}
    return sorted(motors + keys, key=lambda k: changes[k])


def _check_value(col: str, kind: str, v: Any, row: int) -> None:
    if v is None:
        return
    if kind == _FLOAT and not (isinstance(v, (int, float)) and math.isfinite(v)):
        raise InvalidInput(f"column {col!r}, row {row}: {v!r} is not a finite number")


def read_results(data: bytes, name: str = "results.parquet") -> StudyResults:
    """The checked rows of a results file's bytes; InvalidInput naming what is wrong otherwise.

    Checks, in order: size <= :data:`MAX_BYTES`; a Parquet file; at most :data:`MAX_ROWS` rows,
    :data:`MAX_COLUMNS` columns and :data:`MAX_UNCOMPRESSED_BYTES` of data; the :data:`REQUIRED`
    columns and every design-key column (numbers) and motor column (catalogue names) of the right
    type; finite numbers; unique non-negative indices; FAST values and ratio of valid rows present and
    positive; one or two varied keys (from the file's ``decart_study`` metadata, else the columns that vary).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    if not isinstance(data, (bytes, bytearray)):
        raise InvalidInput("a results file must be bytes")
    if len(data) > MAX_BYTES:
        raise InvalidInput(f"{name}: {len(data)} bytes; a results file may have at most {MAX_BYTES} bytes")
    if len(data) < 12 or data[:4] != b"PAR1" or data[-4:] != b"PAR1":
        raise InvalidInput(f"{name}: not a Parquet file (a results.parquet written by `decart study`)")
    try:
        pf = pq.ParquetFile(io.BytesIO(bytes(data)))
        md = pf.metadata
        n_rows, n_cols = md.num_rows, md.num_columns
        unpacked = sum(md.row_group(i).total_byte_size for i in range(md.num_row_groups))
        arrow_schema = pf.schema_arrow
    except (pa.ArrowException, OSError, ValueError, IndexError, TypeError, MemoryError) as exc:
        raise InvalidInput(f"{name}: not a readable Parquet file ({type(exc).__name__}: {str(exc)[:200]})") from None
    if n_rows > MAX_ROWS:
        raise InvalidInput(f"{name}: {n_rows} rows; at most {MAX_ROWS} points")
    if n_rows == 0:
        raise InvalidInput(f"{name}: no rows")
    if n_cols > MAX_COLUMNS:
        raise InvalidInput(f"{name}: {n_cols} columns; at most {MAX_COLUMNS}")
    if unpacked > MAX_UNCOMPRESSED_BYTES:
        raise InvalidInput(f"{name}: {unpacked} bytes of data once unpacked; at most {MAX_UNCOMPRESSED_BYTES}")
    kinds = {f.name: _kind(f.type) for f in arrow_schema}
    missing = [c for c in REQUIRED if c not in kinds]
    if missing:
        raise InvalidInput(f"{name}: missing column(s) {', '.join(missing)}; a results file of `decart study` "
                           f"has {', '.join(REQUIRED)}")
    wanted = {**REQUIRED, **{k: _FLOAT for k in kinds if k in FIELD_MAP}, **{m: _STR for m in MOTORS if m in kinds},
              **{c: k for c, k in LIMIT_COLUMNS.items() if c in kinds}}
    for col, want in wanted.items():
        if not _fits(kinds[col], want):
            got = kinds[col] or str(arrow_schema.field(col).type)
            raise InvalidInput(f"{name}: column {col!r} holds {got} values; it must hold {want}s")
    declared = _declared_keys(arrow_schema.metadata)
    try:
        table = pf.read(columns=list(wanted))
        rows = table.to_pylist()
    except (pa.ArrowException, OSError, ValueError, IndexError, TypeError, MemoryError) as exc:
        raise InvalidInput(f"{name}: its data cannot be read ({type(exc).__name__}: {str(exc)[:200]})") from None
    seen: set[int] = set()
    for n, r in enumerate(rows):
        for col, kind in wanted.items():
            _check_value(col, kind, r[col], n)
        i = r["index"]
        if i is None or i < 0 or i in seen:
            raise InvalidInput(f"column 'index', row {n}: {i!r}; indices must be unique non-negative integers")
        seen.add(i)
        if r["valid"] is None:
            raise InvalidInput(f"column 'valid', row {n}: empty; each row is valid (true) or not (false)")
        for col in LIMIT_COLUMNS:
            v = r.get(col)
            ok = v is None or (v in _LIMIT_KINDS if col.endswith("_kind") else _JOINT_NAME.fullmatch(v) is not None)
            if not ok:
                want = ", ".join(_LIMIT_KINDS) if col.endswith("_kind") else "a joint name (letters, digits, _)"
                raise InvalidInput(f"column {col!r}, row {n}: {str(v)[:80]!r}; it must be {want}")
        if r["valid"]:
            for col in ("fast_decart_s", "fast_serial_s", "ratio"):
                if r[col] is None or r[col] <= 0:
                    raise InvalidInput(f"column {col!r}, row {n}: {r[col]!r}; a valid row needs a positive value")
    rows.sort(key=lambda r: r["index"])
    if declared is not None:
        unknown = [k for k in declared if k not in FIELD_MAP and k not in MOTORS]
        if unknown:
            raise InvalidInput(f"{name}: varied key(s) {', '.join(unknown)} are not design keys or motors")
        absent = [k for k in declared if k not in wanted]
        if absent:
            raise InvalidInput(f"{name}: the varied key column(s) {', '.join(absent)} are missing")
        keys = [k for k in declared if len({r[k] for r in rows}) > 1] or declared[-1:]
    else:
        keys = _varied(rows, list(wanted))
    if not keys:
        raise InvalidInput(f"{name}: no design key varies across its {len(rows)} rows; nothing to draw")
    if len(keys) > MAX_KEYS:
        raise InvalidInput(f"{name}: {len(keys)} varied keys ({', '.join(keys)}); the Study tab shows one or two")
    from ..actuators import load_catalogue

    cat = load_catalogue()
    for k in keys:
        if k in MOTORS:
            bad = sorted({str(r[k]) for r in rows if r[k] is not None and r[k] not in cat})
            if bad:
                raise InvalidInput(f"column {k!r}: {', '.join(bad)[:200]} not in the actuator catalogue")
    return StudyResults(rows=tuple(rows), keys=tuple(keys), name=name)


def row_changes(row: Mapping[str, Any]) -> dict[str, float | str]:
    """A row's point as changes to a design: every design key it holds and the actuator of each motor it names."""
    out: dict[str, float | str] = {k: float(v) for k, v in row.items() if k in FIELD_MAP and v is not None}
    out.update({m: str(row[m]) for m in MOTORS if row.get(m)})
    return out
