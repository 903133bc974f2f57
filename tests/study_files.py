"""Results files built in the tests: a small grid in the layout `decart study` writes (no FAST computed)."""

from __future__ import annotations

import io
import itertools
import json
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from decart_kin.design import FIELDS, default_design
from decart_kin.study.store import schema

KEYS = ("leg_length_motor.velocity", "leg_pitch_motor.effort")


def grid_rows(vel=(10.0, 20.0, 30.0), eff=(60.0, 150.0, 240.0)) -> list[dict[str, Any]]:
    """Rows of a vel x eff grid (the last key fastest), each with every design key of its point."""
    base = default_design()
    rows = []
    for i, (v, e) in enumerate(itertools.product(vel, eff)):
        d = base.with_values({KEYS[0]: v, KEYS[1]: e})
        fd = 0.3 - e / 2000.0
        fs = fd * (1.0 + (30.0 - v) / 40.0)
        row = {"index": i, "point_id": f"p{i}", "valid": True, "reason": "", "fast_decart_s": fd,
               "fast_serial_s": fs, "ratio": fs / fd, "leg_mass_kg": d.leg_mass_kg}
        row.update({f.key: d.get(f.key) for f in FIELDS if d.rods is not None or not f.key.startswith("rods.")})
        rows.append(row)
    return rows


def parquet_bytes(rows: list[dict[str, Any]], columns=KEYS, sch: Any = None) -> bytes:
    """The rows as a results.parquet (the study schema and its metadata unless ``sch`` is given)."""
    if sch is None:
        sch = schema(metadata={"decart_study": json.dumps({"columns": list(columns)})})
        table = pa.Table.from_pydict({f.name: [r.get(f.name) for r in rows] for f in sch}, schema=sch)
    else:
        table = pa.Table.from_pylist(rows, schema=sch)
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()
