"""DecARt-S, the serial twin of the DecARt leg, as a URDF -> URDF conversion (DECART.md §5).

:func:`to_serial` works on a ``yourdfpy.URDF`` (so it applies to a hand-edited
URDF too, not only to a generated one):

* The closed chains go: every joint that mimics ``leg_length`` other than the
  two knee joints (in DecARt: ``four_bar``, the 4-bar's parallel bar) is
  removed; the links below it are merged, as rigid bodies in the stretched
  pose, into the link they hang from (the parallel bar into the knee link).
  Their visuals and collisions are dropped, their mass is kept.
* The knee gears go (visuals named ``knee_gear*``; their mass was part of the
  knee link and stays there).
* The leg-length joint is locked at the stretched pose (``leg_length = 0``):
  ``hip_link`` and ``thigh`` become one rigid link named ``thigh`` (frame of
  ``hip_link``, on the leg-pitch axis).
* The knee is one actuated revolute joint named ``knee`` (:data:`KNEE_JOINT`)
  on the upper knee axis (where ``knee_upper`` was, the end of the thigh);
  ``knee_lower`` is locked, so ``knee_link``, ``shin`` and the parallel bar
  become one rigid link named ``shin`` (frame of ``knee_link``, on the knee
  axis). The knee carries the leg-length motor's effort [N·m] and velocity
  [rad/s] limits (the motor now drives only the knee, remotely).
* The knee's position range gives the same reachable hip-to-ankle distances as
  the DecARt leg's leg-length range: the DecARt knee bends by 2·|leg_length|,
  which in a serial leg with a rigid thigh would fold it much shorter, so the
  range is computed from the geometry instead (:func:`knee_range_for_reach`).
  ``knee = 0`` is the stretched leg, positive bends the knee forward as in
  DecARt (shin end moving backward).
* Merged links keep total mass, centre of mass and inertia (parallel-axis
  theorem, :func:`merge_inertials`), so the whole leg's mass and its spatial
  inertia about the hip in the stretched pose are unchanged.

Every other joint (``hip_yaw``, ``hip_roll``, ``leg_pitch``, ``ankle_roll``,
``ankle_pitch``) and frame (``hip_pitch_axis``, ``ankle``, ``sole``) keeps its
name; no ``<mimic>`` is left.

Input URDFs are untrusted: :func:`~decart_kin.urdf.parse_urdf` parses them with entity
resolution, DTD loading and network access off, refuses entity references,
and never loads meshes.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import yourdfpy

from .. import conventions as C
from ..conventions import KNEE_JOINT, SERIAL_LINKS, SERIAL_SUFFIX
from ..design import Design, check_name, design_comment, extras_problems
from ..errors import DecartError, InvalidDesign, NotADecartLeg
from ._build import build_robot, design_from_urdf, urdf_bytes
from ._inertia import canonical, joint_motion, merge_inertials, origin
from ._safe import parse_urdf, read_limited, validate_urdf_model

_LEG_LENGTH, _KNEE_UPPER, _KNEE_LOWER = "leg_length", "knee_upper", "knee_lower"
_REVOLUTE = ("revolute", "continuous")
_GEAR_PREFIX = "knee_gear"


# ---------------------------------------------------------------------------
# checks


def _require_decart(urdf: yourdfpy.URDF) -> None:
    """Raise NotADecartLeg naming everything a DecARt-like leg lacks."""
    joints, links = urdf.joint_map, urdf.link_map
    problems: list[str] = []
    needed = (*C.ACTUATED_JOINTS, _KNEE_UPPER, _KNEE_LOWER)
    missing = [j for j in needed if j not in joints]
    if missing:
        problems.append(f"missing joint(s) {', '.join(missing)} (a DecARt leg has {', '.join(needed)})")
    chain = {
        _LEG_LENGTH: ("hip_link", "thigh"),
        _KNEE_UPPER: ("thigh", "knee_link"),
        _KNEE_LOWER: ("knee_link", "shin"),
    }
    for name, (parent, child) in chain.items():
        j = joints.get(name)
        if j is None:
            continue
        if (j.parent, j.child) != (parent, child):
            problems.append(f"joint {name}: connects {j.parent} -> {j.child}, expected {parent} -> {child}")
        if j.type not in _REVOLUTE:
            problems.append(f"joint {name}: type {j.type!r}, expected one of {', '.join(_REVOLUTE)}")
    for name in (_KNEE_UPPER, _KNEE_LOWER):
        j = joints.get(name)
        if j is not None and (j.mimic is None or j.mimic.joint != _LEG_LENGTH):
            problems.append(f"joint {name}: expected a <mimic joint=\"{_LEG_LENGTH}\"/> (the geared knee)")
    leg = joints.get(_LEG_LENGTH)
    if leg is not None and (leg.limit is None or leg.limit.effort is None or leg.limit.velocity is None):
        problems.append(f"joint {_LEG_LENGTH}: needs a <limit> with effort and velocity (the leg-length motor)")
    if leg is not None and leg.limit is not None and (leg.limit.lower is None or leg.limit.upper is None):
        problems.append(f"joint {_LEG_LENGTH}: needs lower and upper position limits [rad]")
    if leg is not None and leg.mimic is not None:
        problems.append(f"joint {_LEG_LENGTH}: must be actuated, not a <mimic> of {leg.mimic.joint}")
    for j in urdf.robot.joints:
        if j.mimic is not None and j.mimic.joint != _LEG_LENGTH:
            problems.append(f"joint {j.name}: mimics {j.mimic.joint}; DecARt mimic joints follow {_LEG_LENGTH} only")
    for name in ("hip_link", "thigh", "knee_link", "shin"):
        if name not in links:
            problems.append(f"missing link {name}")
    if problems:
        raise NotADecartLeg(
            f"{urdf.robot.name!r} is not a DecARt-like leg:\n" + "\n".join(f"  - {p}" for p in problems)
        )


# ---------------------------------------------------------------------------
# the knee range


def _stretched_value(joint: yourdfpy.Joint) -> float:
    """Angle [rad] of a joint in the stretched pose (leg_length = 0): a mimic joint sits at its offset."""
    return float(joint.mimic.offset or 0.0) if joint.mimic is not None else 0.0


def _mimic_value(joint: yourdfpy.Joint, leader_q: float) -> float:
    return float(joint.mimic.multiplier if joint.mimic.multiplier is not None else 1.0) * leader_q + float(
        joint.mimic.offset or 0.0
    )


def decart_reach(urdf: yourdfpy.URDF, leg_length: float) -> float:
    """Distance [m] from the ``hip_link`` origin (leg-pitch axis) to the ankle axes at a leg-length angle [rad]."""
    jm = urdf.joint_map
    T = (
        joint_motion(jm[_LEG_LENGTH], leg_length)
        @ joint_motion(jm[_KNEE_UPPER], _mimic_value(jm[_KNEE_UPPER], leg_length))
        @ joint_motion(jm[_KNEE_LOWER], _mimic_value(jm[_KNEE_LOWER], leg_length))
        @ origin(jm["ankle_roll"].origin)
    )
    return float(np.linalg.norm(T[:3, 3]))


def _serial_reach_terms(urdf: yourdfpy.URDF) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u, v, n): hip -> knee axis point, knee axis point -> ankle at knee = 0, knee axis, all in the thigh frame."""
    jm = urdf.joint_map
    T_knee = joint_motion(jm[_LEG_LENGTH], 0.0) @ joint_motion(jm[_KNEE_UPPER], _stretched_value(jm[_KNEE_UPPER]))
    T_ankle = joint_motion(jm[_KNEE_LOWER], _stretched_value(jm[_KNEE_LOWER])) @ origin(jm["ankle_roll"].origin)
    axis = np.asarray(jm[_KNEE_UPPER].axis if jm[_KNEE_UPPER].axis is not None else (1.0, 0.0, 0.0), dtype=float)
    R = T_knee[:3, :3]
    return T_knee[:3, 3], R @ T_ankle[:3, 3], R @ (axis / np.linalg.norm(axis))


def knee_range_for_reach(urdf: yourdfpy.URDF) -> tuple[float, float]:
    """The serial knee's (lower, upper) angles [rad] that reach the DecARt leg's hip-to-ankle distances.

    The DecARt leg's reach over its leg-length range is [d_min, d_max]. The
    serial leg's reach at knee angle q about axis n, with u (hip -> knee) and
    v (knee -> ankle) at q = 0, is ``r(q)² = |u|² + |v|² + 2 u·R(n, q) v =
    K + 2 ρ cos(q - φ)``; solving ``r(q) = d`` for both ends, in the DecARt
    knee's bending direction, gives the range. ``0`` (exactly) when the
    DecARt range contains the stretched pose; capped at π [rad] when d_min is
    shorter than the serial leg can fold.
    """
    jm = urdf.joint_map
    lo, hi = float(jm[_LEG_LENGTH].limit.lower), float(jm[_LEG_LENGTH].limit.upper)
    far = lo if abs(lo) >= abs(hi) else hi
    near = min(max(0.0, lo), hi)
    k = sum(_mimic_value(jm[n], 1.0) - _mimic_value(jm[n], 0.0) for n in (_KNEE_UPPER, _KNEE_LOWER))
    sign = 1.0 if k * far >= 0 else -1.0
    u, v, n = _serial_reach_terms(urdf)
    A = float(u @ v - (n @ u) * (n @ v))
    B = float(u @ np.cross(n, v))
    K = float(u @ u + v @ v + 2 * (n @ u) * (n @ v))
    rho, phi = math.hypot(A, B), math.atan2(B, A)

    def angle(d: float) -> float:
        if rho == 0.0:
            return 0.0
        c = min(1.0, max(-1.0, (d * d - K) / (2 * rho)))
        best = math.pi
        for q in (phi + math.acos(c), phi - math.acos(c)):
            q = math.remainder(q, 2 * math.pi)
            if 0.0 <= sign * q <= best:
                best = sign * q
        return best

    q_near = 0.0 if near == 0.0 else angle(decart_reach(urdf, near))
    q_far = angle(decart_reach(urdf, far))
    a, b = sign * q_near, sign * q_far
    return (min(a, b) + 0.0, max(a, b) + 0.0)


# ---------------------------------------------------------------------------
# the conversion


def _subtree(urdf: yourdfpy.URDF, link: str) -> list[str]:
    children: dict[str, list[yourdfpy.Joint]] = {}
    for j in urdf.robot.joints:
        children.setdefault(j.parent, []).append(j)
    out, stack = [], [link]
    while stack:
        name = stack.pop()
        out.append(name)
        stack.extend(j.child for j in reversed(children.get(name, [])))
    return out


def to_serial(urdf: yourdfpy.URDF) -> yourdfpy.URDF:
    """The DecARt-S twin of a DecARt-like leg (see the module docstring); the input is not modified.

    Raises:
        InvalidInput: the URDF's content is unusable (a joint loop, NaN/inf or non-positive masses,
            duplicate names...; :func:`~decart_kin.urdf.validate_urdf_model`), every problem named.
        NotADecartLeg: naming every joint, link or property a DecARt-like leg needs and this one lacks.
    """
    validate_urdf_model(urdf, f"URDF {urdf.robot.name!r}")
    _require_decart(urdf)
    robot = copy.deepcopy(urdf.robot)
    src = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    jm, lm = src.joint_map, src.link_map
    child_joint = {j.child: j for j in robot.joints}

    # Where every link goes: link -> (new link, T_new_link) in the stretched pose.
    keeper = {frame_link: new for new, (frame_link, _) in SERIAL_LINKS.items()}
    place: dict[str, tuple[str, np.ndarray]] = {
        "hip_link": ("thigh", np.eye(4)),
        "thigh": ("thigh", joint_motion(jm[_LEG_LENGTH], 0.0)),
        "knee_link": ("shin", np.eye(4)),
        "shin": ("shin", joint_motion(jm[_KNEE_LOWER], _stretched_value(jm[_KNEE_LOWER]))),
    }
    removed_joints = {_LEG_LENGTH, _KNEE_LOWER}
    dropped_geometry: set[str] = set()  # closed-chain links: visuals/collisions removed, mass kept

    def depth(link: str) -> int:
        n = 0
        while link in child_joint:
            link, n = child_joint[link].parent, n + 1
        return n

    closed = [j for j in robot.joints if j.mimic is not None and j.name not in (_KNEE_UPPER, _KNEE_LOWER)]
    for j in sorted(closed, key=lambda j: depth(j.child)):  # outer closed chains first
        if j.child in dropped_geometry:
            continue  # inside a closed chain merged already
        target, T_parent = place.get(j.parent, (j.parent, np.eye(4)))
        for name in _subtree(src, j.child):
            path, node = [], name
            while node != j.parent:
                path.append(child_joint[node])
                node = child_joint[node].parent
            T = T_parent
            for pj in reversed(path):
                T = T @ (joint_motion(pj, _stretched_value(pj)) if pj.type in _REVOLUTE else origin(pj.origin))
                removed_joints.add(pj.name)
            place[name] = (target, T)
            dropped_geometry.add(name)
    for link in robot.links:
        place.setdefault(link.name, (link.name, np.eye(4)))

    # Merged links, at the position of the link whose frame they keep.
    new_links: list[yourdfpy.Link] = []
    for link in robot.links:
        target = place[link.name][0]
        if link.name not in keeper and (target != link.name or target in keeper.values()):
            continue  # merged into another link (a renamed group takes the place of its frame link)
        members = [n for n, (t, _) in place.items() if t == target]
        if members == [link.name]:
            new_links.append(link)
            continue
        merged = yourdfpy.Link(name=target)
        merged.inertial = merge_inertials((place[n][1], lm[n].inertial) for n in members)
        for n in members:
            if n in dropped_geometry:
                continue
            T = place[n][1]
            for vis in lm[n].visuals:
                if not (vis.name or "").startswith(_GEAR_PREFIX):
                    vis.origin = T @ origin(vis.origin)
                    merged.visuals.append(vis)
            for col in lm[n].collisions:
                if not (col.name or "").startswith(_GEAR_PREFIX):
                    col.origin = T @ origin(col.origin)
                    merged.collisions.append(col)
        new_links.append(merged)

    # Joints: drop the locked and closed-chain ones, turn knee_upper into the knee, re-parent the rest.
    leg = jm[_LEG_LENGTH]
    lower, upper = knee_range_for_reach(src)
    new_joints: list[yourdfpy.Joint] = []
    for j in robot.joints:
        if j.name in removed_joints:
            continue
        parent, T_parent = place[j.parent]
        child = keeper.get(j.child, j.child)
        if j.name == _KNEE_UPPER:
            j = yourdfpy.Joint(
                name=KNEE_JOINT,
                type="revolute",
                parent=parent,
                child=place[j.child][0],
                origin=T_parent @ joint_motion(j, _stretched_value(j)),
                axis=np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=float),
                dynamics=copy.deepcopy(leg.dynamics),
                limit=yourdfpy.Limit(effort=leg.limit.effort, velocity=leg.limit.velocity, lower=lower, upper=upper),
            )
        else:
            j.parent, j.child, j.origin = parent, child, T_parent @ origin(j.origin)
            if j.type == "fixed":
                j.axis = None  # yourdfpy's parser fills in a default axis that fixed joints do not have
        new_joints.append(j)

    for link in new_links:
        if link.inertial is not None:
            link.inertial.origin = canonical(origin(link.inertial.origin))
        for item in (*link.visuals, *link.collisions):
            item.origin = canonical(origin(item.origin))
    for j in new_joints:
        j.origin = canonical(origin(j.origin))
    kept_names = {link.name for link in new_links}
    materials = [m for m in robot.materials if m.name is not None]
    out = yourdfpy.Robot(name=robot.name + SERIAL_SUFFIX, links=new_links, joints=new_joints, materials=materials)
    result = yourdfpy.URDF(robot=out, build_scene_graph=False, load_meshes=False)
    stray = [j.name for j in new_joints if j.parent not in kept_names or j.child not in kept_names]
    if stray:  # pragma: no cover - guards the bookkeeping above
        raise DecartError(f"internal error: joints {stray} refer to removed links")
    return result


# ---------------------------------------------------------------------------
# bytes in, bytes out


def _faithful_design(urdf: yourdfpy.URDF, data: bytes, source: str) -> Design | None:
    """The design recorded in ``data`` if the URDF is still exactly that design's (not edited since).

    None without a design comment, or when the body was edited. A comment that holds no valid,
    writable design (bad values, a top-level ``foo = 1``, an unsafe name) is refused: InvalidDesign.
    """
    if design_comment(data) is None:
        return None
    try:
        design = design_from_urdf(data)
    except InvalidDesign as exc:
        raise InvalidDesign(exc.problems, f"{source}: its decart-design comment") from None
    problems = check_name(design.name) + extras_problems(design.extra)
    if problems:
        raise InvalidDesign(problems, f"{source}: its decart-design comment")
    regenerated = parse_urdf(urdf_bytes(build_robot(design)), source="regenerated")
    return design if urdf_bytes(regenerated) == urdf_bytes(urdf) else None


def convert_serial_bytes(data: bytes | Path, source: str = "<urdf>") -> tuple[bytes, Design | None]:
    """Convert a DecARt URDF (bytes or a path) into DecARt-S URDF bytes.

    Returns:
        (the serial URDF, the design recorded in it). The design comment of the
        input is carried over only when the input is still exactly the URDF of
        that design; an edited URDF gives ``None`` (no stale record).
    """
    if isinstance(data, Path):
        data = read_limited(data, source)
    urdf = parse_urdf(data, source=source)
    design = _faithful_design(urdf, data, source)
    return urdf_bytes(to_serial(urdf), design), design
