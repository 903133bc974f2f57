"""Input to a running walk: what a live caller (the explorer's Walk tab) changes while it walks.

:func:`decart_kin.walk._simulate` polls its ``live`` callable with the simulated time at every
control step; a returned :class:`LiveInput` applies at once.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InvalidInput
from .config import SPEED_RANGE_MPS, Push


@dataclass(frozen=True)
class LiveInput:
    """A change to a running walk.

    Attributes:
        speed_mps: a new commanded speed [m/s], reached through the gait's speed ramp (None: unchanged).
        push: a push that starts now (its ``at_s`` is ignored) and lasts its ``duration_s`` (None: none).
        stop: end the run now, as "stopped by the user" (not a fall).
    """

    speed_mps: float | None = None
    push: Push | None = None
    stop: bool = False

    def __post_init__(self) -> None:
        lo, hi = SPEED_RANGE_MPS
        if self.speed_mps is not None and not lo <= float(self.speed_mps) <= hi:
            raise InvalidInput(f"live speed: {self.speed_mps!r} is out of range; expected {lo:g} to {hi:g} m/s")
