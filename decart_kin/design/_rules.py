"""Rules for what a design may hold beyond its numbers: a safe name and TOML-writable extra sections.

Pure functions on values (no design object, no I/O), so every module that must refuse such a
design can use them: :mod:`decart_kin.design.check` (before a server stores a design) and
:mod:`decart_kin.urdf._serial` (a URDF's design comment).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

#: A design name: 1–64 of letters, digits, ``_`` and ``.``, words joined by single ``-`` (never ``--``,
#: which would end the URDF's design comment). No spaces, quotes, control characters or NUL.
SAFE_NAME_PATTERN = r"[A-Za-z0-9_.]+(?:-[A-Za-z0-9_.]+)*"
_SAFE_NAME = re.compile(SAFE_NAME_PATTERN)
MAX_NAME_CHARS = 64
#: Deepest nesting of tables/arrays allowed in the sections the schema does not interpret.
MAX_EXTRA_DEPTH = 8
#: Most values (table entries and array items, counted together) in those sections.
MAX_EXTRA_ITEMS = 10_000
#: Largest design file accepted as text [bytes].
MAX_DESIGN_BYTES = 1_000_000
_BAD_STRING_CHARS = re.compile(r"[\x00-\x1f\x7f]|--")


def check_name(name: str) -> list[str]:
    """Problems of a design name (empty when it is safe)."""
    if len(name) > MAX_NAME_CHARS or _SAFE_NAME.fullmatch(name) is None:
        shown = name[:MAX_NAME_CHARS] + ("…" if len(name) > MAX_NAME_CHARS else "")
        return [
            f"name: {shown!r} is not a safe design name; use 1-{MAX_NAME_CHARS} letters, digits, '_' and '.', "
            "words joined by single '-' (no spaces, quotes, '--', newlines or control characters)"
        ]
    return []


def check_extra(key: str, value: Any, problems: list[str]) -> None:
    """Walk an extra section iteratively (no recursion), bounding depth and size, refusing unwritable types."""
    stack: list[tuple[str, Any, int]] = [(key, value, 1)]
    count = 0
    while stack:
        path, v, depth = stack.pop()
        count += 1
        if count > MAX_EXTRA_ITEMS:
            problems.append(f"{key}: more than {MAX_EXTRA_ITEMS} values in sections decart does not read")
            return
        if isinstance(v, (Mapping, list)):
            if depth > MAX_EXTRA_DEPTH:
                problems.append(f"{path}: nested deeper than {MAX_EXTRA_DEPTH} levels (tables and arrays)")
                return
            if isinstance(v, Mapping):
                for k, x in v.items():
                    stack.append((f"{path}.{k}", x, depth + 1))
            else:
                if any(isinstance(x, Mapping) for x in v):
                    problems.append(f"{path}: an array of tables cannot be written back to a design file")
                    continue
                for i, x in enumerate(v):
                    stack.append((f"{path}[{i}]", x, depth + 1))
        elif isinstance(v, int):  # bool is an int
            continue
        elif isinstance(v, float):
            if not math.isfinite(v):
                problems.append(f"{path}: {v!r} is not a finite number")
        elif isinstance(v, str):
            if _BAD_STRING_CHARS.search(v):
                problems.append(f"{path}: strings may not hold control characters, newlines or '--'")
        else:
            problems.append(f"{path}: a {type(v).__name__} value cannot be written back to a design file")


def extras_problems(extra: Mapping[str, Any]) -> list[str]:
    """Problems of a design's extra sections: each must be a table of TOML-writable values, bounded."""
    problems: list[str] = []
    for k, v in extra.items():
        if not isinstance(v, Mapping):
            problems.append(f"{k}: a top-level value must be a table ([{k}]); decart reads only tables here")
            continue
        check_extra(k, v, problems)
    return problems
