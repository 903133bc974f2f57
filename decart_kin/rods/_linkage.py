"""The rod linkage as an object below the design: rod geometry, segment lengths, ranges and motor efforts.

:class:`RodLinkage` holds everything the solvers need and nothing else, so the
design (:mod:`decart_kin.design`) builds one and checks it without the rods ever
importing the design. Any object with a ``linkage`` attribute (a
:class:`~decart_kin.design.Design`, or a ``RodLinkage`` itself) can be passed to
the solvers (:class:`HasLinkage`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Protocol

from ..errors import InvalidDesign
from ._dimensions import RodGeometry
from ._geometry import LinkageCore
from ._validation import WorkingRange, check_linkage


@dataclass(frozen=True)
class RodLinkage:
    """The ankle rod linkage of one leg (SI units: m, rad, N·m).

    Attributes:
        geometry: the ``[rods]`` parameters.
        hip_link_length: l1 [m], leg-pitch axis to leg-length axis.
        thigh_length: l2 [m], thigh and shin.
        knee_link_length: l3 [m], between the two knee axes.
        leg_length_range: (lower, upper) of the leg-length joint [rad].
        ankle_roll_range: (lower, upper) of the ankle roll joint [rad].
        ankle_pitch_range: (lower, upper) of the ankle pitch joint [rad].
        motor_effort: peak torques [N·m] of ``ankle_motor_a`` and ``ankle_motor_b``.
    """

    geometry: RodGeometry
    hip_link_length: float
    thigh_length: float
    knee_link_length: float
    leg_length_range: tuple[float, float]
    ankle_roll_range: tuple[float, float]
    ankle_pitch_range: tuple[float, float]
    motor_effort: tuple[float, float]

    @property
    def linkage(self) -> RodLinkage:
        """The linkage itself (so a linkage can be passed wherever a design is)."""
        return self

    def working_range(self) -> WorkingRange:
        """Ranges [rad] the rods serve: the leg-length range, the ankle ranges the rods declare cut to the joints'."""
        g = self.geometry
        (rl, ru), (pl, pu) = self.ankle_roll_range, self.ankle_pitch_range
        return {
            "leg_length": self.leg_length_range,
            "ankle_roll": (max(rl, -g.ankle_roll_limit), min(ru, g.ankle_roll_limit)),
            "ankle_pitch": (max(pl, g.ankle_pitch_lower), min(pu, g.ankle_pitch_upper)),
        }

    @property
    def core(self) -> LinkageCore:
        """The precomputed geometry of this linkage (cached per linkage)."""
        return _core(self)

    def check(self, n_knee: int = 61, n_pitch: int = 41, n_roll: int = 13) -> list[str]:
        """Every problem of the linkage over the knee range and the ankle range the rods serve.

        Checks, on a grid (knee x pitch x roll, ends included): the pushrod loops close; each
        pushrod keeps a transmission margin of at least ``PUSHROD_MIN_MARGIN_RAD`` at both ends; the
        front and rear sets are never both within ``DEAD_CENTRE_LIMIT_RAD`` of a dead centre. Each
        message names the loop and the pose (leg_length, ankle_roll, ankle_pitch); empty when sound.
        """
        return check_linkage(self.core, self.working_range(), n_knee, n_pitch, n_roll)


@functools.lru_cache(maxsize=64)
def _core(linkage: RodLinkage) -> LinkageCore:
    return LinkageCore(linkage.geometry, linkage.hip_link_length, linkage.thigh_length, linkage.knee_link_length)


class HasLinkage(Protocol):
    """Anything that carries a rod linkage (a design, or a :class:`RodLinkage`)."""

    @property
    def linkage(self) -> RodLinkage | None:
        """The linkage, or None when there is none (a design without a ``[rods]`` section)."""
        ...


def linkage_of(source: HasLinkage) -> RodLinkage:
    """The linkage of a design (or a linkage); raises InvalidDesign when the design has no ``[rods]`` section."""
    linkage = source.linkage
    if linkage is None:
        raise InvalidDesign(["rods: this design has no [rods] section; see urdf/decart.toml for one"])
    return linkage
