"""A sole target of the explorer and what a pose change produced (plain values, no viser)."""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields
from typing import Literal

import numpy as np

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import Design
from decart_kin.errors import UnreachableTarget
from decart_kin.kinematics import FKResult, forward_kinematics, ik_single

#: What moved the leg.
PoseSource = Literal["init", "sliders", "gizmo", "joints", "design", "reset", "animation", "twin", "fast_replay"]


@dataclass(frozen=True)
class Target:
    """A sole target: x forward, y left, height below the hip-pitch axis [m]; roll, pitch, yaw [rad]."""

    x: float = 0.0
    y: float = 0.0
    height: float = 0.6
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    def solve(self, design: Design) -> tuple[float, ...]:
        """The closed-form IK solution, six actuated joints [rad] (raises UnreachableTarget)."""
        return ik_single(design, self.x, self.y, -self.height, self.roll, self.pitch, self.yaw)

    @classmethod
    def from_fk(cls, fk: FKResult) -> Target:
        """The sole target a pose reaches, from its forward kinematics (the sole's position and rpy)."""
        p, rpy = fk.position_m, fk.rpy_rad
        return cls(float(p[0]), float(p[1]), float(-p[2]), float(rpy[0]), float(rpy[1]), float(rpy[2]))

    def toward(self, other: Target, s: float) -> Target:
        """The target a fraction ``s`` of the way (each coordinate linearly) from this one to ``other``."""
        a, b = astuple(self), astuple(other)
        return Target(*(u + s * (v - u) for u, v in zip(a, b, strict=True)))

    def as_dict(self) -> dict[str, float]:
        """Field name -> value (for JSON)."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


def default_target(design: Design) -> Target:
    """The sole target of :func:`standing_pose`."""
    return standing_pose(design)[0]


def standing_pose(design: Design) -> tuple[Target, tuple[float, ...]]:
    """A comfortable standing pose, reachable for every design the Design tab accepts: (target, joints [rad]).

    The foot flat under the hip with the ankle at 80 % of the longest reach (at least a quarter of
    the way from the shortest reach to the longest). When the joint ranges leave no flat foot under
    the hip (a leg-pitch or ankle-pitch range without the angle it needs), the pose of the joint
    angles nearest zero in their ranges (the leg-length joint mid-range), or of every joint mid-range.

    Raises:
        UnreachableTarget: neither pose closes (no design the validation accepts does this; tested).
    """
    lo, hi = design.ankle_reach_m
    flat = Target(height=min(max(0.8 * hi, lo + 0.25 * (hi - lo)), hi) + design.l4)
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
        neutral = Target.from_fk(forward_kinematics(design, np.array(q)))
        try:
            return neutral, neutral.solve(design)
        except UnreachableTarget as exc:
            error = exc
    raise UnreachableTarget(f"no standing pose for this design: {error}")


@dataclass(frozen=True)
class PoseUpdate:
    """What a pose change produced (panels draw from it).

    Attributes:
        q: actuated joints [rad], ``ACTUATED_JOINTS`` order.
        reached: the sole pose the leg is at.
        requested: what was asked for.
        reachable: whether ``requested`` was reached.
        message: why not, when not reachable (or why a joint was clamped).
        source: what moved the leg.
        clamped: names of joints clamped to their range (joint mode).
    """

    q: tuple[float, ...]
    reached: Target
    requested: Target
    reachable: bool
    message: str
    source: PoseSource
    clamped: tuple[str, ...] = ()
