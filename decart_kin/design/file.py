"""A design file named on the command line (``--design FILE``), read with every check the API makes.

:func:`read_design_file` is the one loader of every ``decart`` command's ``--design``. It refuses
what is not a regular file (a directory, a FIFO that would block, a device), reads at most
:data:`~decart_kin.design.MAX_DESIGN_BYTES` (+1 to know it is larger), then:

* an XML file (after an optional BOM and whitespace it starts with ``<``) must be a model exported
  by decart: a ``<robot>`` URDF goes through
  :func:`decart_kin.design.check.design_from_uploaded_urdf` (the API's check: the design comment is a
  checked design, and the file's links and joints are exactly that design's DecARt or DecARt-S
  URDF); a ``<mujoco>`` MJCF is compared the same way with that design's MJCF, numbers to the 6
  significant digits ``MjSpec.to_xml`` writes. A DTD, entities, or any edit of the body is refused.
* anything else is a TOML design file: UTF-8 (a bad byte is named by line and column), then
  :func:`decart_kin.design.check.loads_checked` (the API's ``PUT /api/design`` check).

Every refusal is one :class:`~decart_kin.errors.InvalidDesign` naming the file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import InvalidDesign
from ._design import Design
from ._rules import MAX_DESIGN_BYTES

#: Relative difference of two numbers of an MJCF attribute that still counts as equal (``to_xml`` prints
#: 6 significant digits, and the last one may differ between two builds of the same design).
MJCF_RTOL = 2e-5


def read_bounded(path: str | Path, limit: int = MAX_DESIGN_BYTES, what: str = "design files") -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; InvalidDesign naming the file otherwise."""
    name = str(path)
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):
            kind = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file"
            raise InvalidDesign([f"<file>: {name!r} is {kind}; give a design file"], name)
        if st.st_size > limit:
            raise InvalidDesign([f"<file>: {st.st_size} bytes; {what} up to {limit} bytes"], name)
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise InvalidDesign([f"<file>: cannot read {name!r}: {exc.strerror or exc}"], name) from None
    if len(data) > limit:  # the file grew, or st_size lied (a /proc file)
        raise InvalidDesign([f"<file>: more than {limit} bytes; {what} up to {limit} bytes"], name)
    return data


def _utf8(data: bytes, source: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InvalidDesign([f"<file>: not UTF-8 text: byte 0x{data[exc.start]:02x} at line {line}, column {col}; "
                             "a design file is UTF-8 TOML"], source) from None


def _xml_root(data: bytes, source: str):
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False,
                             remove_blank_text=True, remove_comments=True, remove_pis=True)
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        raise InvalidDesign([f"<xml>: not well-formed XML: {str(exc)[:200]}"], source) from None
    docinfo = root.getroottree().docinfo
    if docinfo.internalDTD is not None or docinfo.doctype or any(True for _ in root.iter(etree.Entity)):
        raise InvalidDesign(["<xml>: has a DOCTYPE or XML entities; a model exported by decart has none "
                             "(entities are never resolved)"], source)
    return root


def _numbers(text: str) -> list[float] | None:
    try:
        return [float(x) for x in text.split()]
    except ValueError:
        return None


def _same_attr(a: str, b: str) -> bool:
    if a == b:
        return True
    x, y = _numbers(a), _numbers(b)
    if x is None or y is None or len(x) != len(y):
        return False
    return all(abs(p - q) <= MJCF_RTOL * max(abs(p), abs(q)) + 1e-12 for p, q in zip(x, y, strict=True))


def _xml_difference(a, b) -> str | None:
    """Where two element trees first differ (tag, attribute or text; numbers within :data:`MJCF_RTOL`), or None."""
    stack = [(a, b)]
    while stack:  # iterative: no recursion on a deep file
        x, y = stack.pop()
        if x.tag != y.tag or set(x.attrib) != set(y.attrib) or len(x) != len(y):
            return f"<{x.tag} {' '.join(f'{k}={v!r}' for k, v in list(x.attrib.items())[:3])}>"[:120]
        for k, v in x.attrib.items():
            if not _same_attr(v, y.attrib[k]):
                return f"<{x.tag}> attribute {k}={v[:60]!r}"
        if (x.text or "").strip() != (y.text or "").strip():
            return f"<{x.tag}> text"
        stack.extend(zip(x, y, strict=True))
    return None


def _design_of_mjcf(data: bytes, root, source: str) -> Design:
    from ..mjcf import design_from_mjcf, mjcf_bytes
    from .check import check_design

    try:
        design = design_from_mjcf(data)
    except InvalidDesign as exc:
        raise InvalidDesign(exc.problems, source) from None
    check_design(design, source)
    first = None
    for variant in ("decart", "serial"):
        diff = _xml_difference(root, _xml_root(mjcf_bytes(design, variant), "generated"))
        if diff is None:
            return design
        first = first or diff
    raise InvalidDesign([f"<mjcf>: the file's bodies and joints differ from the MJCF of the design its "
                         f"'decart-design' comment records (first difference near: {first}); only files "
                         "exported by decart, unedited, can be loaded"], source)


def design_from_file_bytes(data: bytes, source: str) -> Design:
    """The design of a design file's bytes (TOML, or a URDF/MJCF exported by decart), checked as the API does."""
    from .check import design_from_uploaded_urdf, loads_checked

    if data.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<"):
        root = _xml_root(data, source)
        if root.tag == "mujoco":
            return _design_of_mjcf(data, root, source)
        if root.tag != "robot":
            raise InvalidDesign([f"<xml>: root element <{str(root.tag)[:40]}>; a design file is TOML, a URDF "
                                 "(<robot>) or an MJCF (<mujoco>) exported by decart"], source)
        try:
            return design_from_uploaded_urdf(data, source=source)
        except InvalidDesign as exc:
            raise InvalidDesign(exc.problems, source) from None
    return loads_checked(_utf8(data, source), source=source)


def read_design_file(path: str | Path) -> Design:
    """The design of ``--design FILE``: bounded, UTF-8, and checked completely (see the module docstring)."""
    return design_from_file_bytes(read_bounded(path), str(path))
