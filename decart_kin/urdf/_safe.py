"""Safe parsing of untrusted URDF files: bounded size, no entities, no DTD, no network, no meshes."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Final

import numpy as np
import yourdfpy
from lxml import etree

from ..errors import InvalidInput

#: Largest URDF accepted from a file [bytes].
MAX_URDF_BYTES: Final = 50_000_000


def read_limited(path: Path, source: str) -> bytes:
    """The bytes of a file of at most :data:`MAX_URDF_BYTES`; raises InvalidInput naming the file otherwise."""
    try:
        size = path.stat().st_size
        if size > MAX_URDF_BYTES:
            raise InvalidInput(f"{source}: {size} bytes; URDFs up to {MAX_URDF_BYTES} bytes are accepted")
        return path.read_bytes()
    except OSError as exc:
        raise InvalidInput(f"{source}: cannot read: {exc.strerror or exc}") from None


def parse_urdf(data: bytes | str | Path, source: str = "<urdf>") -> yourdfpy.URDF:
    """Parse an untrusted URDF (bytes, text or a path) into a yourdfpy model, safely.

    External and internal entities are not resolved (an entity reference is an
    error), no DTD is loaded, nothing is fetched from the network, no mesh is
    loaded and no scene graph is built.

    Raises:
        InvalidInput: the file cannot be read, is too large, is not well-formed
            XML, uses entities, or is not a ``<robot>``.
    """
    if isinstance(data, Path):
        data = read_limited(data, str(data) if source == "<urdf>" else source)
    if isinstance(data, str):
        data = data.encode("utf-8")
    if len(data) > MAX_URDF_BYTES:
        raise InvalidInput(f"{source}: {len(data)} bytes; URDFs up to {MAX_URDF_BYTES} bytes are accepted")
    parser = etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_blank_text=True,
        remove_comments=True,
        remove_pis=True,
    )
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        hint = " (to read a file, pass a pathlib.Path)" if not data.lstrip().startswith(b"<") else ""
        raise InvalidInput(f"{source}: not well-formed XML{hint}: {exc}") from None
    dtd = root.getroottree().docinfo.internalDTD
    declared = sorted({e.name for e in dtd.iterentities()}) if dtd is not None else []
    if declared:
        raise InvalidInput(
            f"{source}: declares XML entities {', '.join(declared)}; entities are not resolved for safety, "
            "expand them before converting"
        )
    entities = sorted({f"&{e.name};" for e in root.iter(etree.Entity)})
    if entities:
        raise InvalidInput(
            f"{source}: uses XML entities {', '.join(entities)}; entities are not resolved for safety, "
            "expand them before converting"
        )
    if root.tag != "robot":
        raise InvalidInput(f"{source}: root element is <{root.tag}>, expected <robot>")
    if "name" not in root.attrib:
        raise InvalidInput(f"{source}: <robot> has no name attribute")
    # Re-serialise only the (entity-free) root: no DOCTYPE reaches yourdfpy's own parser.
    clean = etree.tostring(root)
    try:
        return yourdfpy.URDF.load(
            io.BytesIO(clean),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
            filename_handler=yourdfpy.filename_handler_null,
        )
    except (KeyError, ValueError, IndexError, TypeError, AttributeError) as exc:
        raise InvalidInput(f"{source}: not a valid URDF: {type(exc).__name__}: {exc}") from None


# ---------------------------------------------------------------------------
# the model's content


def _finite(values: object) -> bool:
    try:
        return bool(np.all(np.isfinite(np.asarray(values, dtype=float))))
    except (TypeError, ValueError):
        return False


def _massless_frame(inertial: yourdfpy.Inertial) -> bool:
    """A zero-mass inertial with zero inertia: a frame marker (as decart writes for its frame links)."""
    return inertial.inertia is None or (_finite(inertial.inertia) and not np.any(np.asarray(inertial.inertia)))


def urdf_model_problems(urdf: yourdfpy.URDF, *, positive_masses: bool = True) -> list[str]:
    """Every problem of a URDF's content that would make a conversion or a simulation meaningless.

    Checks, in time linear in the file: link and joint names are unique; every joint names links of
    the robot; the joints form a tree (one root, no link with two parent joints, no loop); every
    inertial has a finite mass (> 0 with ``positive_masses``; 0 only with zero inertia), a finite
    inertia and origin; joint origins, axes and limits are finite. Each problem names the link or joint.
    """
    robot = urdf.robot
    problems: list[str] = []
    links = [link.name for link in robot.links]
    joints = [j.name for j in robot.joints]
    for kind, names in (("link", links), ("joint", joints)):
        seen: set[str] = set()
        for n in names:
            if n in seen:
                problems.append(f"{kind} {n!r}: the name is used twice; {kind} names must be unique")
            seen.add(n)
    link_set = set(links)
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    for j in robot.joints:
        for end, name in (("parent", j.parent), ("child", j.child)):
            if name not in link_set:
                problems.append(f"joint {j.name!r}: its {end} link {name!r} is not a link of the robot")
        if j.child in parent_of:
            problems.append(
                f"joint {j.name!r}: link {j.child!r} already hangs from joint {parent_of[j.child]!r}; a link has one "
                "parent joint (a URDF is a tree: close loops with constraints, not joints)"
            )
            continue
        parent_of[j.child] = j.name
        children.setdefault(j.parent, []).append(j.child)
    roots = [n for n in links if n not in parent_of]
    if len(roots) != 1 and links:
        shown = ", ".join(roots[:5]) or "-"
        problems.append(f"the joints must leave exactly one root link, found {len(roots)}: {shown}")
    reached: set[str] = set()
    stack = list(roots[:1])
    while stack:
        n = stack.pop()
        if n in reached:
            continue
        reached.add(n)
        stack.extend(children.get(n, ()))
    joint_of = {j.name: j for j in robot.joints}
    for n in links:
        if n in reached or n not in parent_of:
            continue
        path: list[str] = []
        at = n  # walk up the parent joints (one each): ends in a loop or in a link already placed
        while at in parent_of and at not in path and at not in reached:
            path.append(at)
            at = joint_of[parent_of[at]].parent
        if at in path:
            loop = path[path.index(at):]
            problems.append(
                "joints " + ", ".join(repr(parent_of[x]) for x in loop) + " form a loop through links "
                + ", ".join(repr(x) for x in loop) + "; a URDF must be a tree"
            )
            reached.update(loop)
        reached.update(path)
    for link in robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        m = inertial.mass
        if m is None or not _finite(m):
            problems.append(f"link {link.name!r}: mass {m!r} is not a finite number [kg]")
        elif positive_masses and (float(m) < 0.0 or (float(m) == 0.0 and not _massless_frame(inertial))):
            problems.append(f"link {link.name!r}: mass {float(m)!r} kg must be positive (0 only for a frame "
                            "with zero inertia)")
        if inertial.inertia is not None and not _finite(inertial.inertia):
            problems.append(f"link {link.name!r}: its inertia has non-finite entries (NaN or inf) [kg·m²]")
        if inertial.origin is not None and not _finite(inertial.origin):
            problems.append(f"link {link.name!r}: its inertial origin is not finite")
    for j in robot.joints:
        if j.origin is not None and not _finite(j.origin):
            problems.append(f"joint {j.name!r}: its origin is not finite")
        if j.axis is not None and (not _finite(j.axis) or not np.any(np.asarray(j.axis, dtype=float))):
            problems.append(f"joint {j.name!r}: its axis {np.asarray(j.axis).tolist()} is not a finite, nonzero vector")
        lim = j.limit
        if lim is not None:
            for attr in ("lower", "upper", "effort", "velocity"):
                v = getattr(lim, attr)
                if v is not None and not _finite(v):
                    problems.append(f"joint {j.name!r}: limit {attr}={v!r} is not a finite number")
    return problems


def validate_urdf_model(urdf: yourdfpy.URDF, source: str = "<urdf>", *, positive_masses: bool = True) -> None:
    """Refuse a URDF whose content is unusable (:func:`urdf_model_problems`): InvalidInput listing every problem."""
    problems = urdf_model_problems(urdf, positive_masses=positive_masses)
    if problems:
        raise InvalidInput(f"{source}: {len(problems)} problem(s):\n" + "\n".join(f"  - {p}" for p in problems))
