"""Walking: an ALIP footstep planner feeding a whole-body inverse-dynamics QP, simulated in MuJoCo.

* :mod:`decart_kin.walk.config` -- what a run is asked (:class:`WalkConfig`) and what it found (:class:`WalkResult`);
* :mod:`decart_kin.walk.alip` -- the ALIP model, deadbeat foot placement, step timing, speed ramp, swing profile;
* :mod:`decart_kin.walk.wbc` -- the task-space inverse-dynamics QP (Pinocchio + proxsuite);
* :mod:`decart_kin.walk.simulate` -- the simulation loop (:func:`simulate`), MuJoCo as the plant.
"""

from __future__ import annotations

from typing import Any

__all__ = ["simulate"]


def simulate(*args: Any, **kwargs: Any) -> Any:
    """Run one walking simulation (:func:`decart_kin.walk.simulate.simulate`, imported lazily)."""
    from .simulate import simulate as _simulate

    return _simulate(*args, **kwargs)
