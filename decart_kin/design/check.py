"""Complete validation of a design before anyone stores it: safe name, writable extras, every export round-trips.

:func:`decart_kin.design.from_dict` checks the numbers; this module checks what a server must know before
a design replaces the current one: its name is from a safe set (it becomes a file name, a URDF robot name and
a line of an XML comment), the sections the schema does not interpret hold only TOML-writable values of
bounded depth and size, the design file written by :func:`~decart_kin.design.dumps` reads back to the same
design, and the URDF builds with a design comment that reads back to the same design.

Public API::

    from decart_kin.design.check import check_design, design_from_uploaded_urdf, loads_checked
"""

from __future__ import annotations

import tomllib
from typing import Any

from ..errors import DecartError, InvalidDesign
from . import MAX_DESIGN_BYTES, Design, check_name, design_comment, dumps, extras_problems, loads, to_dict


def check_design(design: Design, source: str = "design") -> None:
    """Refuse a design that could not be stored and served: raises InvalidDesign listing every problem.

    Checks the name (:data:`SAFE_NAME_PATTERN`), the extra sections (types, depth, size), then that
    ``loads(dumps(design)) == design`` and that the URDF builds and its design comment reads back equal.
    """
    problems = check_name(design.name) + extras_problems(design.extra)
    if problems:
        raise InvalidDesign(problems, source)
    from ..models import design_urdf_bytes

    try:
        text = dumps(design)
        data = to_dict(design)
    except (TypeError, ValueError, RecursionError) as exc:
        raise InvalidDesign([f"<file>: the design cannot be written as a design file: {exc}"], source) from None
    # from_dict is a function of the parsed data, so equal data reads back as an equal design
    # (the rods check that from_dict repeats is not run again: it is the slow part)
    if _parsed(text, "the design written back", source) != data:
        raise InvalidDesign(["<file>: the design written back reads back as a different design"], source)
    try:
        urdf = design_urdf_bytes(design)
    except DecartError as exc:
        raise InvalidDesign([f"<urdf>: the URDF of this design does not build: {exc}"], source) from None
    comment = design_comment(urdf)
    if comment is None or _parsed(comment.decode("utf-8"), "the URDF's design comment", source) != data:
        raise InvalidDesign(["<urdf>: the URDF's design comment does not read back as this design"], source)


def _parsed(text: str, what: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError) as exc:
        raise InvalidDesign([f"<file>: {what} is not valid TOML: {exc}"], source) from None


def loads_checked(text: str, source: str = "design") -> Design:
    """Parse a design file and check it completely (:func:`check_design`); the text is bounded in size."""
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_DESIGN_BYTES:
        raise InvalidDesign([f"<file>: {size} bytes; design files up to {MAX_DESIGN_BYTES} bytes"], source)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise InvalidDesign([f"<file>: not valid Unicode text at character {exc.start} (a lone surrogate)"],
                            source) from None
    try:
        design = loads(text, source=source)
    except RecursionError:
        raise InvalidDesign(["<file>: nested too deeply to parse (arrays or inline tables)"], source) from None
    check_design(design, source)
    return design


def _canonical(xml: bytes, source: str) -> bytes:
    """The URDF's elements and attributes in canonical form (no comments, no blank text); safe parsing."""
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, remove_blank_text=True,
                             remove_comments=True, huge_tree=False, load_dtd=False)
    try:
        root = etree.fromstring(xml, parser)
    except etree.XMLSyntaxError as exc:
        raise InvalidDesign([f"<urdf>: not well-formed XML: {exc}"], source) from None
    return etree.tostring(root, method="c14n")


def design_from_uploaded_urdf(data: bytes, source: str = "<urdf>") -> Design:
    """The design a URDF exported by decart records, refused unless the file's body is that design's URDF.

    Only the ``decart-design`` comment says what the design is; the body (links, joints, inertias,
    limits) must then be exactly the DecARt URDF of that design, or its DecARt-S URDF, up to whitespace
    and comments. A file edited after export is refused, naming the first element that differs.
    """
    from ..models import design_urdf_bytes, serial_urdf_bytes
    from ..urdf import design_from_urdf

    if len(data) > MAX_DESIGN_BYTES:
        raise InvalidDesign([f"<file>: {len(data)} bytes; URDF files up to {MAX_DESIGN_BYTES} bytes"], source)
    from ..errors import InvalidModelFile
    from ..model_prescan import prescan

    try:
        prescan(data, source)  # the bounds of every untrusted model file, before any XML tree is built
    except InvalidModelFile as exc:
        raise InvalidDesign([f"<urdf>: {exc}"], source) from None
    design = design_from_urdf(data)
    check_design(design, source)
    body = _canonical(data, source)
    if body == _canonical(design_urdf_bytes(design), source):
        return design
    if body == _canonical(serial_urdf_bytes(design), source):
        return design
    raise InvalidDesign([f"<urdf>: the file's links and joints differ from the URDF of the design its "
                         f"'decart-design' comment records (first difference near: {_first_difference(body, design)}); "
                         "only files exported by decart, unedited, can be loaded"], source)


def _first_difference(body: bytes, design: Design) -> str:
    from ..models import design_urdf_bytes

    ref = _canonical(design_urdf_bytes(design), "generated")
    n = next((i for i, (a, b) in enumerate(zip(body, ref, strict=False)) if a != b), min(len(body), len(ref)))
    start = body.rfind(b"<", 0, n + 1)
    return body[max(0, start) : max(0, start) + 80].decode("utf-8", "replace")
