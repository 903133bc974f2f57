"""A streaming pre-scan of an untrusted URDF or MJCF file, before any C++ reader (urdfdom, MuJoCo) sees it.

The C++ readers recurse over the element tree and the kinematic chain, and some MJCF elements make
MuJoCo read other files or multiply the model while it parses: a file a few kB long can overflow the
reader's stack (thousands of chained links or nested bodies), attach itself forever, read a file of the
server, or allocate gigabytes. :func:`prescan` reads the file once with expat (no tree is built, no DTD,
no entity is expanded) and refuses, with a message naming the bound or the element:

* a DTD, an entity declaration or reference, a processing instruction other than the XML declaration;
* more than :data:`MAX_ELEMENTS` elements, elements nested deeper than :data:`MAX_DEPTH`, more than
  :data:`MAX_ATTRIBUTES` attributes on one element;
* a kinematic chain longer than :data:`MAX_CHAIN` links (URDF: the parent/child links of the joints;
  MJCF: nested ``<body>`` elements);
* MJCF elements that read other files, attach models or generate elements (:data:`MJCF_REFUSED`);
  an ``<hfield>`` (MuJoCo allocates ``nrow`` x ``ncol`` samples while parsing) and a ``<numeric>`` larger
  than :data:`MAX_NUMERIC_SIZE`;
* with ``uploaded=True`` (a file a client sent to the server): any reference to another file in an MJCF
  (``file``, ``file*`` of any element, ``meshdir``/``texturedir``/``assetdir``); the message never says
  whether such a path exists, nor echoes it;
* a number attribute (every whitespace-separated token a number) with a NaN or an infinity, naming the
  element and the attribute (urdfdom silently drops an inertial with a NaN, MuJoCo makes a NaN range
  +-inf).

Work is linear in the file's size; memory is bounded by the element count.
"""

from __future__ import annotations

import math
import xml.parsers.expat
from dataclasses import dataclass, field
from typing import Final

from .errors import InvalidModelFile

MAX_ELEMENTS: Final = 20_000  #: elements of one file (the peer models have 200-720)
MAX_DEPTH: Final = 48  #: nesting depth of elements (the peers: 11)
MAX_CHAIN: Final = 64  #: links in one kinematic chain, root to tip (the peers: at most 12)
MAX_ATTRIBUTES: Final = 64  #: attributes on one element
MAX_NUMERIC_SIZE: Final = 10_000  #: entries of an MJCF ``<custom><numeric size=...>``

#: MJCF elements refused in every file FAST reads: they read other files, attach a model (itself, too),
#: or generate elements while MuJoCo parses (a few nested ``<replicate>`` expand 1 kB into gigabytes).
MJCF_REFUSED: Final = {
    "include": "reads another file",
    "model": "reads another model file",
    "attach": "attaches a model (a model can attach itself forever)",
    "replicate": "multiplies the elements it holds",
    "composite": "generates bodies, joints and geoms",
    "flexcomp": "generates a flex and its bodies",
    "flex": "is a deformable object (FAST measures rigid legs)",
    "skin": "is a deformable skin (FAST measures rigid legs)",
    "hfield": "makes MuJoCo allocate nrow x ncol samples while it parses",
    "plugin": "runs an engine plugin",
    "extension": "loads engine plugins",
    "instance": "configures an engine plugin",
}
#: MJCF attributes that name a folder of files (refused in uploads with every ``file*`` attribute).
MJCF_DIR_ATTRIBUTES: Final = ("meshdir", "texturedir", "assetdir")
#: Attributes that hold names, never numbers (a joint called "inf" is not a number).
_NAME_ATTRIBUTES: Final = frozenset({
    "name", "class", "childclass", "link", "joint", "joint1", "joint2", "body", "body1", "body2", "site",
    "site1", "site2", "geom", "geom1", "geom2", "tendon", "tendon1", "tendon2", "actuator", "mesh", "material",
    "texture", "target", "parent", "child", "prefix", "type", "mode", "key", "objname", "refname", "objtype",
    "reftype", "cranksite", "slidersite", "jointinparent", "filename", "version", "encoding", "content_type",
    "bodyname", "sensor", "camera", "light", "frame",
})


@dataclass
class Scan:
    """What the pre-scan saw: the root element (``robot`` / ``mujoco``), counts and the longest chain."""

    root: str = ""
    elements: int = 0
    max_depth: int = 0
    chain: int = 0  #: links of the longest kinematic chain
    _depth: int = 0
    _bodies: int = 0  #: MJCF: open <body> elements
    _parent: dict[str, str] = field(default_factory=dict)  #: URDF: child link -> parent link
    _pending: dict[str, str] = field(default_factory=dict)  #: URDF: the open joint's parent/child
    _owners: list[str] = field(default_factory=list)  #: the nearest named element of each open element
    _tags: list[str] = field(default_factory=list)  #: the open elements


def _refuse(source: str, message: str) -> InvalidModelFile:
    return InvalidModelFile(f"model file {source!r}: {message}")


def _non_finite_number(value: str) -> bool:
    """True when every token of ``value`` is a number and one of them is NaN or infinite (linear time)."""
    nums = _floats(value.split())
    return bool(nums) and not all(math.isfinite(x) for x in nums)  # type: ignore[union-attr]


def _floats(tokens: list[str]) -> list[float] | None:
    out = []
    for t in tokens:
        if len(t) > 40:
            return None
        try:
            out.append(float(t))
        except ValueError:
            return None
    return out


def prescan(data: bytes, source: str, *, uploaded: bool = False) -> Scan:
    """Scan ``data`` of the file named ``source`` (see the module docstring); InvalidModelFile if refused."""
    scan = Scan()
    parser = xml.parsers.expat.ParserCreate()
    parser.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)

    def doctype(*_args) -> None:
        raise _refuse(source, "has a DOCTYPE declaration (a DTD); DTDs and entities are refused (plain URDF or "
                              "MJCF XML only)")

    def entity(name, *_args) -> None:
        raise _refuse(source, f"declares the XML entity {str(name)[:40]!r}; entities are refused")

    def pi(target, _data) -> None:
        raise _refuse(source, f"has a processing instruction <?{str(target)[:20]}?>; plain XML only")

    def external(*_args) -> int:
        raise _refuse(source, "references an external entity; entities are refused")

    def start(tag: str, attrs: dict[str, str]) -> None:
        scan.elements += 1
        scan._depth += 1
        where = f"<{tag[:40]}> (element {scan.elements})"
        if scan.elements > MAX_ELEMENTS:
            raise _refuse(source, f"has more than {MAX_ELEMENTS} elements; at most {MAX_ELEMENTS} are read")
        if scan._depth > MAX_DEPTH:
            raise _refuse(source, f"{where} is nested {scan._depth} elements deep; at most {MAX_DEPTH} levels "
                                  f"are read")
        scan.max_depth = max(scan.max_depth, scan._depth)
        if len(attrs) > MAX_ATTRIBUTES:
            raise _refuse(source, f"{where} has {len(attrs)} attributes; at most {MAX_ATTRIBUTES}")
        if scan.elements == 1:
            scan.root = tag
            if tag not in ("robot", "mujoco"):
                raise _refuse(source, f"has root element {tag[:40]!r}; FAST reads URDF (<robot>) or MJCF (<mujoco>)")
        if scan.root == "mujoco":
            _mjcf_element(scan, tag, attrs, where, source, uploaded)
        else:
            _urdf_element(scan, tag, attrs)
        name = attrs.get("name")
        owner = f"{tag[:40]} {name[:60]!r}" if name else (scan._owners[-1] if scan._owners else f"<{tag[:40]}>")
        scan._owners.append(owner)
        parent_tag = scan._tags[-1] if scan._tags else ""
        scan._tags.append(tag)
        for key, value in attrs.items():
            if key not in _NAME_ATTRIBUTES and not key.startswith("file") and _non_finite_number(value):
                where_in = f"{parent_tag[:40]} {tag[:40]}" if tag == "origin" and not owner.startswith(parent_tag) \
                    else tag[:40]
                what = f"{key}" if name else f"{where_in} {key}"
                raise _refuse(source, f"{owner} has {what}={value[:60]!r}; finite numbers are needed (no NaN or "
                                      f"inf in any number of a model)")

    def end(tag: str) -> None:
        scan._depth -= 1
        scan._owners.pop()
        scan._tags.pop()
        if scan.root == "mujoco" and tag == "body":
            scan._bodies -= 1
        elif scan.root == "robot" and tag == "joint" and scan._depth == 1:
            p, c = scan._pending.get("parent"), scan._pending.get("child")
            if p is not None and c is not None and c not in scan._parent:
                scan._parent[c] = p
            scan._pending = {}

    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = entity
    parser.UnparsedEntityDeclHandler = entity
    parser.ProcessingInstructionHandler = pi
    parser.ExternalEntityRefHandler = external
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as exc:
        kind = {"mujoco": "MJCF", "robot": "URDF"}.get(scan.root, "XML")
        raise InvalidModelFile(f"cannot parse {kind} {source!r}: {xml.parsers.expat.ErrorString(exc.code)} (not "
                               f"well-formed XML) at line {exc.lineno}, column {exc.offset}") from None
    if not scan.root:
        raise _refuse(source, "has no root element; FAST reads URDF (<robot>) or MJCF (<mujoco>)")
    if scan.root == "robot":
        scan.chain = _longest_chain(scan._parent, source)
    return scan


def _mjcf_element(scan: Scan, tag: str, attrs: dict[str, str], where: str, source: str, uploaded: bool) -> None:
    why = MJCF_REFUSED.get(tag)
    if why is not None:
        raise _refuse(source, f"MJCF {where} uses <{tag}>, which {why}; it is refused (expand it by hand: FAST "
                              f"reads one self-contained MJCF file)")
    if tag == "numeric":
        size = attrs.get("size", "0").strip()
        if not size.isdigit() or int(size) > MAX_NUMERIC_SIZE:
            raise _refuse(source, f"MJCF {where} has size={size[:20]!r}; at most {MAX_NUMERIC_SIZE} entries")
    if uploaded:
        refs = sorted(k for k in attrs if k.startswith("file") or k in MJCF_DIR_ATTRIBUTES)
        if refs:
            raise _refuse(source, f"MJCF {where} has the attribute {refs[0]}=...; an uploaded model may reference "
                                  f"no file (model, mesh, texture, hfield, skin, meshdir, texturedir, assetdir): "
                                  f"delete the file references (FAST reads no mesh or texture)")
    if tag == "body":
        scan._bodies += 1
        if scan._bodies > MAX_CHAIN:
            raise _refuse(source, f"MJCF {where} is body {scan._bodies} of a chain of nested bodies; at most "
                                  f"{MAX_CHAIN} links in a chain")
        scan.chain = max(scan.chain, scan._bodies)


def _urdf_element(scan: Scan, tag: str, attrs: dict[str, str]) -> None:
    if tag == "joint" and scan._depth == 2:
        scan._pending = {}
    elif tag in ("parent", "child") and scan._depth == 3 and "link" in attrs:
        scan._pending[tag] = attrs["link"]


def _longest_chain(parent: dict[str, str], source: str) -> int:
    """Links in the longest child -> parent chain (linear time; a loop counts each of its links once)."""
    depth: dict[str, int] = {}
    for start in parent:
        path: list[str] = []
        on_path: set[str] = set()
        at = start
        while at in parent and at not in depth and at not in on_path:
            path.append(at)
            on_path.add(at)
            at = parent[at]
        base = depth.get(at, 1) if at not in on_path else 1
        for link in reversed(path):
            base += 1
            depth[link] = base
            if base > MAX_CHAIN:
                raise _refuse(source, f"link {link[:60]!r} ends a chain of more than {MAX_CHAIN} links; at most "
                                      f"{MAX_CHAIN} links in one kinematic chain are read")
    return max(depth.values(), default=1 if parent else 0)
