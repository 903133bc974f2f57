"""What the motors let the foot do at a pose: velocity ellipsoid, force polytope, and the pull along the leg axis.

For one pose of DecARt (its six actuated joints, :data:`~decart_kin.conventions.ACTUATED_JOINTS`;
the knee joints mimic ``leg_length``) or of DecARt-S (its serial joints,
:data:`~decart_kin.conventions.SERIAL_ACTUATED_JOINTS`), with ``J`` the (3, 6) Jacobian of the
foot point's position with respect to those joints (Pinocchio's frame Jacobian on the
generated URDF, built with ``mimic=True`` for DecARt, in the ``hip_mount`` frame):

* **velocity ellipsoid**: the foot velocities ``v = J q̇`` for joint speeds with
  ``‖diag(q̇_max)⁻¹ q̇‖ ≤ 1``; its semi-axes are the singular values of ``J diag(q̇_max)``
  [m/s] along its left singular vectors.
* **force polytope**: the foot forces ``f`` [N] the motors can hold, ``|Jᵀ f| ≤ τ_max``
  joint by joint (a static balance; gravity left out). Its vertices come from
  :class:`scipy.spatial.HalfspaceIntersection` (qhull) with ``f = 0`` inside. Where ``J``
  loses rank (the leg fully stretched) the set is unbounded along the lost direction; it is
  then cut by a box of ``FORCE_CAP_N`` and marked ``capped``.
* **the leg axis** ``n``: the unit vector from the hip-pitch axis to the ankle. The joint
  torques that hold a unit force along ``n`` (``axial_torque_per_n``, N·m/N) and along the
  sagittal tangent ``t`` (``tangential_torque_per_n``) show the decoupling: for DecARt the
  axial load loads the leg-length motor alone and the tangential load none of it; for
  DecARt-S the tangential load also loads the knee.

Limits: each joint's effort [N·m] and velocity [rad/s] from its ``<limit>`` in the URDF,
i.e. its motor's (:data:`~decart_kin.conventions.JOINT_MOTOR`). The ankle joints are
driven by the ankle motors through the rods (:mod:`decart_kin.rods`), taken here 1:1; at
the default point (the ankle, on the ankle axes) they do not move the point at all.
"""

from __future__ import annotations

import functools
import math
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .conventions import ACTUATED_JOINTS, ANKLE_FRAME, SOLE_FRAME
from .design import Design
from .errors import InvalidInput
from .polytope import MAX_SLABS, slab_polytope
from .rotations import cross

Leg = Literal["decart", "serial"]
Point = Literal["ankle", "sole"]
LEGS: tuple[Leg, ...] = ("decart", "serial")
POINTS: tuple[Point, ...] = ("ankle", "sole")
#: Box [N] that cuts an unbounded force polytope (the stretched leg): ~9x the weight of a 35 kg robot.
FORCE_CAP_N = 3000.0
_RANK_TOL = 1e-9  #: a column of J shorter than this [m/rad] moves nothing
_ACTIVE_TOL = 1e-7  #: relative slack for "this limit is active at this vertex"
_LIMIT_TOL = 1e-9  #: [rad] slack on the joint ranges


@dataclass(frozen=True)
class VelocityEllipsoid:
    """Foot velocities the joint speed limits allow, as an ellipsoid about zero.

    Attributes:
        semi_axes_mps: (3,) semi-axis lengths [m/s], largest first (singular values of ``J diag(q̇_max)``).
        axes: (3, 3) unit directions of the semi-axes, as columns, ``hip_mount`` frame.
    """

    semi_axes_mps: np.ndarray
    axes: np.ndarray

    def contains(self, v_mps: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """(...,) True where the velocities ``v_mps`` (..., 3) [m/s] lie in the ellipsoid (flat axes excluded)."""
        v = np.asarray(v_mps, dtype=float)
        c = v @ self.axes  # (..., 3) coordinates along the axes
        s = self.semi_axes_mps
        flat = s <= _RANK_TOL * max(float(s[0]), 1.0)
        r2 = np.where(flat, 0.0, (c / np.where(flat, 1.0, s)) ** 2).sum(-1)
        off = np.where(flat, np.abs(c), 0.0).max(-1)
        return (r2 <= 1.0 + tol) & (off <= tol)


@dataclass(frozen=True)
class ForcePolytope:
    """Foot forces the joint torque limits can hold: ``A f ≤ b``.

    Attributes:
        vertices_n: (V, 3) vertices [N], ``hip_mount`` frame.
        faces: (F, 3) vertex indices of the hull's triangles (outward normals).
        halfspaces: (H, 4) rows ``(a, -b)`` of ``a·f - b ≤ 0``: two per moving joint (``±J_iᵀ f ≤ τ_i``),
            then six cap rows when ``capped``.
        joint_of_halfspace: (H,) index of the joint of each row (-1 for a cap row).
        capped: True when the joint limits leave the set unbounded and the ``FORCE_CAP_N`` box closes it.
    """

    vertices_n: np.ndarray
    faces: np.ndarray
    halfspaces: np.ndarray
    joint_of_halfspace: np.ndarray
    capped: bool

    def slack(self, f_n: np.ndarray) -> np.ndarray:
        """(..., H) ``b - a·f`` of every row (≥ 0 inside) for forces ``f_n`` (..., 3) [N]."""
        f = np.asarray(f_n, dtype=float)
        return -(f @ self.halfspaces[:, :3].T + self.halfspaces[:, 3])

    def contains(self, f_n: np.ndarray, tol: float = 1e-7) -> np.ndarray:
        """(...,) True where the forces lie in the polytope (``tol`` relative to each row's bound)."""
        b = -self.halfspaces[:, 3]
        return np.all(self.slack(f_n) >= -tol * np.maximum(b, 1.0), axis=-1)


@dataclass(frozen=True)
class FootNumbers:
    """What the explorer's capability table reads at one pose: :class:`Capability` without the force polytope.

    The fields mean what :class:`Capability`'s fields of the same names mean, computed by the same code, so the
    table's numbers are those of :func:`capability` (without its qhull call).
    """

    leg: Leg
    point: Point
    q: np.ndarray
    point_m: np.ndarray
    jacobian: np.ndarray
    velocity: VelocityEllipsoid
    leg_axis: np.ndarray
    tangent: np.ndarray
    axial_torque_per_n: np.ndarray
    tangential_torque_per_n: np.ndarray
    max_axial_force_n: float
    axial_limited_by: str
    length_motor_axis_angle_rad: float


@dataclass(frozen=True)
class Capability(FootNumbers):
    """Velocity and force capability of the foot point at one pose.

    Attributes:
        leg: ``"decart"`` or ``"serial"`` (DecARt-S).
        point: ``"ankle"`` (on the ankle axes) or ``"sole"``.
        joints: joint names, in the order of ``q`` and of J's columns.
        q: (6,) the pose [rad].
        point_m: (3,) the foot point [m], ``hip_mount`` frame.
        jacobian: (3, 6) d(point) / d(q) [m/rad].
        speed_limits_radps: (6,) joint speed limits [rad/s].
        torque_limits_nm: (6,) joint torque limits [N·m].
        velocity: the velocity ellipsoid.
        force: the force polytope.
        leg_axis: (3,) unit vector from the hip-pitch axis to the ankle.
        tangent: (3,) unit vector perpendicular to the leg axis in the leg's swing plane (forward-ish).
        axial_torque_per_n: (6,) joint torques [N·m/N] holding a unit foot force along ``leg_axis``.
        tangential_torque_per_n: (6,) joint torques [N·m/N] holding a unit foot force along ``tangent``.
        max_axial_force_n: largest force [N] along the leg axis the torque limits hold (``inf`` if unbounded).
        axial_limited_by: the joint whose torque limit sets ``max_axial_force_n`` (``""`` if unbounded).
        length_motor_axis_angle_rad: angle [rad] between the foot velocity of the leg-length motor (DecARt) or
            the knee (DecARt-S) and the leg axis: 0 means that motor only lengthens the leg.
    """

    joints: tuple[str, ...]
    speed_limits_radps: np.ndarray
    torque_limits_nm: np.ndarray
    force: ForcePolytope


# ---------------------------------------------------------------------------
# model access


def _model(design: Design, leg: Leg):  # -> pinocchio.Model
    if leg == "decart":
        from .models import pinocchio_model

        return pinocchio_model(design)
    from .models import serial_pinocchio_model

    return serial_pinocchio_model(design)


@dataclass(frozen=True, eq=False)
class _Kernel:
    """A leg's Pinocchio model with what every call needs: frame ids, limits, a Data per thread."""

    model: Any
    frames: Mapping[str, int]
    lower: np.ndarray
    upper: np.ndarray
    speed: np.ndarray
    torque: np.ndarray
    local: threading.local = field(default_factory=threading.local)

    def data(self) -> Any:
        """This thread's Pinocchio Data of the model (scratch space: never shared between threads)."""
        d = getattr(self.local, "data", None)
        if d is None:
            d = self.local.data = self.model.createData()
        return d


def _frozen(a: Any) -> np.ndarray:
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=32)
def _kernel(design: Design, leg: Leg) -> _Kernel:
    m = _model(design, leg)
    return _Kernel(model=m, frames={f: m.getFrameId(f) for f in (ANKLE_FRAME, SOLE_FRAME)},
                   lower=_frozen(m.lowerPositionLimit), upper=_frozen(m.upperPositionLimit),
                   speed=_frozen(m.velocityLimit), torque=_frozen(m.effortLimit))


def leg_joints(leg: Leg) -> tuple[str, ...]:
    """The joint names of ``leg`` in the order of its q vectors."""
    if leg == "decart":
        return tuple(ACTUATED_JOINTS)
    from .conventions import SERIAL_ACTUATED_JOINTS

    return tuple(SERIAL_ACTUATED_JOINTS)


def joint_limits(design: Design, leg: Leg) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(lower [rad], upper [rad], speed [rad/s], torque [N·m]), each (6,), from the leg's URDF via Pinocchio."""
    k = _kernel(design, leg)
    return k.lower.copy(), k.upper.copy(), k.speed.copy(), k.torque.copy()


def _check(design: Design, leg: str, point: str, q) -> np.ndarray:
    if leg not in LEGS:
        raise InvalidInput(f"leg: {leg!r} is not one of {', '.join(LEGS)}")
    if point not in POINTS:
        raise InvalidInput(f"point: {point!r} is not one of {', '.join(POINTS)}")
    arr = np.asarray(q, dtype=float)
    if arr.shape != (6,):
        raise InvalidInput(f"q: expected 6 joint angles [rad], got shape {arr.shape}")
    names = leg_joints(leg)
    kern = _kernel(design, leg)
    lo, hi = kern.lower, kern.upper
    if np.all(np.isfinite(arr)) and np.all(arr >= lo - _LIMIT_TOL) and np.all(arr <= hi + _LIMIT_TOL):
        return arr
    for k, name in enumerate(names):
        v = arr[k]
        if not math.isfinite(v) or not (lo[k] - _LIMIT_TOL <= v <= hi[k] + _LIMIT_TOL):
            raise InvalidInput(f"q[{name}]: {v!r} rad is out of range; valid range [{lo[k]:.4g}, {hi[k]:.4g}] rad")
    return arr


def point_jacobian(design: Design, q, *, leg: Leg = "decart", point: Point = "ankle") -> tuple[np.ndarray, np.ndarray]:
    """(position [m] (3,), Jacobian [m/rad] (3, 6)) of the foot point at pose ``q`` (6,) [rad].

    Pinocchio's frame Jacobian (``LOCAL_WORLD_ALIGNED``: the point's velocity in ``hip_mount``);
    for DecARt on the model built with ``mimic=True``, so its columns are the actuated joints and
    the knee joints move with ``leg_length``.
    """
    qa = _check(design, leg, point, q)
    p, J, _ = _jacobian(design, qa, leg, point)
    return p, J


def _jacobian(design: Design, q: np.ndarray, leg: Leg, point: Point) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(point [m], J (3, 6) [m/rad], ankle [m]) by Pinocchio, no input checks."""
    import pinocchio as pin

    kern = _kernel(design, leg)
    model, data = kern.model, kern.data()
    fid = kern.frames[ANKLE_FRAME if point == "ankle" else SOLE_FRAME]
    J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
    pin.updateFramePlacements(model, data)
    ankle = data.oMf[kern.frames[ANKLE_FRAME]].translation
    return np.array(data.oMf[fid].translation), np.array(J[:3, :]), np.array(ankle)


# ---------------------------------------------------------------------------
# the two sets


def velocity_ellipsoid(jacobian: np.ndarray, speed_limits_radps: np.ndarray) -> VelocityEllipsoid:
    """The velocity ellipsoid of ``J`` (3, n) [m/rad] under joint speed limits (n,) [rad/s]."""
    J = np.asarray(jacobian, dtype=float)
    D = np.asarray(speed_limits_radps, dtype=float)
    U, S, _ = np.linalg.svd(J * D[None, :])
    if np.linalg.det(U) < 0:  # a right-handed frame for drawing; the axes' signs carry no meaning
        U[:, 2] = -U[:, 2]
    return VelocityEllipsoid(semi_axes_mps=S, axes=U)


def force_polytope(jacobian: np.ndarray, torque_limits_nm: np.ndarray, cap_n: float = FORCE_CAP_N) -> ForcePolytope:
    """The force polytope ``|Jᵀ f| ≤ τ_max`` of ``J`` (3, n) [m/rad] and torque limits (n,) [N·m].

    Vertices and faces by :func:`decart_kin.polytope.slab_polytope` (plain floats) for 3 to
    ``MAX_SLABS`` moving joints; when the set is capped, has more joints, or the plain-float faces do not
    close, by :class:`scipy.spatial.HalfspaceIntersection` from the interior point ``f = 0`` and
    :class:`scipy.spatial.ConvexHull`. Joints whose column is zero (they cannot push the point) add no row.
    When the rows leave the set unbounded (J loses rank) or reach beyond ``cap_n`` [N], a box of half-width
    ``cap_n`` closes it and ``capped`` is True.
    """
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    J = np.asarray(jacobian, dtype=float)
    tau = np.asarray(torque_limits_nm, dtype=float)
    if J.ndim != 2 or J.shape[0] != 3 or tau.shape != (J.shape[1],):
        raise InvalidInput(f"force_polytope: expected J (3, n) and torque limits (n,), got {J.shape} and {tau.shape}")
    bad = np.flatnonzero(~(np.isfinite(tau) & (tau > 0.0)))
    if len(bad) or not np.all(np.isfinite(J)):
        which = f"torque_limits_nm[{int(bad[0])}] = {float(tau[bad[0]])!r}" if len(bad) else "J has a non-finite entry"
        raise InvalidInput(f"force_polytope: {which}; torque limits must be finite and > 0 N·m")
    keep = np.linalg.norm(J, axis=0) > _RANK_TOL
    cols = J[:, keep].T  # (m, 3) the moving joints' columns
    owner = np.repeat(np.flatnonzero(keep), 2)
    rows = np.empty((2 * len(cols), 4))
    rows[0::2, :3], rows[1::2, :3] = cols, -cols
    rows[:, 3] = -np.repeat(tau[keep], 2)
    if 3 <= len(cols) <= MAX_SLABS:  # the common case, in plain floats; qhull below when capped or undecided
        slabs = slab_polytope([(c[0], c[1], c[2]) for c in cols.tolist()], tau[keep].tolist())
        if slabs is not None and max(max(abs(x) for x in v) for v in slabs[0]) <= cap_n:
            return ForcePolytope(vertices_n=np.array(slabs[0]), faces=np.array(slabs[1], dtype=np.int64).reshape(-1, 3),
                                 halfspaces=rows, joint_of_halfspace=owner, capped=False)
    bounded = len(cols) >= 3 and np.linalg.svd(cols, compute_uv=False)[2] > _RANK_TOL * float(np.abs(cols).max())
    pts = HalfspaceIntersection(rows, np.zeros(3)).intersections if bounded else None
    capped = pts is None or bool(np.abs(pts).max() > cap_n)
    if pts is None or capped:  # (pts is None spelled out so the type checker sees pts set below)
        box = np.hstack([np.vstack([np.eye(3), -np.eye(3)]), np.full((6, 1), -cap_n)])
        rows = np.vstack([rows, box])
        owner = np.r_[owner, np.full(6, -1)]
        pts = HalfspaceIntersection(rows, np.zeros(3)).intersections
    hull = ConvexHull(pts)  # degenerate vertices (more than three active rows) come out several times
    verts = pts[hull.vertices]
    remap = np.full(len(pts), -1, dtype=np.int64)
    remap[hull.vertices] = np.arange(len(hull.vertices))
    faces = remap[hull.simplices]
    # orient every triangle outward (qhull's simplices are not consistently wound)
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    inward = np.einsum("ij,ij->i", cross(b - a, c - a), a - verts.mean(0)) < 0
    faces[inward] = faces[inward][:, [0, 2, 1]]
    return ForcePolytope(vertices_n=verts, faces=faces, halfspaces=rows, joint_of_halfspace=owner, capped=capped)


def active_rows(poly: ForcePolytope, f_n: np.ndarray) -> np.ndarray:
    """(H,) True for the rows of ``poly`` that hold with equality at the force ``f_n`` (3,) [N]."""
    b = -poly.halfspaces[:, 3]
    return np.abs(poly.slack(f_n)) <= _ACTIVE_TOL * np.maximum(b, 1.0)


# ---------------------------------------------------------------------------
# the whole picture at a pose


def _leg_axis(ankle_m: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n, t): unit hip-pitch-axis-to-ankle vector and swing-plane tangent, from the ankle [m] and hip joints."""
    n = ankle_m / np.linalg.norm(ankle_m)
    # the swing plane holds n and is normal to the leg-pitch axis (the hip's y after yaw and roll)
    c0, s0, c1, s1 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    y_pitch = np.array([-s0 * c1, c0 * c1, s1])  # Rz(yaw) Rx(roll) e_y
    t = np.cross(y_pitch, n)  # forward when the leg hangs down
    return n, t / np.linalg.norm(t)


def foot_numbers(design: Design, q, *, leg: Leg = "decart", point: Point = "ankle") -> FootNumbers:
    """The numbers of :func:`capability` at pose ``q`` (6,) [rad] but the force polytope (no qhull call).

    Same arguments and errors as :func:`capability`; what the explorer's table shows at every pose.
    """
    qa = _check(design, leg, point, q)
    return _numbers(design, qa, leg, point)


def _numbers(design: Design, qa: np.ndarray, leg: Leg, point: Point) -> FootNumbers:
    p, J, ankle = _jacobian(design, qa, leg, point)
    kern = _kernel(design, leg)
    tau_max = kern.torque
    n, t = _leg_axis(ankle, qa)
    axial = J.T @ n
    tangential = J.T @ t
    loads = np.abs(axial)
    moving = loads > _RANK_TOL
    if moving.any():
        per_joint = np.where(moving, tau_max / np.where(moving, loads, 1.0), np.inf)
        k = int(np.argmin(per_joint))
        max_axial, limited = float(per_joint[k]), leg_joints(leg)[k]
    else:  # no joint feels an axial load: the fully stretched leg (singular), at the ankle
        max_axial, limited = math.inf, ""
    length_col = J[:, 3]
    norm = float(np.linalg.norm(length_col))
    along, across = abs(float(length_col @ n)), float(np.linalg.norm(np.cross(length_col, n)))
    angle = math.atan2(across, along) if norm > _RANK_TOL else 0.0  # atan2: exact near 0, unlike acos
    return FootNumbers(
        leg=leg, point=point, q=qa.copy(), point_m=p, jacobian=J,
        velocity=velocity_ellipsoid(J, kern.speed),
        leg_axis=n, tangent=t, axial_torque_per_n=axial, tangential_torque_per_n=tangential,
        max_axial_force_n=max_axial, axial_limited_by=limited, length_motor_axis_angle_rad=angle,
    )


def capability(design: Design, q, *, leg: Leg = "decart", point: Point = "ankle") -> Capability:
    """The foot's velocity ellipsoid, force polytope and leg-axis loads at pose ``q`` (6,) [rad].

    Args:
        design: the leg design (DecARt-S is built from it, :mod:`decart_kin.serial`).
        q: six joint angles [rad] in the order of :func:`leg_joints` (``ACTUATED_JOINTS`` for DecARt).
        leg: ``"decart"`` or ``"serial"``.
        point: ``"ankle"`` (default; on the leg axis) or ``"sole"``.

    Raises:
        InvalidInput: a bad ``leg``/``point``, or a joint angle outside its range (named, with the range).
    """
    qa = _check(design, leg, point, q)
    f = _numbers(design, qa, leg, point)
    _, _, qd_max, tau_max = joint_limits(design, leg)
    return Capability(
        leg=leg,
        point=point,
        joints=leg_joints(leg),
        q=f.q,
        point_m=f.point_m,
        jacobian=f.jacobian,
        speed_limits_radps=qd_max,
        torque_limits_nm=tau_max,
        velocity=f.velocity,
        force=force_polytope(f.jacobian, tau_max),
        leg_axis=f.leg_axis,
        tangent=f.tangent,
        axial_torque_per_n=f.axial_torque_per_n,
        tangential_torque_per_n=f.tangential_torque_per_n,
        max_axial_force_n=f.max_axial_force_n,
        axial_limited_by=f.axial_limited_by,
        length_motor_axis_angle_rad=f.length_motor_axis_angle_rad,
    )
