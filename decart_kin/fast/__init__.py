"""FAST, the Fastest Achievable Swing Time of a fixed-base leg (DECART.md §6).

A cubic-spline swing (OCS2-style) of length L between the leg tilted 30° back and forward is tracked
by a task-space inverse-dynamics QP (Pinocchio + proxsuite) with torque and velocity limits, and the
commanded torques are integrated with the full dynamics. FAST is the shortest passing duration.

Public API::

    from decart_kin.fast import FastParams, FastResult, LegSpec, fast_for_design, fast_for_urdf
"""

from ._controller import QPProblem, QPSolution, TaskSpaceQP
from ._geometry import SwingGeometry, swing_geometry
from ._leg import leg_for_design, leg_from_urdf
from ._leg_spec import ActuatorLimit, LegSpec, LoopConstraint
from ._params import AnkleLimits, FastParams, Springs, StartFoot
from ._result import FastResult, FastStatus, Limiting, LimitKind, ModelInfo, Trajectory
from ._search import fast_for_design, fast_for_leg, fast_for_urdf, first_non_monotone, scan
from ._simulate import Cancel, Saturation, SaturationKind, TrialResult, TrialRunner, run_trial
from ._swing import CubicSwing

__all__ = [
    "ActuatorLimit",
    "AnkleLimits",
    "Cancel",
    "CubicSwing",
    "FastParams",
    "FastResult",
    "FastStatus",
    "LegSpec",
    "LimitKind",
    "Limiting",
    "LoopConstraint",
    "ModelInfo",
    "SaturationKind",
    "Springs",
    "StartFoot",
    "Trajectory",
    "QPProblem",
    "QPSolution",
    "Saturation",
    "SwingGeometry",
    "TaskSpaceQP",
    "TrialResult",
    "TrialRunner",
    "fast_for_design",
    "fast_for_leg",
    "fast_for_urdf",
    "first_non_monotone",
    "leg_for_design",
    "leg_from_urdf",
    "run_trial",
    "scan",
    "swing_geometry",
]
