"""The design comment: the design file's TOML written as an XML comment into the files a user receives.

One writer (:func:`design_comment_text`) for the URDF and the MJCF files, one reader
(:func:`design_comment`, then :func:`design_from_comment`). The models built for computing
(Pinocchio, the scene) carry no comment: only the exported files do.
"""

from __future__ import annotations

from typing import Final

from ..errors import InvalidDesign
from ._design import Design, dumps, loads

#: The first word of the comment, on its own line after ``<!--``.
DESIGN_TAG: Final = "decart-design"
_OPEN = b"<!--"
_MARK = DESIGN_TAG.encode() + b"\n"


def design_comment_text(design: Design) -> str:
    """The text of the XML comment that records ``design`` (its design file without ``#`` lines).

    Raises InvalidDesign when the text holds ``--``, which would end the XML comment.
    """
    text = "".join(line for line in dumps(design).splitlines(True) if not line.startswith("#"))
    if "--" in text:
        raise InvalidDesign(["name/source: must not contain '--' (it would end the XML comment recording the design)"])
    return f" {DESIGN_TAG}\n{text}"


def design_comment(data: bytes) -> bytes | None:
    """The text of the first ``<!-- decart-design ... -->`` comment in ``data``, or None; linear time.

    A mark counts when only whitespace separates it from a preceding ``<!--``. Once a mark has no
    ``-->`` after it, no later mark can have one either, so the search stops: every byte is looked at a
    bounded number of times (a file repeating ``<!-- decart-design`` costs one pass, not one per mark).
    """
    at = 0
    while True:
        mark = data.find(_MARK, at)
        if mark < 0:
            return None
        k = mark
        while k > 0 and data[k - 1 : k].isspace():
            k -= 1
        if data[max(0, k - len(_OPEN)) : k] == _OPEN:
            end = data.find(b"-->", mark + len(_MARK))
            if end < 0:
                return None
            return data[mark + len(_MARK) : end]
        at = mark + len(_MARK)


def design_from_comment(data: bytes, kind: str) -> Design:
    """The design recorded in the design comment of ``data``, a ``kind`` file (``urdf``, ``mjcf``).

    Raises InvalidDesign when there is no such comment, or when the design it records is invalid.
    """
    text = design_comment(data)  # linear time, also on a hostile file (issue 10 item 5)
    if text is None:
        raise InvalidDesign([f"<{kind}>: no '{DESIGN_TAG}' comment; this {kind.upper()} was not exported by decart"])
    return loads(text.decode("utf-8", errors="replace"), source=f"{kind} design comment")
