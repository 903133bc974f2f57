"""What a pose change produced (plain values, no viser); the sole target is :class:`decart_kin.sole.SoleTarget`.

The explorer calls it ``Target``; the height <-> z sign flip, the standing pose and the reach boundary
are the library's (:mod:`decart_kin.sole`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from decart_kin.design import Design
from decart_kin.sole import SoleTarget as Target
from decart_kin.sole import standing_pose

#: What moved the leg.
PoseSource = Literal["init", "sliders", "gizmo", "joints", "design", "reset", "animation", "twin", "fast_replay"]


def default_target(design: Design) -> Target:
    """The sole target of :func:`decart_kin.sole.standing_pose`."""
    return standing_pose(design)[0]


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
