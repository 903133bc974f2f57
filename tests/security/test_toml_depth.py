"""Issue 10 item 2: deeply nested TOML is refused by a linear pre-scan, before the recursive parser sees it.

Every hostile text is built here. Before the pre-scan, ``decart export --design`` on 5,000 nested arrays
died with a RecursionError traceback, and the API relied on catching it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from decart_kin.design import MAX_TOML_NESTING, Nesting, default_design, dumps, loads, nesting_depth
from decart_kin.design import _toml as design_toml
from decart_kin.design._toml import parse_toml
from decart_kin.errors import InvalidDesign

from .timing import time_ratio

REPO = Path(__file__).resolve().parents[2]
BASE = dumps(default_design())


def _arrays(n: int) -> str:
    return "x = " + "[" * n + "]" * n + "\n"


def _tables(n: int) -> str:
    return "x = " + "{a = " * n + "1" + "}" * n + "\n"


@pytest.mark.parametrize("make", [_arrays, _tables], ids=["arrays", "inline tables"])
def test_deep_nesting_is_refused_naming_the_depth_and_the_bound(make):
    with pytest.raises(InvalidDesign) as info:
        parse_toml(BASE + "\n[deep]\n" + make(5000))
    text = str(info.value)
    assert "5000 levels deep" in text and f"at most {MAX_TOML_NESTING}" in text, text


def test_the_bound_itself_is_parsed_and_one_more_is_refused():
    assert parse_toml(_arrays(MAX_TOML_NESTING))["x"] is not None
    assert parse_toml(_tables(MAX_TOML_NESTING - 1))["x"]["a"] is not None
    with pytest.raises(InvalidDesign, match=f"{MAX_TOML_NESTING + 1} levels deep"):
        parse_toml(_arrays(MAX_TOML_NESTING + 1))


def test_brackets_in_strings_and_comments_are_not_counted():
    many = "[{" * 500
    text = BASE + (
        "\n[notes]\n"
        f'a = "{many}\\" {many}"\n'
        f"b = '{many}'\n"
        f'c = """\n{many}\\""" "" {many}""""\n'
        f"d = '''{many}\n{many}'''''\n"
        f"# {many}\n"
        f'"{many}" = 1\n'
        f"e = [ # {many}\n  1, 2 ]\n"
    )
    data = tomllib.loads(text)
    assert data["notes"]["a"].count("[{") == 1000 and data["notes"]["d"].endswith("''")
    assert nesting_depth(text).depth == 1  # the header [notes] and e's array, never the strings
    assert loads(text).extra["notes"]["e"] == [1, 2]  # a valid design with such strings loads


def _depth(v: Any) -> int:
    if isinstance(v, list):
        return 1 + max((_depth(x) for x in v), default=0)
    if isinstance(v, dict):
        return 1 + max((_depth(x) for x in v.values()), default=0)
    return 0


_CHARS = st.sampled_from(list("ab[]{}#'\"\\ =,\n"))
_TEXT = st.lists(_CHARS, max_size=12).map("".join)


def _string(s: str, how: int) -> str:
    """``s`` written as one of TOML's four string kinds (a basic one when another cannot hold it)."""
    if how == 1 and "'" not in s and "\n" not in s:
        return f"'{s}'"
    if how == 2 and "'''" not in s and not s.startswith("\n"):
        return f"'''{s}'''"  # a quote or two of s's own at its end make 4 or 5 closing quotes: valid TOML
    if how == 3 and not s.startswith("\n"):
        return '"""' + s.replace("\\", "\\\\").replace('"', '\\"') + '"""'
    return json.dumps(s)  # a JSON string is a TOML basic string for these characters


def _render(v: Any, hows: list[int]) -> str:
    if isinstance(v, str):
        return _string(v, hows.pop() if hows else 0)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, list):
        return "[" + "".join(_render(x, hows) + ", " for x in v) + "# a comment [ { \n]"
    return "{" + ", ".join(f"k{i} = {_render(x, hows)}" for i, x in enumerate(v.values())) + "}"


_VALUES = st.recursive(
    st.one_of(_TEXT, st.integers(-5, 5)),
    lambda kids: st.one_of(st.lists(kids, max_size=3),
                           st.lists(kids, max_size=3).map(lambda xs: {f"k{i}": x for i, x in enumerate(xs)})),
    max_leaves=12,
)


@settings(max_examples=150, deadline=None)
@given(_VALUES, st.lists(st.integers(0, 3), max_size=20))
def test_the_count_equals_the_nesting_tomllib_reads(value, hows):
    text = f"x = {_render(value, list(hows))}\n# [[[[ \n[t]\ny = 'a[b'\n"
    parsed = tomllib.loads(text)["x"]
    assert parsed == value
    assert nesting_depth(text).depth == max(_depth(value), 1)  # the header [t] counts 1 where nothing is open


def test_a_recursion_error_the_scan_would_miss_is_still_a_refusal(monkeypatch):
    monkeypatch.setattr(design_toml, "nesting_depth", lambda text, bound: Nesting(0, None))
    with pytest.raises(InvalidDesign, match="nested too deeply"):
        parse_toml(_arrays(20_000))



def _hostile(n: int) -> str:
    """Deep nesting plus strings full of escapes and brackets: every character is one the scan must look at."""
    return ("s = \"" + "\\\"[" * n + "\"\n" + "c = '''" + "'[{" * n + "'''\n" + "# " + "[" * n + "\n"
            + _arrays(n))


def test_the_scan_is_linear_in_the_text():
    n = 10_000
    small, large = _hostile(n), _hostile(4 * n)
    assert nesting_depth(large).depth == 4 * n
    ratio = time_ratio(lambda: nesting_depth(large), lambda: nesting_depth(small), 3)
    assert ratio < 8, f"4x the text took {ratio:.1f}x the time (linear: ~4x; quadratic: 16x)"
    # the whole refusal path too (no parser ever runs on the deep text)
    refuse = lambda t: pytest.raises(InvalidDesign, parse_toml, t)  # noqa: E731
    ratio = time_ratio(lambda: refuse(large), lambda: refuse(small), 3)
    assert ratio < 8, f"refusing 4x the text took {ratio:.1f}x the time"


def test_api_refuses_with_422_naming_depth_and_bound(client):
    before = client.get("/api/design").json()["digest"]
    r = client.put("/api/design", json={"toml": BASE + "\n[deep]\n" + _arrays(5000)})
    assert r.status_code == 422, r.text[:300]
    assert "5000 levels deep" in r.text and f"at most {MAX_TOML_NESTING}" in r.text, r.text[:500]
    assert client.get("/api/design").json()["digest"] == before


def test_cli_exits_2_naming_depth_and_bound(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text(BASE + "\n[deep]\n" + _tables(5000), encoding="utf-8")
    env = dict(os.environ, PYTHONPATH=str(REPO))
    r = subprocess.run([sys.executable, "-m", "decart_kin.cli", "export", "--design", str(path), "-o",
                        str(tmp_path / "x.urdf")], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 2, (r.returncode, r.stderr[-500:])
    assert "5000 levels deep" in r.stderr and f"at most {MAX_TOML_NESTING}" in r.stderr
    assert "Traceback" not in r.stderr
