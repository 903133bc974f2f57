"""Walking: an ALIP footstep planner feeding a whole-body inverse-dynamics QP, simulated in MuJoCo.

* :mod:`decart_kin.walk.config` -- what a run is asked (:class:`WalkConfig`) and what it found (:class:`WalkResult`);
* :mod:`decart_kin.walk.alip` -- the ALIP model, deadbeat foot placement, step timing, speed ramp, swing profile;
* :mod:`decart_kin.walk.wbc` -- the task-space inverse-dynamics QP (Pinocchio + proxsuite);
* :mod:`decart_kin.walk._simulate` -- the simulation loop, MuJoCo as the plant.

``decart_kin.walk._simulate`` is the *function* :func:`decart_kin.walk._simulate.simulate` (bound here
after its module is imported, so the name never means the module; its imports of MuJoCo and
Pinocchio are lazy). Import the module's other names with ``from decart_kin.walk._simulate import ...``.
"""

from __future__ import annotations

from ._simulate import simulate

__all__ = ["simulate"]
