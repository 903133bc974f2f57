"""Sole targets as a person sets them: a height below the hip, the standing pose, the reach boundary, ankle arcs.

A :class:`SoleTarget` gives the sole's place as x forward, y left and a *height* below the
hip-pitch axis [m] (what a slider shows), and its roll, pitch, yaw [rad]. The library's frame has z
up, so the sole is at z = -height: :attr:`SoleTarget.position_m` and :meth:`SoleTarget.from_pose`
are the one place where that sign flips. :func:`standing_pose` is the pose a new view starts from,
:func:`boundary_target` where a straight move toward an unreachable target stops, and
:func:`swing_arc` / :func:`serial_knee_arc` the paths the ankle takes when one motor turns.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields

import numpy as np
from numpy.typing import ArrayLike

from .conventions import ACTUATED_JOINTS
from .design import Design
from .errors import InvalidInput, UnreachableTarget
from .kinematics import FKResult, forward_kinematics, ik_single

__all__ = [
    "BOUNDARY_STEPS",
    "SWING_ARC_RAD",
    "SoleTarget",
    "boundary_target",
    "serial_knee_arc",
    "standing_pose",
    "swing_arc",
]

#: Bisection steps of :func:`boundary_target`: the stop is within 2**-14 of the way from the start.
BOUNDARY_STEPS = 14
#: The swing arc spans the pose's leg pitch this much either way [rad] (cut to the leg-pitch range).
SWING_ARC_RAD = 0.7


@dataclass(frozen=True)
class SoleTarget:
    """A sole target: x forward, y left, height below the hip-pitch axis [m]; roll, pitch, yaw [rad]."""

    x: float = 0.0
    y: float = 0.0
    height: float = 0.6
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    @property
    def xyz(self) -> tuple[float, float, float]:
        """The sole's position [m] in the hip frame (z up) as plain floats: (x, y, -height)."""
        return (self.x, self.y, -self.height)

    @property
    def position_m(self) -> np.ndarray:
        """(3,) the sole's position [m] in the hip frame (z up): (x, y, -height)."""
        return np.array(self.xyz)

    @property
    def rpy_rad(self) -> np.ndarray:
        """(3,) the sole's roll, pitch, yaw [rad]."""
        return np.array([self.roll, self.pitch, self.yaw])

    @classmethod
    def from_pose(cls, position_m: ArrayLike, rpy_rad: ArrayLike) -> SoleTarget:
        """The target of a sole at ``position_m`` (3,) [m] (z up) with orientation ``rpy_rad`` (3,) [rad]."""
        p, r = np.asarray(position_m, float).reshape(3), np.asarray(rpy_rad, float).reshape(3)
        return cls(float(p[0]), float(p[1]), float(-p[2]), float(r[0]), float(r[1]), float(r[2]))

    @classmethod
    def from_fk(cls, fk: FKResult) -> SoleTarget:
        """The sole target a pose reaches, from its forward kinematics (the sole's position and rpy)."""
        return cls.from_pose(fk.position_m, fk.rpy_rad)

    def solve(self, design: Design) -> tuple[float, ...]:
        """The closed-form IK solution, six actuated joints [rad] (raises UnreachableTarget)."""
        return ik_single(design, *self.xyz, self.roll, self.pitch, self.yaw)

    def toward(self, other: SoleTarget, s: float) -> SoleTarget:
        """The target a fraction ``s`` of the way (each coordinate linearly) from this one to ``other``."""
        a, b = astuple(self), astuple(other)
        return type(self)(*(u + s * (v - u) for u, v in zip(a, b, strict=True)))

    def as_dict(self) -> dict[str, float]:
        """Field name -> value (for JSON)."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


def standing_pose(design: Design) -> tuple[SoleTarget, tuple[float, ...]]:
    """A comfortable standing pose, reachable for every design the validation accepts: (target, joints [rad]).

    The foot flat under the hip with the ankle at 80 % of the longest reach (at least a quarter of
    the way from the shortest reach to the longest). When the joint ranges leave no flat foot under
    the hip (a leg-pitch or ankle-pitch range without the angle it needs), the pose of the joint
    angles nearest zero in their ranges (the leg-length joint mid-range), or of every joint mid-range.

    Raises:
        UnreachableTarget: neither pose closes (no design the validation accepts does this; tested).
    """
    lo, hi = design.ankle_reach_m
    flat = SoleTarget(height=min(max(0.8 * hi, lo + 0.25 * (hi - lo)), hi) + design.l4)
    try:
        return flat, flat.solve(design)
    except UnreachableTarget:
        pass
    ranges = [design.joints[n] for n in ACTUATED_JOINTS]
    nearest_zero = [min(max(0.0, r.lower), r.upper) for r in ranges]
    nearest_zero[ACTUATED_JOINTS.index("leg_length")] = 0.5 * (design.joints["leg_length"].lower
                                                                + design.joints["leg_length"].upper)
    mid = [0.5 * (r.lower + r.upper) for r in ranges]  # when that lands on a singular pose (leg pitch at 90 deg)
    error: UnreachableTarget | None = None
    for q in (nearest_zero, mid):
        neutral = SoleTarget.from_fk(forward_kinematics(design, np.array(q)))
        try:
            return neutral, neutral.solve(design)
        except UnreachableTarget as exc:
            error = exc
    raise UnreachableTarget(f"no standing pose for this design: {error}")


def boundary_target(design: Design, start: SoleTarget, goal: SoleTarget,
                    steps: int = BOUNDARY_STEPS) -> tuple[SoleTarget, tuple[float, ...]]:
    """The last reachable target on the straight way from ``start`` to ``goal``, and its joints [rad] (bisection).

    ``start`` should be reachable; when it is not (the design changed under it), the way starts
    from :func:`standing_pose`. Each of the ``steps`` halvings keeps the reachable half: the result
    is reachable, and within ``2**-steps`` of the way past it lies an unreachable target (when
    ``goal`` is unreachable).
    """
    try:
        best_q = start.solve(design)
    except UnreachableTarget:
        start, best_q = standing_pose(design)
    best, lo, hi = start, 0.0, 1.0
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        t = start.toward(goal, mid)
        try:
            best_q, best, lo = t.solve(design), t, mid
        except UnreachableTarget:
            hi = mid
    return best, best_q


def swing_arc(design: Design, q: ArrayLike, n: int = 40, span_rad: float = SWING_ARC_RAD) -> np.ndarray:
    """(n, 3) the ankle's arc [m] about the hip-pitch axis at the leg length of ``q``, in the hip_roll_link frame.

    Only the leg-pitch motor turns: the ankle stays ``design.leg_length(q[leg_length])`` from the axis.
    The arc spans ``span_rad`` either side of the pose's leg pitch, cut to the leg-pitch range.
    """
    qa = np.asarray(q, float).reshape(-1)
    if qa.shape != (len(ACTUATED_JOINTS),) or not np.all(np.isfinite(qa)):
        raise InvalidInput(f"q: expected {len(ACTUATED_JOINTS)} finite joint angles [rad], got {qa.tolist()!r}")
    if n < 2:
        raise InvalidInput(f"n={n}: at least 2 points")
    r = design.joints["leg_pitch"]
    la = design.leg_length(float(qa[ACTUATED_JOINTS.index("leg_length")]))
    p = float(qa[ACTUATED_JOINTS.index("leg_pitch")])
    th = np.linspace(max(r.lower, p - span_rad), min(r.upper, p + span_rad), n)
    return -la * np.stack([np.sin(th), np.zeros_like(th), np.cos(th)], -1)  # Ry(th) (0, 0, -la)


def serial_knee_arc(upper_m: ArrayLike, lower_m: ArrayLike, lo: float, hi: float, n: int = 40) -> np.ndarray:
    """(n, 3) DecARt-S's ankle path [m] while only its knee turns from ``lo`` to ``hi`` [rad], in its thigh frame.

    ``upper_m`` is the knee axis in the thigh frame, ``lower_m`` the ankle in the shin frame at knee 0
    (:class:`~decart_kin.serial.SerialGeometry`): the path is ``upper + Ry(k) lower``, an arc about the knee.
    """
    u, w = np.asarray(upper_m, float), np.asarray(lower_m, float)
    k = np.linspace(lo, hi, n)
    c, s = np.cos(k), np.sin(k)
    x = u[0] + c * w[0] + s * w[2]
    z = u[2] - s * w[0] + c * w[2]
    return np.stack([x, np.zeros_like(x), z], -1)
