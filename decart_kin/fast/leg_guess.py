"""First guesses of the leg arguments of a model file (foot frame, hip pitch, leg joints, knee), for a form.

``decart fast --urdf`` needs the leg named; a person adding a robot in the explorer starts from these
guesses and corrects them. The rules, by joint and body names (case-insensitive):

* side: ``left`` if any joint name has it (``left``, ``l_``), else none;
* hip pitch: the first 1-DoF joint of that side whose name has ``hip`` and ``pitch``, else ``leg_pitch``,
  else the first 1-DoF joint;
* knee: the first of that side with ``knee``, else ``leg_length``, else the joint after the hip pitch;
* foot frame: a body below the hip pitch on that side whose name has ``foot`` (else ``ankle``, ``sole``),
  one that ends with the word (``_link`` aside) first, then the deepest; else the deepest body below it;
* leg joints: the 1-DoF joints on the tree path from the root to the foot frame (MJCF: loop branches are
  added by the loader itself).

The file is read with the same checks as FAST's loader (size, no DTD/entities, no ``<include>``) and
only its names and tree are used; nothing is guaranteed: FAST itself still checks everything.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

from ..errors import InvalidModelFile


@dataclass(frozen=True)
class LegGuess:
    """Guessed leg arguments and the names a person can choose from.

    Attributes:
        foot_frame, hip_pitch_joint, knee_joint: the guesses ('' when none).
        leg_joints: the guessed leg joints (chain order).
        joints: every 1-DoF joint of the model. bodies: every body (link) name.
    """

    foot_frame: str
    hip_pitch_joint: str
    leg_joints: tuple[str, ...]
    knee_joint: str
    joints: tuple[str, ...]
    bodies: tuple[str, ...]


def _model(path: Path):
    from ._leg_spec import pinocchio_module
    from .model_file import read_model_file

    pin = pinocchio_module()
    p, data, kind = read_model_file(path)
    try:
        if kind == "mjcf":
            return pin.buildModelFromMJCF(str(p))
        return pin.buildModelFromXML(data.decode("utf-8"), mimic=True)
    except (RuntimeError, ValueError, IndexError, UnicodeDecodeError) as exc:
        raise InvalidModelFile(f"cannot load {p.name!r} with Pinocchio: {str(exc)[:300]}") from None


def _side(name: str) -> bool:
    n = name.lower()
    return "left" in n or n.startswith("l_") or "_l_" in n


def guess_leg(path: str | Path) -> LegGuess:
    """The :class:`LegGuess` of a URDF or MJCF file (InvalidModelFile when it cannot be read)."""
    import pinocchio as pin

    m = _model(Path(path))
    one = [m.names[j] for j in range(1, m.njoints) if m.joints[j].nv == 1 and "Mimic" not in m.joints[j].shortname()]
    sided = [j for j in one if _side(j)] or one
    low = {j: j.lower() for j in one}

    def first(cands: list[str], *words: str) -> str:
        return next((j for j in cands if all(w in low[j] for w in words)), "")

    hip = first(sided, "hip", "pitch") or first(one, "leg_pitch") or (one[0] if one else "")
    hip_id = m.getJointId(hip) if hip else 0
    below = set()
    for j in range(1, m.njoints):
        a = j
        while a not in (0, hip_id):
            a = m.parents[a]
        if hip_id and a == hip_id:
            below.add(j)
    knee = first([j for j in sided if m.getJointId(j) in below], "knee") or first(one, "leg_length")
    if not knee:
        knee = next((j for j in one if m.getJointId(j) in below and j != hip), "")
    bodies = [f for f in m.frames if f.type == pin.BODY]
    under = [f for f in bodies if f.parentJoint in below]
    foot = ""
    for word in ("foot", "ankle", "sole"):
        hits = [f for f in under if word in f.name.lower() and (_side(f.name) or not any(_side(j) for j in one))]
        hits = hits or [f for f in under if word in f.name.lower()]
        if hits:  # a name that ends with the word first (Cassie: left-foot, not left-foot-crank), then the deepest
            foot = max(hits, key=functools.partial(_rank, m, word)).name
            break
    if not foot and under:
        foot = max(under, key=lambda f: _depth(m, f.parentJoint)).name
    leg: list[str] = []
    if foot:
        j = m.frames[m.getFrameId(foot, pin.BODY)].parentJoint
        while j != 0:
            if m.names[j] in low:
                leg.append(m.names[j])
            j = m.parents[j]
        leg.reverse()
    return LegGuess(foot, hip, tuple(leg), knee, tuple(one), tuple(dict.fromkeys(f.name for f in bodies)))


def _rank(model, word: str, frame) -> tuple[bool, int]:
    return frame.name.lower().removesuffix("_link").endswith(word), _depth(model, frame.parentJoint)


def _depth(model, j: int) -> int:
    d = 0
    while j != 0:
        j = model.parents[j]
        d += 1
    return d
