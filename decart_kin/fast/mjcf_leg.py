"""A leg of an MJCF model with its closed loops (e.g. Cassie): loops, actuators, springs, a leg-only model.

* **Model and loops**: ``pinocchio.buildModelAndLegacyConstraintsFromMJCF`` gives the tree and one
  3D point constraint per ``<equality><connect>``. The joint kinematics follow MuJoCo's ``qpos``
  (the file's pose is ``referenceConfigurations["qpos0"]``); the joint ranges are taken from the file
  (``mujoco.MjSpec``), because Pinocchio 4.1 shifts the ranges of joints with a ``ref`` by ``-ref``.
* **Which joints stay free**: the leg joints, plus every joint on a loop that passes through a leg
  joint (Cassie's achilles rod (a ball joint), foot crank, plantar rod). They are *passive* unless an
  ``<actuator>`` drives them. Every other joint (the other leg, a loop outside the leg) is locked at the
  file's pose and its loops are dropped. Spring joints (``stiffness`` > 0) are locked at ``springref``
  with ``springs=rigid`` and free with their stiffness and damping with ``springs=compliant`` (then the
  leg also carries its ``rigid_twin``, the springs-locked leg the motor-side controller uses).
* **Leg-only model**: built here joint by joint (``buildReducedModel`` refuses this model in
  Pinocchio 4.1: "The index of the parent joint is not valid."); locked bodies are merged into their
  nearest free ancestor at the locked pose; armature is kept; the loop anchors become OP frames.
* **Actuator limits** from ``<actuator>``: torque = gear × ctrlrange (symmetric: the smaller of
  |ctrlrange|; ``forcerange`` when there is no ctrlrange), speed = motor no-load speed / gear with the
  speed in rpm in the actuator's ``user`` value (Agility's convention in the Cassie model; no ``user``:
  no speed limit). A missing range on an actuator of the leg is an error.
* **Neutral pose**: the file's pose (``qpos0``); a free 1-DoF joint outside its range there takes its
  value from the first keyframe that has it in range (else the nearest range end). Cassie's foot and
  foot crank sit at 0 in ``qpos0``, outside their [-140°, -30°] range; the foot takes −1.597 rad
  from keyframe ``home``. The loops are then closed by the passive joints (:mod:`~decart_kin.fast._geometry`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidModelFile
from ._leg_spec import LegSpec, LoopConstraint, guess_knee
from .model_file import check_inertias, check_mass_matrix, check_mjcf_bodies


def _ancestors(model, j: int) -> list[int]:
    out = []
    while j != 0:
        out.append(j)
        j = model.parents[j]
    return out


def _loop_path(model, j1: int, j2: int) -> set[int]:
    """Joints on the tree path between joints j1 and j2 (the loop a connect between their bodies closes)."""
    a1, a2 = _ancestors(model, j1), _ancestors(model, j2)
    return set(a1) ^ set(a2)


def _spec(path: Path, text: str):
    import mujoco

    try:
        return mujoco.MjSpec.from_string(text)
    except Exception as exc:  # noqa: BLE001 - mujoco raises plain ValueError/Exception on any XML problem
        raise InvalidModelFile(f"cannot parse MJCF {path.name!r}: {str(exc)[:300]}") from None


def _actuators(spec, deg: bool) -> dict[str, tuple[float, float, float, str]]:
    """Joint -> (torque limit [N·m], speed limit [rad/s], gear, actuator name) for joint actuators."""
    import mujoco

    out: dict[str, tuple[float, float, float, str]] = {}
    for a in spec.actuators:
        if a.trntype != mujoco.mjtTrn.mjTRN_JOINT:
            continue
        gear = float(a.gear[0])
        cr = np.asarray(a.ctrlrange, float)
        fr = np.asarray(a.forcerange, float)
        if np.any(cr != 0):
            effort = gear * min(abs(cr[0]), abs(cr[1]))
        elif np.any(fr != 0):
            effort = min(abs(fr[0]), abs(fr[1]))
        else:
            effort = math.nan
        user = list(a.userdata)
        speed = (float(user[0]) * 2 * math.pi / 60.0 / abs(gear)) if user and user[0] > 0 and gear else math.inf
        out[a.target] = (abs(effort), speed, gear, a.name or a.target)
    return out


def leg_from_mjcf(path: Path, text: str, foot_frame: str, hip_pitch_joint: str, leg_joints: Sequence[str],
                  knee_joint: str | None, springs: str = "rigid") -> LegSpec:
    """The :class:`LegSpec` of one leg of an MJCF model, loops kept (see the module docstring)."""
    import mujoco
    import pinocchio as pin

    name = path.name
    spec = _spec(path, text)
    check_mjcf_bodies(spec, name)
    try:
        full, cons = pin.buildModelAndLegacyConstraintsFromMJCF(str(path))
    except Exception as exc:  # noqa: BLE001 - Pinocchio raises RuntimeError/ValueError/IndexError
        raise InvalidModelFile(f"Pinocchio cannot load MJCF {name!r}: {str(exc)[:300]}") from None
    check_inertias(full, name)
    names = list(full.names)
    joints = names[1:]
    leg_joints = tuple(leg_joints)
    missing = [j for j in leg_joints if j not in joints]
    if missing:
        raise InvalidModelFile(f"{name}: leg joint(s) {', '.join(map(repr, missing))} not in the model; "
                               f"joints: {', '.join(joints)}")
    if len(set(leg_joints)) != len(leg_joints):
        raise InvalidModelFile(f"leg joints repeat a name: {', '.join(leg_joints)}")
    for role, jn in (("hip pitch joint", hip_pitch_joint), ("knee joint", knee_joint)):
        if jn is not None and jn not in leg_joints:
            raise InvalidModelFile(f"{role} {jn!r} must be one of the leg joints: {', '.join(leg_joints)}")
    knee = knee_joint if knee_joint is not None else guess_knee(leg_joints)
    sj = {j.name: j for j in spec.joints}
    kinds = {mujoco.mjtJoint.mjJNT_HINGE: "hinge", mujoco.mjtJoint.mjJNT_SLIDE: "slide",
             mujoco.mjtJoint.mjJNT_BALL: "ball", mujoco.mjtJoint.mjJNT_FREE: "free"}
    for jn in leg_joints:
        jm = full.joints[full.getJointId(jn)]
        if jm.nv != 1:
            kind = kinds.get(sj[jn].type, str(sj[jn].type)) if jn in sj else jm.shortname()
            raise InvalidModelFile(
                f"{name}: leg joint {jn!r} is a {kind} joint ({jm.nv} DoF); FAST needs 1-DoF (hinge or slide) "
                f"leg joints; multi-DoF joints may only sit on a loop, as passive joints")
    bodies = {f.name for f in full.frames if f.type == pin.BODY}
    if foot_frame not in bodies:
        raise InvalidModelFile(f"{name}: foot frame {foot_frame!r} is not a body of the model; bodies: "
                               f"{', '.join(sorted(bodies))}")
    deg = bool(spec.compiler.degree)
    acts = _actuators(spec, deg)
    q_file = next((np.array(e.data()) for e in full.referenceConfigurations if e.key() == "qpos0"),
                  np.array(pin.neutral(full)))
    stiff = {jn: float(sj[jn].stiffness[0]) for jn in joints if jn in sj and float(sj[jn].stiffness[0]) > 0}
    springref = {jn: float(sj[jn].springref) for jn in stiff}
    leg_ids = {full.getJointId(j) for j in leg_joints}
    keep = set(leg_ids)
    loops: list[tuple[int, Any]] = []
    for i, c in enumerate(cons):
        path_j = _loop_path(full, c.joint1_id, c.joint2_id)
        if path_j & leg_ids:
            keep |= path_j
            loops.append((i, c))
    locked_springs: list[str] = []
    q_lock = q_file.copy()
    for jn in stiff:
        jid = full.getJointId(jn)
        if jid in keep and springs == "rigid":
            keep.discard(jid)
            locked_springs.append(jn)
            q_lock[full.joints[jid].idx_q] = springref[jn]
        elif jid not in keep:
            q_lock[full.joints[jid].idx_q] = springref[jn]
    for role, jn in (("hip pitch joint", hip_pitch_joint), ("knee joint", knee)):
        if jn in locked_springs:
            raise InvalidModelFile(f"{name}: the {role} {jn!r} is a spring joint, locked by springs=rigid; "
                                   f"choices: springs=compliant or another {role}")
        if jn not in acts:
            raise InvalidModelFile(f"{name}: the {role} {jn!r} has no <actuator>; actuated joints: "
                                   f"{', '.join(acts) or 'none'}")
    for jid in sorted(keep):
        jn = names[jid]
        if jn in acts and not math.isfinite(acts[jn][0]):
            raise InvalidModelFile(f"{name}: actuator {acts[jn][3]!r} of joint {jn!r} has no ctrlrange nor "
                                   f"forcerange; FAST needs its torque limit (e.g. ctrlrange=\"-1 1\" with a gear)")
    model, anchors = _reduce(full, keep, q_lock, loops)
    kept = [(lc, an) for lc, an in zip(loops, anchors, strict=True)
            if model.frames[an[0]].parentJoint != model.frames[an[1]].parentJoint]  # else rigid: nothing to close
    loops, anchors = [lc for lc, _ in kept], [an for _, an in kept]
    # ranges from the file (Pinocchio shifts those of joints with a ref), limits from the actuators
    scale = math.pi / 180.0 if deg else 1.0
    passive: set[str] = set()
    gears: list[tuple[str, float]] = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        jn = model.names[j]
        if jm.nv == 1 and jn in sj:
            js = sj[jn]
            rng = np.asarray(js.range, float)
            limited = js.limited == mujoco.mjtLimited.mjLIMITED_TRUE or (
                js.limited == mujoco.mjtLimited.mjLIMITED_AUTO and rng[1] > rng[0])
            s = scale if js.type == mujoco.mjtJoint.mjJNT_HINGE else 1.0
            model.lowerPositionLimit[jm.idx_q] = rng[0] * s if limited else -math.inf
            model.upperPositionLimit[jm.idx_q] = rng[1] * s if limited else math.inf
        for k in range(jm.nv):
            model.effortLimit[jm.idx_v + k] = acts[jn][0] if jn in acts else 0.0
            model.velocityLimit[jm.idx_v + k] = acts[jn][1] if jn in acts else 0.0
        if jn in acts:
            gears.append((jn, acts[jn][2]))
        else:
            passive.add(jn)
    q_neutral = _restrict(full, model, q_lock)
    keyframes = [_restrict(full, model, np.array(e.data())) for e in full.referenceConfigurations
                 if e.key() != "qpos0"]
    lo_q, hi_q = model.lowerPositionLimit, model.upperPositionLimit
    for j in range(1, model.njoints):  # the file pose may leave a range (Cassie's foot at 0, range [-140, -30] deg)
        jm = model.joints[j]
        iq = jm.idx_q
        if jm.nq != 1 or lo_q[iq] <= q_neutral[iq] <= hi_q[iq]:
            continue
        alt = [k[iq] for k in keyframes if lo_q[iq] <= k[iq] <= hi_q[iq]]
        q_neutral[iq] = alt[0] if alt else min(max(q_neutral[iq], lo_q[iq]), hi_q[iq])
    free_springs = tuple((jn, k) for jn, k in stiff.items() if jn in model.names and springs == "compliant")
    twin = None
    if free_springs:  # the motor-side controller's model: the same leg with the springs locked
        twin = leg_from_mjcf(path, text, foot_frame, hip_pitch_joint, leg_joints, knee_joint, springs="rigid")
    leg = LegSpec(
        model, foot_frame, hip_pitch_joint, knee, name=path.stem, source=str(path),
        loops=tuple(LoopConstraint(f"{names[c.joint1_id]}~{names[c.joint2_id]}", fa, fb)
                    for (_, c), (fa, fb) in zip(loops, anchors, strict=True)),
        passive=frozenset(passive), stiffness=free_springs,
        spring_rest=tuple((jn, springref[jn]) for jn, _ in free_springs),
        spring_damping=tuple((jn, float(sj[jn].damping[0])) for jn, _ in free_springs), q_neutral=q_neutral,
        springs=springs if stiff else None, locked_joints=tuple(locked_springs), limit_source="actuator",
        gears=tuple(gears), rigid_twin=twin,
    )
    check_mass_matrix(model, q_neutral, leg.joint_names, name)
    return leg


def _restrict(full, model, q_full: np.ndarray) -> np.ndarray:
    """The configuration of ``model`` (a leg of ``full``) taken from ``q_full`` by joint name."""
    q = np.zeros(model.nq)
    for j in range(1, model.njoints):
        jm = model.joints[j]
        fj = full.joints[full.getJointId(model.names[j])]
        q[jm.idx_q:jm.idx_q + jm.nq] = q_full[fj.idx_q:fj.idx_q + fj.nq]
    return q


def _reduce(full, keep: set[int], q_lock: np.ndarray, loops):
    """The model with only the joints in ``keep`` free, the others locked at ``q_lock``; anchor frame ids."""
    import pinocchio as pin

    d = full.createData()
    pin.forwardKinematics(full, d, q_lock)
    model = pin.Model()
    model.name = full.name
    model.gravity = full.gravity
    new_id = {0: 0}

    def kept_ancestor(j: int) -> int:
        while j != 0 and j not in keep:
            j = full.parents[j]
        return j

    for j in range(1, full.njoints):
        if j in keep:
            a = kept_ancestor(full.parents[j])
            placement = d.oMi[a].inverse() * d.oMi[full.parents[j]] * full.jointPlacements[j]
            jm = full.joints[j]
            iq, iv = jm.idx_q, jm.idx_v
            nid = model.addJoint(new_id[a], jm, placement, full.names[j],
                                 np.array(full.effortLimit[iv:iv + jm.nv]),
                                 np.array(full.velocityLimit[iv:iv + jm.nv]),
                                 np.array(full.lowerPositionLimit[iq:iq + jm.nq]),
                                 np.array(full.upperPositionLimit[iq:iq + jm.nq]))
            new_id[j] = nid
            model.appendBodyToJoint(nid, full.inertias[j], pin.SE3.Identity())
            nv0 = model.joints[nid].idx_v
            model.armature[nv0:nv0 + jm.nv] = full.armature[iv:iv + jm.nv]
        else:
            a = kept_ancestor(j)
            if a != 0:
                model.appendBodyToJoint(new_id[a], full.inertias[j], d.oMi[a].inverse() * d.oMi[j])
    for f in full.frames:
        if f.type != pin.BODY:
            continue
        a = kept_ancestor(f.parentJoint)
        placement = d.oMi[a].inverse() * d.oMi[f.parentJoint] * f.placement
        model.addFrame(pin.Frame(f.name, new_id[a], placement, pin.BODY), False)
    anchors = []
    for i, c in loops:
        ids = []
        for side, jid, pl in (("a", c.joint1_id, c.joint1_placement), ("b", c.joint2_id, c.joint2_placement)):
            a = kept_ancestor(jid)
            placement = d.oMi[a].inverse() * d.oMi[jid] * pl
            ids.append(model.addFrame(pin.Frame(f"loop{i}_{side}", new_id[a], placement, pin.OP_FRAME), False))
        anchors.append(tuple(ids))
    return model, anchors
