"""Item 15 of issue 21: a resumed study or optimisation checks what it reads back, and never writes over it.

One real two-point study is computed once; each test copies its directory, damages one thing
(NaN, a repeated index, a negative ratio, foreign or missing metadata, a column of the wrong type, a
directory or garbage in place of a file, a garbage ``optuna.db``) and re-runs the same command: exit
status 2, one line naming the file, and the damaged file byte-for-byte unchanged. ``-o /proc`` and
``--seed -1`` are refused the same way.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from decart_kin.cli import main

COARSE = ["--param", "dt_s=0.002", "--param", "resolution_s=0.004"]
STUDY = ["study", "--vary", "leg_pitch_motor.effort=88:120:2", *COARSE, "--jobs", "1"]


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    rc = main(argv)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


@pytest.fixture(scope="module")
def computed(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("study") / "out"
    assert main([*STUDY, "-o", str(out)]) == 0
    assert pq.read_table(out / "results.parquet").num_rows == 2
    return out


@pytest.fixture()
def study_dir(computed: Path, tmp_path: Path) -> Path:
    d = tmp_path / "out"
    shutil.copytree(computed, d)
    return d


def _rewrite(path: Path, change) -> None:
    """Rewrite ``path`` with ``change(table) -> table`` applied, keeping the schema's metadata unless changed."""
    t = pq.read_table(path)
    pq.write_table(change(t), path)


def _set(t: pa.Table, col: str, values: list, type_=None) -> pa.Table:
    i = t.schema.get_field_index(col)
    field = t.schema.field(i)
    arr = pa.array(values, type=type_ or field.type)
    return t.set_column(i, pa.field(col, arr.type), arr).replace_schema_metadata(t.schema.metadata)


def _refused(argv: list[str], capsys, damaged: Path, words: str) -> str:
    before = damaged.read_bytes() if damaged.is_file() else None
    rc, _, err = _run(argv, capsys)
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith(("study:", "optimize:"))]
    assert rc == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert words in lines[0], lines[0]
    if before is not None:
        assert damaged.read_bytes() == before  # never written over
    return lines[0]


def test_an_untouched_directory_is_reused(study_dir: Path, capsys):
    rc, out, err = _run([*STUDY, "-o", str(study_dir), "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert (s["computed"], s["reused"]) == (0, 2)


def _meta(t: pa.Table, change) -> pa.Table:
    meta = dict(t.schema.metadata)
    info = json.loads(meta[b"decart_study"])
    change(info)
    meta[b"decart_study"] = json.dumps(info).encode()
    return t.replace_schema_metadata(meta)


DAMAGES = {
    "nan": (lambda t: _set(t, "fast_decart_s", [float("nan"), t["fast_decart_s"][1].as_py()]), "'fast_decart_s'"),
    "repeated-index": (lambda t: _set(t, "index", [0, 0]), "'index', row 1"),
    "negative-ratio": (lambda t: _set(t, "ratio", [-1e308, t["ratio"][1].as_py()]), "'ratio', row 0"),
    "swapped-index": (lambda t: _set(t, "index", [1, 0]), "stored row of point 0"),
    "repeated-point": (lambda t: _set(t, "point_id", [t["point_id"][0].as_py()] * 2), "'point_id', row 1"),
    "out-of-range-key": (lambda t: _set(t, "thigh_length", [5.0, t["thigh_length"][1].as_py()]), "valid range"),
    "foreign-metadata": (lambda t: _meta(t, lambda m: m.update(base_digest="0" * 16)), "another study"),
    "no-metadata": (lambda t: t.replace_schema_metadata({}), "no decart_study/decart_optimize metadata"),
    "string-index": (lambda t: _set(t, "index", ["0", "1"], pa.string()), "column 'index' holds string"),
    "string-fast": (lambda t: _set(t, "fast_decart_s", ["1", "2"], pa.string()), "column 'fast_decart_s' holds"),
}


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_a_damaged_results_file_is_refused_and_kept(damage: str, study_dir: Path, capsys):
    change, words = DAMAGES[damage]
    results = study_dir / "results.parquet"
    _rewrite(results, change)
    line = _refused([*STUDY, "-o", str(study_dir)], capsys, results, words)
    assert "results.parquet" in line


def test_a_damaged_part_file_is_refused(study_dir: Path, capsys):
    part = study_dir / "parts" / "part-0.parquet"
    shutil.copy(study_dir / "results.parquet", part)
    _rewrite(part, DAMAGES["nan"][0])
    _refused([*STUDY, "-o", str(study_dir)], capsys, part, "part-0.parquet")


def test_foreign_rows_are_dropped_only_with_overwrite(study_dir: Path):
    from decart_kin.study.store import ResultStore, schema

    results = study_dir / "results.parquet"
    _rewrite(results, DAMAGES["foreign-metadata"][0])
    meta = pq.read_schema(results).metadata
    ours = {b"decart_study": json.dumps({**json.loads(meta[b"decart_study"]), "base_digest": "1" * 16}).encode()}
    store = ResultStore(study_dir, schema(metadata={k.decode(): v.decode() for k, v in ours.items()}))
    assert store.read_rows(foreign_ok=True) == {}
    from decart_kin.errors import InvalidInput

    with pytest.raises(InvalidInput, match="another study"):
        store.read_rows()


def test_a_directory_or_garbage_in_place_of_results_is_refused(study_dir: Path, capsys):
    results = study_dir / "results.parquet"
    results.unlink()
    results.mkdir()
    _refused([*STUDY, "-o", str(study_dir)], capsys, results, "results.parquet is not a file")
    assert results.is_dir()
    results.rmdir()
    results.write_bytes(b"PAR1" + os.urandom(200) + b"PAR1")
    _refused([*STUDY, "-o", str(study_dir)], capsys, results, "not a readable Parquet file")


@pytest.mark.parametrize("out", ["/proc", "/proc/self"])
def test_an_unwritable_output_directory_is_one_line(out: str, capsys):
    if not Path(out).is_dir():
        pytest.skip(f"{out} is not a directory here")
    _refused([*STUDY, "-o", out], capsys, Path(out), "cannot write there")


def test_a_negative_seed_is_one_line(tmp_path: Path, capsys):
    _refused(["study", "--sample", "thigh_mass=0.2:1", "--n", "2", "--seed", "-1", "-o", str(tmp_path / "s")],
             capsys, tmp_path / "s", "--seed -1: out of range")
    _refused(["optimize", "--space", "thigh_mass=0.2:1", "--trials", "1", "--seed", "-1", "-o", str(tmp_path / "o"),
              "--jobs", "1"], capsys, tmp_path / "o", "--seed -1: out of range")


OPTIMIZE = ["optimize", "--space", "thigh_mass=0.2:1", "--trials", "1", "--jobs", "1", *COARSE]


@pytest.mark.parametrize(("content", "words"), [
    (b"this is not a database" * 10, "not an SQLite database"),
    (b"SQLite format 3\x00" + b"\xff" * 4000, "not a usable Optuna study"),
], ids=["text", "sqlite-header-then-garbage"])
def test_a_garbage_optuna_db_is_refused_and_kept(content: bytes, words: str, tmp_path: Path, capsys):
    d = tmp_path / "opt"
    d.mkdir()
    db = d / "optuna.db"
    db.write_bytes(content)
    _refused([*OPTIMIZE, "-o", str(d)], capsys, db, words)


def test_a_directory_as_optuna_db_is_refused(tmp_path: Path, capsys):
    d = tmp_path / "opt"
    (d / "optuna.db").mkdir(parents=True)
    _refused([*OPTIMIZE, "-o", str(d)], capsys, d / "optuna.db", "optuna.db: not a regular file")


def test_an_optimisation_refuses_the_results_of_a_study(study_dir: Path, capsys):
    # the study's results.parquet is readable, but it is not this optimisation's
    _refused([*OPTIMIZE, "-o", str(study_dir)], capsys, study_dir / "results.parquet", "another study")


def test_an_oversized_results_file_is_refused_unread(study_dir: Path, capsys, monkeypatch):
    from decart_kin.study import stored_rows

    results = study_dir / "results.parquet"
    monkeypatch.setattr(stored_rows, "MAX_FILE_BYTES", results.stat().st_size - 1)
    _refused([*STUDY, "-o", str(study_dir)], capsys, results, "a stored results file has at most")
