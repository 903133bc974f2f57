"""How deeply a TOML text nests arrays and inline tables, found in one linear pass before any parser sees it.

``tomllib`` parses nested arrays and inline tables by recursion, so thousands of ``[`` exhaust the stack.
:func:`nesting_depth` counts the nesting with the TOML lexical rules for strings and comments (basic,
literal and both multi-line kinds, backslash escapes, the up to two extra quotes a multi-line string may end
with), visiting each character once: a compiled single-character class finds the characters that matter
(no alternation, no backtracking) and each is handled in constant time.

On valid TOML the count is exact for values, and a table header (``[a]``, ``[[a]]``) adds at most 2 at a
point where no value is open; brackets inside strings and comments are not counted. On invalid TOML the
count can be off only after the first point where the text stops being TOML, and the parser stops there
too, so the count never falls short of the recursion the parser would enter.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

#: The deepest nesting of arrays and inline tables a design file may have (its extra sections may nest
#: at most 8 levels, :data:`decart_kin.design.MAX_EXTRA_DEPTH`; tomllib recurses ~3 frames a level).
MAX_TOML_NESTING = 64

_SPECIAL = re.compile(r"[\"'#\[\]{}\n\\]")  # one character class: linear, no backtracking


@dataclass(frozen=True)
class Nesting:
    """The deepest nesting of a TOML text and the (1-based) line where it first passed ``bound``."""

    depth: int
    line_over: int | None  #: first line where the depth passed the bound given, None if it never did


def _close_multiline(text: str, i: int, quote: str) -> int:
    """The index after a multi-line string's closing delimiter at ``i`` (with up to two extra quotes)."""
    end = i + 3
    while end < i + 5 and text.startswith(quote, end):
        end += 1
    return end


def nesting_depth(text: str, bound: int = MAX_TOML_NESTING) -> Nesting:  # noqa: C901 (one state machine)
    """The deepest nesting of arrays and inline tables in TOML ``text`` (one pass, time linear in its length)."""
    depth = deepest = 0
    line = 1
    line_over: int | None = None
    mode = ""  # "", "comment", '"', "'", '"""', "'''"
    skip = 0
    for m in _SPECIAL.finditer(text):
        i = m.start()
        if i < skip:
            continue
        c = text[i]
        if c == "\n":
            line += 1
            if mode in ("comment", '"', "'"):  # comments and one-line strings end at the line's end
                mode = ""
            continue
        if mode == "":
            if c in "[{":
                depth += 1
                if depth > deepest:
                    deepest = depth
                    if depth > bound and line_over is None:
                        line_over = line
            elif c in "]}":
                depth = max(0, depth - 1)
            elif c == "#":
                mode = "comment"
            elif c in "\"'":
                if text.startswith(c * 3, i):
                    mode, skip = c * 3, i + 3
                else:
                    mode = c
        elif mode in ('"', '"""') and c == "\\":
            skip = i + 2  # the escaped character is content (a quote, a backslash or a line end)
            if text.startswith("\n", i + 1):
                line += 1
        elif mode == c:  # a one-line string's closing quote
            mode = ""
        elif mode == c * 3 and text.startswith(mode, i):
            skip = _close_multiline(text, i, c)
            mode = ""
    return Nesting(deepest, line_over)
