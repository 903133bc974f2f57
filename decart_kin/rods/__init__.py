"""The closed-chain ankle rod linkage: inverse, forward, Jacobian, loads (batch-first numpy).

This module is the package's public face. The parts are private modules: ``_dimensions`` (the
design's ``[rods]`` section, :class:`RodGeometry`), ``_results`` (typed results, rod names),
``_inputs`` (input checks), ``_geometry`` (the closed-form loop), ``_statics`` (loads), ``_solve``
(inverse solvers), ``_forward`` (forward solve), ``_validation`` (loop closure and dead centres),
``_linkage`` (:class:`RodLinkage`, the object the design builds).

Geometry (``docs/rods.md`` has the figure; parameters in :class:`RodGeometry`).
Each ankle motor drives one channel, channel ``a`` in the plane y = +w, ``b`` in y = -w:

1. **thigh rods** (hip link -> knee link): the motor's double crank (two arms, front and
   rear, about 90 degrees apart) and an equal idler on the knee link form two
   parallelograms with the thigh, because the knee link only translates relative to
   the hip link (DECART.md §2). The idler turns exactly with the motor.
2. **knee rods** (knee link): a second quartered pair couples that idler to a lever
   coaxial with the lower knee axis, which therefore also turns exactly with the motor.
3. **pushrod** (shin -> foot): one rod per channel from that lever down the shin to a
   ball joint on the foot, ahead of the ankle. The two pushrods at y = +/-w make a
   2-RSU parallel ankle: their sum pitches the foot, their difference rolls it.

Every front/rear pair is a parallelogram that closes at any angle; only the pushrod
loop has a shape: it closes in closed form (a circle meets a sphere: one equation
``a cos(alpha) + b sin(alpha) = c``) in the inverse direction; the forward direction
(two lever angles -> roll and pitch) is two coupled equations, solved by Newton.

Frames and units: every end point is in the **hip_link** frame (moves with the leg
pitch; origin on the leg-pitch axis; x forward, y left, z up) [m]. Angles [rad]. A
motor angle is the turn of its crank about +y from the reference pose (leg stretched,
ankle roll = pitch = 0), where both motor angles are 0. Since every pair turns 1:1,
``motor = lever angle on the shin - leg_length - lever angle at the reference``.

Static model for load shares: every rod is an axial spring of the same stiffness k.
A front/rear pair carries its channel's torque T in the stiffness-weighted
least-squares way: rod i with signed moment arm s_i takes force -s_i T / sum(s^2)
and the torque share s_i^2 / sum(s^2) (the minimum-strain-energy, i.e. k-weighted
pseudo-inverse, solution); the rod with the larger share is *active*. With arms
90 degrees apart, s_front^2 + s_rear^2 = r^2 at any pose, so the pair is as stiff in
every pose and the two rods are never at a dead centre together. The two pushrods
are statically determinate: their forces follow from the ankle torque alone.
"""

from __future__ import annotations

from ._dimensions import RodGeometry
from ._forward import forward_rods
from ._geometry import LinkageCore, wrap_angle
from ._linkage import HasLinkage, RodLinkage, linkage_of
from ._results import (
    DEAD_CENTRE_LIMIT_RAD,
    MOTOR_NAMES,
    N_RODS,
    PUSHROD_MIN_MARGIN_RAD,
    RESIDUAL_TOL_M,
    ROD_NAMES,
    ROD_SETS,
    ROD_STAGES,
    PairStage,
    RodForward,
    RodJacobian,
    RodSet,
    RodStage,
    RodState,
)
from ._solve import check_rods, inverse_motor_angles, linkage_core, rod_jacobian, solve_rods, working_range
from ._validation import WorkingRange

__all__ = [
    "DEAD_CENTRE_LIMIT_RAD",
    "MOTOR_NAMES",
    "N_RODS",
    "PUSHROD_MIN_MARGIN_RAD",
    "RESIDUAL_TOL_M",
    "ROD_NAMES",
    "ROD_SETS",
    "ROD_STAGES",
    "HasLinkage",
    "LinkageCore",
    "PairStage",
    "RodForward",
    "RodGeometry",
    "RodJacobian",
    "RodLinkage",
    "RodSet",
    "RodStage",
    "RodState",
    "WorkingRange",
    "check_rods",
    "forward_rods",
    "inverse_motor_angles",
    "linkage_core",
    "linkage_of",
    "rod_jacobian",
    "solve_rods",
    "working_range",
    "wrap_angle",
]
