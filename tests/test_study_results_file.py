"""Results files from outside: a good one reads back; each kind of bad one is refused naming what is wrong."""

from __future__ import annotations

import io
import json

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from study_files import KEYS, grid_rows, parquet_bytes

from decart_kin.design import default_design
from decart_kin.errors import InvalidInput
from decart_kin.study.evaluate import apply_changes
from decart_kin.study.results_file import MAX_BYTES, MAX_ROWS, read_results, row_changes


def test_a_good_file_reads_back_with_its_keys_and_rows():
    rows = grid_rows()
    res = read_results(parquet_bytes(rows), "r.parquet")
    assert res.keys == KEYS and len(res.rows) == 9
    assert [r["index"] for r in res.rows] == list(range(9))
    assert res.rows[5]["leg_pitch_motor.effort"] == 240.0 and res.rows[5]["ratio"] == pytest.approx(rows[5]["ratio"])
    # A row alone rebuilds its point's design, whatever design it is applied to.
    d = apply_changes(default_design().with_values({"shin_mass": 1.0}), row_changes(res.rows[5]))
    assert d.motors["leg_pitch_motor"].effort == 240.0 and d.motors["leg_length_motor"].velocity == 20.0
    assert d.get("shin_mass") == default_design().get("shin_mass")


def test_without_metadata_the_varied_columns_are_the_keys():
    rows = grid_rows()
    sch = pa.Table.from_pylist(rows).schema  # no decart_study metadata
    res = read_results(parquet_bytes(rows, sch=sch))
    assert res.keys == KEYS


def test_one_key_is_a_line_study():
    res = read_results(parquet_bytes(grid_rows(vel=(20.0,)), columns=KEYS[1:]))
    assert res.keys == (KEYS[1],)


def _refused(data: bytes, *words: str) -> str:
    with pytest.raises(InvalidInput) as e:
        read_results(data, "bad.parquet")
    msg = str(e.value)
    for w in words:
        assert w in msg, msg
    return msg


def _edit(fn) -> bytes:
    rows = grid_rows()
    fn(rows)
    return parquet_bytes(rows)


def test_size_and_format_are_checked_first():
    _refused(b"x" * (MAX_BYTES + 1), str(MAX_BYTES), "bytes")
    _refused(b"name,ratio\n1,2\n", "not a Parquet file")
    good = parquet_bytes(grid_rows())
    _refused(good[:-200] + good[-4:], "not a readable Parquet file")  # a damaged footer
    _refused(good[:4] + bytes(len(good) - 8) + good[-4:], "Parquet")  # zeros inside


def test_too_many_rows_are_refused_before_reading_them():
    n = MAX_ROWS + 1
    t = pa.table({"index": pa.array(range(n), pa.int64()), "valid": [True] * n})
    buf = io.BytesIO()
    pq.write_table(t, buf)
    _refused(buf.getvalue(), f"{n} rows", f"at most {MAX_ROWS}")


def test_missing_and_mistyped_columns_are_named():
    rows = grid_rows()
    for r in rows:
        del r["ratio"]
    _refused(parquet_bytes(rows, sch=pa.Table.from_pylist(rows).schema), "missing column(s) ratio")
    rows = grid_rows()
    for r in rows:
        r["ratio"] = str(r["ratio"])
    _refused(parquet_bytes(rows, sch=pa.Table.from_pylist(rows).schema), "'ratio'", "string", "floating-point")
    rows = grid_rows()
    for r in rows:
        r["shin_mass"] = "heavy"
    _refused(parquet_bytes(rows, sch=pa.Table.from_pylist(rows).schema), "'shin_mass'", "string")


def test_bad_values_are_named_with_their_row():
    _refused(_edit(lambda rows: rows[3].update(fast_serial_s=float("nan"))), "'fast_serial_s'", "row 3", "finite")
    _refused(_edit(lambda rows: rows[4].update(index=1)), "'index'", "row 4", "unique")
    _refused(_edit(lambda rows: rows[2].update(index=-3)), "'index'", "row 2")
    _refused(_edit(lambda rows: rows[1].update(fast_decart_s=None)), "'fast_decart_s'", "row 1", "positive")
    _refused(_edit(lambda rows: rows[0].update(ratio=-1.0)), "'ratio'", "row 0", "positive")


def test_an_invalid_row_may_lack_its_fast():
    res = read_results(_edit(lambda rows: rows[0].update(valid=False, reason="design: x", fast_decart_s=None,
                                                          fast_serial_s=None, ratio=None)))
    assert not res.rows[0]["valid"] and res.rows[0]["reason"] == "design: x"


def test_three_varied_keys_or_none_are_refused():
    def three(rows):
        for k, r in enumerate(rows):
            r["shin_mass"] = 0.5 + 0.1 * k
    _refused(parquet_bytes(grid_rows(), columns=(*KEYS, "bogus_key")), "bogus_key", "not design keys")
    rows = grid_rows()
    three(rows)
    _refused(parquet_bytes(rows, columns=(*KEYS, "shin_mass")), "3 varied keys", "one or two")
    rows = grid_rows(vel=(20.0,), eff=(100.0,))
    _refused(parquet_bytes(rows, sch=pa.Table.from_pylist(rows).schema), "no design key varies")


def test_broken_metadata_and_unknown_actuators_are_refused():
    rows = grid_rows()
    sch = pa.Table.from_pylist(rows).schema.with_metadata({"decart_study": "{not json"})
    _refused(parquet_bytes(rows, sch=sch), "not JSON")
    rows = grid_rows(vel=(20.0,))
    for k, r in enumerate(rows):
        r["leg_pitch_motor"] = ["g1_hip_pitch", "no_such_motor", "g1_hip_pitch"][k % 3]
    sch = pa.Table.from_pylist(rows).schema.with_metadata(
        {"decart_study": json.dumps({"columns": ["leg_pitch_motor"]})})
    _refused(parquet_bytes(rows, sch=sch), "no_such_motor", "catalogue")


def test_damaged_files_are_refused_never_a_crash():
    import random

    good = parquet_bytes(grid_rows())
    rng = random.Random(1)
    refused = 0
    for _ in range(200):  # random byte changes and truncations of a good file
        b = bytearray(good)
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        if rng.random() < 0.2:
            b = b[:rng.randrange(8, len(b))] + b[-4:]
        try:
            res = read_results(bytes(b))
        except InvalidInput:
            refused += 1
            continue
        assert all(r["valid"] in (True, False) for r in res.rows)  # what passes, passed every check
    assert refused > 150


def test_what_limited_each_leg_is_read_and_checked():
    rows = grid_rows()
    for r in rows:
        r.update(limiting_decart_kind="torque", limiting_decart_joint="leg_pitch",
                 limiting_serial_kind="none", limiting_serial_joint=None)
    got = read_results(parquet_bytes(rows))
    assert {(r["limiting_decart_kind"], r["limiting_decart_joint"], r["limiting_serial_kind"]) for r in got.rows} == {
        ("torque", "leg_pitch", "none")}
    rows[4]["limiting_serial_kind"] = "gravity"
    with pytest.raises(InvalidInput, match=r"limiting_serial_kind.*row 4.*'gravity'.*torque, velocity"):
        read_results(parquet_bytes(rows))
    rows[4]["limiting_serial_kind"] = "torque"
    rows[2]["limiting_decart_joint"] = "knee | <b>x</b>"  # would break the table it is shown in
    with pytest.raises(InvalidInput, match=r"limiting_decart_joint.*row 2.*joint name"):
        read_results(parquet_bytes(rows))
