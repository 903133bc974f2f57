"""Closed-form inverse and forward kinematics of the DecARt leg (batch-first numpy).

Targets are the sole frame's position ``position_m`` (..., 3) [m] in the
``hip_mount`` frame (origin on the hip-pitch axis; a foot below the hip has
``z = -height``) and its orientation ``rpy_rad`` (..., 3) = (roll, pitch, yaw)
[rad] with ``R = Rz(yaw) Rx(roll) Ry(pitch)``. Joint arrays are (..., 6) in
:data:`~decart_kin.conventions.ACTUATED_JOINTS` order [rad].

Two forms (DECART.md §3):

``"exact"`` (default)
    Reaches the target pose exactly (FK confirms to ~1e-15). The ankle target
    follows from the sole target; the leg length fixes the leg-length joint;
    the leg-axis direction fixes the hip up to a turn about that axis, and that
    turn is chosen (one trigonometric equation, two roots) so that the ankle's
    roll axis is perpendicular to the foot's pitch axis, which a roll-then-pitch
    ankle requires. Of the two roots the one with |ankle_roll| < 90 deg is
    taken (the other turns the hip by about 180 deg and flips the ankle).
    Then hip yaw, roll, pitch and the ankle angles follow.
``"published"``
    Equations (1)-(7) exactly as printed: exact only in special poses (no
    simultaneous roll and pitch, no yaw, foot parallel to the leg); how far it
    is off is measured in ``docs/ik_published_error.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ._ik_targets import (
    as_batch,
    distance_error,
    first_unreachable,
    joint_range_error,
    orientation_error,
    targets,
)
from .conventions import ACTUATED_JOINTS, MIMIC_JOINTS
from .design import Design
from .errors import InvalidInput, UnreachableTarget
from .rotations import rot_x, rot_y, rot_z, rpy_from_rotation

#: The IK forms: the exact closed form, or the paper's equations as printed.
Form = Literal["exact", "published"]
FORMS: tuple[Form, ...] = ("exact", "published")
#: What to do with an unreachable target: raise, or flag it in ``IKResult.reachable``.
OnUnreachable = Literal["raise", "mask"]

__all__ = [
    "FORMS",
    "FKResult",
    "Form",
    "IKResult",
    "OnUnreachable",
    "first_unreachable",
    "forward_kinematics",
    "ik_single",
    "inverse_kinematics",
    "joint_dict",
]
_LIMIT_TOL = 1e-12  # [rad] slack on joint limits for rounding


@dataclass(frozen=True)
class IKResult:
    """Joint angles for a batch of targets.

    Attributes:
        q: (..., 6) actuated joint angles [rad], ``ACTUATED_JOINTS`` order.
        reachable: (...,) True where the target is reachable within the joint ranges.
        form: ``"exact"`` or ``"published"``.
    """

    q: np.ndarray
    reachable: np.ndarray
    form: Form


@dataclass(frozen=True)
class FKResult:
    """Sole pose for a batch of joint vectors.

    Attributes:
        position_m: (..., 3) sole position in ``hip_mount`` [m].
        rotation: (..., 3, 3) sole orientation in ``hip_mount``.
        rpy_rad: (..., 3) (roll, pitch, yaw) [rad] of ``rotation`` (``Rz Rx Ry``).
        ankle_m: (..., 3) ankle (roll/pitch axes) position [m].
    """

    position_m: np.ndarray
    rotation: np.ndarray
    rpy_rad: np.ndarray
    ankle_m: np.ndarray


def joint_dict(q: np.ndarray | list[float]) -> dict[str, float]:
    """URDF joint name -> angle [rad] for one pose, actuated and mimic joints."""
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape != (6,):
        raise InvalidInput(f"q: expected 6 joint angles, got shape {np.shape(q)}")
    out = {n: float(v) for n, v in zip(ACTUATED_JOINTS, q, strict=True)}
    for name, (leader, k) in MIMIC_JOINTS.items():
        out[name] = k * out[leader]
    return out


# ---------------------------------------------------------------------------
# forward kinematics


def forward_kinematics(design: Design, q) -> FKResult:
    """Sole and ankle pose of joint vectors ``q`` (..., 6) [rad] (analytic, no Pinocchio)."""
    q = as_batch("q", q, 6)
    j0, j1, j2, j3, j4, j5 = (q[..., i] for i in range(6))
    R_hip = rot_z(j0) @ rot_x(j1) @ rot_y(j2)
    La = design.l1 + design.l3 + 2.0 * design.l2 * np.cos(j3)
    ankle = -La[..., None] * R_hip[..., :, 2]
    R = R_hip @ rot_y(-j3) @ rot_x(j4) @ rot_y(j5)
    sole = ankle - design.l4 * R[..., :, 2]
    return FKResult(position_m=sole, rotation=R, rpy_rad=rpy_from_rotation(R), ankle_m=ankle)


# ---------------------------------------------------------------------------
# inverse kinematics


def _limits(design: Design) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([design.joints[j].lower for j in ACTUATED_JOINTS])
    hi = np.array([design.joints[j].upper for j in ACTUATED_JOINTS])
    return lo, hi


class _Ops:
    """The elementary functions the exact IK needs, for one backend (numpy arrays or floats)."""

    def __init__(self, mod, where, clip, cos_sin):
        self.sqrt, self.acos = mod.sqrt, mod.acos if mod is math else mod.arccos
        self.cos_sin = cos_sin
        self.atan2 = mod.atan2 if mod is math else mod.arctan2
        self.asin = mod.asin if mod is math else mod.arcsin
        self.hypot, self.where, self.clip = mod.hypot, where, clip


def _np_cos_sin(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cos and sin through the half-angle tangent: one ``tan`` (~5x cheaper than sin + cos here), same accuracy."""
    t = np.tan(0.5 * a)
    t2 = t * t
    k = 1.0 / (1.0 + t2)
    return (1.0 - t2) * k, 2.0 * t * k


_NP = _Ops(np, np.where, np.clip, _np_cos_sin)
_MATH = _Ops(
    math,
    lambda c, a, b: a if c else b,
    lambda v, lo, hi: lo if v < lo else (hi if v > hi else v),
    lambda a: (math.cos(a), math.sin(a)),
)


def _exact_core(design: Design, x, y, z, roll, pitch, yaw, o: _Ops):
    """Exact IK on components (numpy arrays or floats): returns (j0..j5, ok, ankle distance [m])."""
    l1, l2, l3, l4 = design.l1, design.l2, design.l3, design.l4
    (cr, sr), (cp, sp), (cy, sy) = o.cos_sin(roll), o.cos_sin(pitch), o.cos_sin(yaw)
    # target frame columns tx, ty, tz of Rz(yaw) Rx(roll) Ry(pitch)
    a1 = sr * sp
    tx0, tx1, tx2 = cy * cp - sy * a1, sy * cp + cy * a1, -cr * sp
    ty0, ty1, ty2 = -sy * cr, cy * cr, sr
    a1 = -sr * cp
    tz0, tz1, tz2 = cy * sp - sy * a1, sy * sp + cy * a1, cr * cp
    # the ankle lies l4 above the sole along the foot's z axis
    px, py, pz = x + l4 * tz0, y + l4 * tz1, z + l4 * tz2
    La = o.sqrt(px * px + py * py + pz * pz)
    c3 = (La - l1 - l3) / (2.0 * l2)
    ok = (c3 <= 1.0 + 1e-12) & (c3 >= -1.0) & (La > 1e-9)
    c3 = o.clip(c3, -1.0, 1.0)
    s3 = -o.sqrt(1.0 - c3 * c3)  # leg_length <= 0: the knee bends forward
    j3 = -o.acos(c3)
    inv = 1.0 / o.where(La > 1e-9, La, 1.0)
    nx, ny, nz = -px * inv, -py * inv, -pz * inv  # leg axis = hip z axis
    rho = o.sqrt(ny * ny + nz * nz)
    irho = 1.0 / o.where(rho > 1e-12, rho, 1.0)
    c1, s1 = nz * irho, -ny * irho
    # u, w: x and y axes of a hip frame whose z axis is n; the real hip frame is it turned by gamma about n
    u0, u1, u2 = rho, s1 * nx, -c1 * nx
    A = c3 * (ty0 * u0 + ty1 * u1 + ty2 * u2)
    B = c3 * (ty1 * c1 + ty2 * s1)  # A cos(gamma) + B sin(gamma) = Cc: ankle roll axis _|_ foot pitch axis
    Cc = -s3 * (ty0 * nx + ty1 * ny + ty2 * nz)
    r = o.hypot(A, B)
    ir = 1.0 / o.where(r > 1e-15, r, 1.0)
    cd = Cc * ir
    ok = ok & (cd <= 1.0 + 1e-12) & (cd >= -1.0 - 1e-12) & (r > 1e-15)
    cd = o.clip(cd, -1.0, 1.0)
    sd = o.sqrt(1.0 - cd * cd)
    cf, sf = A * ir, B * ir
    # Two roots gamma = phi -+ delta. The ankle roll turns the hip's y axis Y onto the foot's y axis
    # about the roll axis, so Y . ty = cos(ankle_roll): keep the root with |ankle_roll| < 90 deg.
    cga, sga = cf * cd - sf * sd, sf * cd + cf * sd
    cgb, sgb = cf * cd + sf * sd, sf * cd - cf * sd
    aw = ty1 * c1 + ty2 * s1  # w . ty; (u . ty) is A / c3
    au = ty0 * u0 + ty1 * u1 + ty2 * u2
    pick = cga * aw - sga * au >= cgb * aw - sgb * au
    cg, sg = o.where(pick, cga, cgb), o.where(pick, sga, sgb)
    X0, X1, X2 = cg * u0, cg * u1 + sg * c1, cg * u2 + sg * s1
    Y0, Y1, Y2 = -sg * u0, -sg * u1 + cg * c1, -sg * u2 + cg * s1
    j0 = o.atan2(-Y0, Y1)
    j1 = o.asin(o.clip(Y2, -1.0, 1.0))
    j2 = o.atan2(-X2, nz)
    b0, b1, b2 = c3 * X0 + s3 * nx, c3 * X1 + s3 * ny, c3 * X2 + s3 * nz  # ankle roll axis
    z0, z1, z2 = -s3 * X0 + c3 * nx, -s3 * X1 + c3 * ny, -s3 * X2 + c3 * nz  # shin z axis
    j4 = o.atan2(z0 * ty0 + z1 * ty1 + z2 * ty2, Y0 * ty0 + Y1 * ty1 + Y2 * ty2)
    j5 = o.atan2(b0 * tz0 + b1 * tz1 + b2 * tz2, b0 * tx0 + b1 * tx1 + b2 * tx2)
    return (j0, j1, j2, j3, j4, j5), ok, La


_CHUNK = 16384  # targets per work item: a chunk's temporaries stay in cache
_POOL = None


def _pool():
    global _POOL
    if _POOL is None:
        import os
        from concurrent.futures import ThreadPoolExecutor

        _POOL = ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1)), thread_name_prefix="decart-ik")
    return _POOL


def _chunked(core, design: Design, p: np.ndarray, rpy: np.ndarray, clip: bool = True):
    """Run an IK core on (..., 3) targets in cache-sized chunks over a thread pool (numpy releases the GIL).

    The limit check and clipping happen per chunk, in cache. Returns
    (q (..., 6) (clipped to the limits if ``clip``), reach_ok (...,), in_limits (...,), ankle distance (...,) [m]).
    """
    shape = p.shape[:-1]
    pf, rf = p.reshape(-1, 3), rpy.reshape(-1, 3)
    n = pf.shape[0]
    lo, hi = _limits(design)
    q = np.empty((n, 6))
    ok = np.empty(n, dtype=bool)
    inl = np.empty(n, dtype=bool)
    La = np.empty(n)

    def run(s: slice) -> None:
        ps, rs = pf[s], rf[s]
        js, ok_s, la_s = core(design, ps[:, 0], ps[:, 1], ps[:, 2], rs[:, 0], rs[:, 1], rs[:, 2], _NP)
        qs = q[s]
        in_s = np.ones(ok_s.shape, dtype=bool)
        for k in range(6):
            j = js[k]
            in_s &= (j >= lo[k] - _LIMIT_TOL) & (j <= hi[k] + _LIMIT_TOL)
            if clip:
                np.clip(j, lo[k], hi[k], out=qs[:, k])
            else:
                qs[:, k] = j
        ok[s], inl[s], La[s] = ok_s, in_s, la_s

    slices = [slice(i, min(i + _CHUNK, n)) for i in range(0, n, _CHUNK)]
    if len(slices) > 2:
        list(_pool().map(run, slices))
    else:
        for s in slices:
            run(s)
    return q.reshape(*shape, 6), ok.reshape(shape), inl.reshape(shape), La.reshape(shape)


def _published_core(design: Design, x, y, z, roll, pitch, psi, o: _Ops):
    """Equations (1)-(7) exactly as printed, on components (h = -z is the sole's depth below the hip)."""
    l1, l2, l3, l4 = design.l1, design.l2, design.l3, design.l4
    h = -z
    cpsi, spsi = o.cos_sin(psi)
    xr = x * cpsi - y * spsi  # (7)
    yr = y * cpsi + x * spsi
    hs = o.where(h > 0, h, 1.0)
    j1 = o.atan2(yr, hs)  # (2) atan(y_r / h), h > 0
    j2 = o.atan2(-xr, hs)  # (3) atan(-x_r / h)
    c1, _ = o.cos_sin(j1)
    c2, _ = o.cos_sin(j2)
    L = hs / (c1 * c2)
    arg = (L - l1 - l3 - l4) / (2.0 * l2)
    ok = (h > 0) & (arg <= 1.0 + 1e-12) & (arg >= -1.0)
    j3 = -o.acos(o.clip(arg, -1.0, 1.0))  # (4)
    return (psi + 0.0 * x, j1, j2, j3, roll - j1, pitch - j2 - j3), ok, L - l4  # (1), (5), (6)


def inverse_kinematics(
    design: Design,
    position_m,
    rpy_rad=None,
    *,
    form: Form = "exact",
    on_unreachable: OnUnreachable = "raise",
    clip: bool = True,
) -> IKResult:
    """Joint angles that put the sole at ``position_m`` (..., 3) [m] with orientation ``rpy_rad`` (..., 3) [rad].

    ``rpy_rad`` defaults to a flat foot facing forward. With ``on_unreachable="raise"``
    (default) a target out of reach or needing a joint outside its range raises
    :class:`UnreachableTarget` naming the first such target and the reachable range;
    with ``"mask"`` the result's ``reachable`` flags them (their ``q`` is clipped to the joint
    ranges unless ``clip=False``; never NaN).
    """
    if form not in FORMS:
        raise InvalidInput(f"form: {form!r} is not one of {', '.join(FORMS)}")
    if on_unreachable not in ("raise", "mask"):
        raise InvalidInput(f"on_unreachable: {on_unreachable!r} is not one of raise, mask")
    p, rpy = targets(position_m, rpy_rad)
    core = _exact_core if form == "exact" else _published_core
    q, reach_ok, in_limits, La = _chunked(core, design, p, rpy, clip)
    reachable = reach_ok & in_limits
    if on_unreachable == "raise" and not reachable.all():
        raise _unreachable_error(design, p, rpy, core, reachable)
    q.setflags(write=False)
    return IKResult(q=q, reachable=reachable, form=form)


def _unreachable_error(
    design: Design, p: np.ndarray, rpy: np.ndarray, core: Any, reachable: np.ndarray
) -> UnreachableTarget:
    lo, hi = _limits(design)
    idx, count, target = first_unreachable(p, rpy, reachable)
    pt, rt = p[idx], rpy[idx]
    js, reach_ok, la = core(design, *(float(v) for v in pt), *(float(v) for v in rt), _MATH)
    qi = np.array(js, dtype=float)
    shortest, longest = design.ankle_reach_m
    if not reach_ok:
        if not (shortest - 1e-12 <= la <= longest + 1e-12):
            return distance_error(target, la, (shortest, longest), design.l4, "the leg", idx, count)
        return orientation_error(target, f"at a leg length of {la:.4f} m", idx, count)
    for k, name in enumerate(ACTUATED_JOINTS):
        if not (lo[k] - _LIMIT_TOL <= qi[k] <= hi[k] + _LIMIT_TOL):
            note = (
                f"; the leg reaches {shortest:.4f} to {longest:.4f} m from the hip-pitch axis to the ankle"
                if name == "leg_length"
                else ""
            )
            return joint_range_error(target, name, qi[k], lo[k], hi[k], idx, count, note)
    return UnreachableTarget(f"{target} is out of reach", index=idx, count=count)  # pragma: no cover


# ---------------------------------------------------------------------------
# single-pose fast path (plain floats through the same _exact_core)


def ik_single(
    design: Design,
    x: float,
    y: float,
    z: float,
    roll: float = 0.0,
    pitch: float = 0.0,
    yaw: float = 0.0,
) -> tuple[float, float, float, float, float, float]:
    """Exact IK of one target with plain floats (a few µs; the same code as the batch form).

    Raises UnreachableTarget exactly like :func:`inverse_kinematics`.
    """
    x, y, z, roll, pitch, yaw = float(x), float(y), float(z), float(roll), float(pitch), float(yaw)
    if not math.isfinite(x + y + z + roll + pitch + yaw):
        inverse_kinematics(design, [x, y, z], [roll, pitch, yaw])  # raises with the full message
    q, ok, _ = _exact_core(design, x, y, z, roll, pitch, yaw, _MATH)
    if ok:
        for k, j in enumerate(ACTUATED_JOINTS):
            r = design.joints[j]
            if not (r.lower - _LIMIT_TOL <= q[k] <= r.upper + _LIMIT_TOL):
                break
        else:
            return q
    inverse_kinematics(design, [x, y, z], [roll, pitch, yaw])  # raises with the full message
    raise AssertionError("unreachable")  # pragma: no cover
