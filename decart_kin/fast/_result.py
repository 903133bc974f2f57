"""Typed FAST results: the estimate (:class:`FastResult`) and its parts, JSON only in ``to_dict()``.

Every part is a frozen dataclass; string kinds are ``Literal`` types. ``to_dict()`` gives the CLI's
JSON object (no NaN: a non-finite float becomes null), with the same keys as before the parts were
typed (``limiting.all``, ``model.*``, ``trajectory.*``), plus the closed-loop keys of issue 14.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from ._leg_spec import ActuatorLimit
from ._params import FastParams
from ._simulate import Saturation, TrialResult

#: Outcome of a FAST search.
FastStatus = Literal["ok", "at_lower_bound", "no_passing_duration", "work_limit"]
#: What limited the fastest failing trial (``none``: the controller's tracking error alone).
LimitKind = Literal["torque", "velocity", "motor_torque", "motor_velocity", "none"]


def finite(obj: Any) -> Any:
    """``obj`` with every non-finite float replaced by None (recursively through dicts, lists, tuples)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    return obj


@dataclass(frozen=True)
class Limiting:
    """The limit that made the fastest failing trial fail (or, without one, the FAST trial's).

    Attributes:
        kind: what saturated; ``none`` when no limit did (the tracking error of the controller alone).
        joint: the joint (or ankle motor) that saturated, None for ``none``.
        first_s, last_s: first and last time it was saturated in that trial [s].
        steps: control steps it was saturated.
        trial_duration_s: duration of the trial the saturation comes from [s].
        trial: which trial that is (``fastest failing trial``, ``FAST trial`` or an explanation).
        saturations: every saturation of that trial, most steps first (JSON key ``all``).
        rod_set: with ``ankle_limits=rods`` and an ankle motor saturated: the rod set carrying the load.
    """

    kind: LimitKind
    joint: str | None
    first_s: float | None
    last_s: float | None
    steps: int
    trial_duration_s: float | None
    trial: str
    saturations: tuple[Saturation, ...] = ()
    rod_set: str | None = None

    @staticmethod
    def of(trial: TrialResult | None, fallback: TrialResult | None) -> Limiting:
        """The top saturation of ``trial`` (the fastest failing one), else of ``fallback`` (the FAST trial)."""
        for t, role in ((trial, "fastest failing trial"), (fallback, "FAST trial")):
            if t is not None and t.saturations:
                s = t.saturations[0]
                return Limiting(s.kind, s.joint, s.first_s, s.last_s, s.steps, t.duration_s, role,
                                tuple(t.saturations), s.rod_set)
        t = trial or fallback
        return Limiting("none", None, None, None, 0, None if t is None else t.duration_s,
                        "no limit saturated (tracking error of the controller alone)")

    def to_dict(self) -> dict[str, Any]:
        """JSON form (keys as before: ``kind, joint, first_s, last_s, steps, trial_duration_s, trial, all``)."""
        d: dict[str, Any] = {
            "kind": self.kind, "joint": self.joint, "first_s": self.first_s, "last_s": self.last_s,
            "steps": self.steps, "trial_duration_s": self.trial_duration_s, "trial": self.trial,
            "all": [s.to_dict() for s in self.saturations],
        }
        if self.rod_set is not None:
            d["rod_set"] = self.rod_set
        return d


@dataclass(frozen=True)
class ModelInfo:
    """The leg FAST ran on: its named parts, limits, start/end points and the start-pose rule applied.

    Attributes:
        name, source: label and origin of the model.
        foot_frame, hip_pitch_joint, knee_joint: the named parts.
        joints: independent joints in velocity order.
        effort_limits_nm, velocity_limits_radps: per velocity index (0 = passive / none).
        p_start_m, p_end_m: foot start and destination [m]. q_start_rad: start configuration.
        start_foot: the rule applied (``leg_tilt`` or ``flat``).
        foot_flat: the start and end poses hold the foot at its neutral orientation.
        actuated_joints: joints with a motor (torque limited); the others are passive (zero torque).
        constraints: number of loop constraints (3D point constraints) in the leg.
        springs: ``rigid`` or ``compliant`` for a leg with spring joints, None without.
        spring_joints: the joints with a spring (MJCF stiffness) and their stiffness [N·m/rad].
        locked_joints: joints locked in addition to the other legs' (rigid springs).
        actuator_limits: the limits used for each actuated joint.
        controller_model: ``leg`` (the QP on the leg's own model) or ``rigid_twin_motor_side``
            (``springs=compliant``: the QP on the springs-locked twin, fed the motor-side state).
        start_rest_residual_nm: with free springs, the largest torque the passive joints would need to
            hold the start pose at rest (0: the start is the static equilibrium); None otherwise.
    """

    name: str
    source: str
    foot_frame: str
    hip_pitch_joint: str
    knee_joint: str
    joints: tuple[str, ...]
    effort_limits_nm: tuple[float, ...]
    velocity_limits_radps: tuple[float, ...]
    p_start_m: tuple[float, ...]
    p_end_m: tuple[float, ...]
    q_start_rad: tuple[float, ...]
    start_foot: str
    foot_flat: bool
    actuated_joints: tuple[str, ...] = ()
    constraints: int = 0
    springs: str | None = None
    spring_joints: tuple[tuple[str, float], ...] = ()
    locked_joints: tuple[str, ...] = ()
    actuator_limits: tuple[ActuatorLimit, ...] = ()
    controller_model: str = "leg"
    start_rest_residual_nm: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON form (the keys of the former dict plus start_foot, foot_flat and the loop keys)."""
        return {
            "name": self.name, "source": self.source, "foot_frame": self.foot_frame,
            "hip_pitch_joint": self.hip_pitch_joint, "knee_joint": self.knee_joint, "joints": list(self.joints),
            "effort_limits_nm": list(self.effort_limits_nm), "velocity_limits_radps": list(self.velocity_limits_radps),
            "p_start_m": list(self.p_start_m), "p_end_m": list(self.p_end_m), "q_start_rad": list(self.q_start_rad),
            "start_foot": self.start_foot, "foot_flat": self.foot_flat,
            "actuated_joints": list(self.actuated_joints), "constraints": self.constraints,
            "springs": self.springs, "spring_joints": {k: v for k, v in self.spring_joints},
            "locked_joints": list(self.locked_joints),
            "actuator_limits": [a.to_dict() for a in self.actuator_limits],
            "controller_model": self.controller_model, "start_rest_residual_nm": self.start_rest_residual_nm,
        }


@dataclass(frozen=True)
class Trajectory:
    """The motion of the FAST trial, for replaying it.

    Attributes:
        duration_s: T [s].
        joints: names in q order.
        foot_frame: the foot frame.
        t_s: sample times [s] (increasing, first 0 and last T).
        q_rad: one joint vector [rad] per time.
        p_start_m, p_end_m: foot start and destination [m].
    """

    duration_s: float
    joints: tuple[str, ...]
    foot_frame: str
    t_s: tuple[float, ...]
    q_rad: tuple[tuple[float, ...], ...]
    p_start_m: tuple[float, ...]
    p_end_m: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON form (keys ``duration_s, joints, foot_frame, t_s, q_rad, p_start_m, p_end_m``)."""
        return {"duration_s": self.duration_s, "joints": list(self.joints), "foot_frame": self.foot_frame,
                "t_s": list(self.t_s), "q_rad": [list(q) for q in self.q_rad],
                "p_start_m": list(self.p_start_m), "p_end_m": list(self.p_end_m)}


@dataclass(frozen=True)
class FastResult:
    """The FAST estimate of one leg.

    Attributes:
        leg: label of the leg (``DecARt``, ``DecARt-S``, or the file stem).
        fast_s: FAST [s], the shortest passing duration; None when no duration in the bounds passes.
        status: ``ok``; ``at_lower_bound`` (t_min_s passes, FAST ≤ t_min_s); ``no_passing_duration``;
            ``work_limit`` (the search reached MAX_WORK_STEPS integration steps before a duration passed).
        message: one human-readable sentence about the outcome.
        swing_length_m: L [m]. apex_m: h [m]. stretched_length_m: l [m].
        walking_velocity_mps: L / FAST [m/s] (None without FAST).
        limiting: the limit that made the fastest failing trial fail.
        parameters: the FastParams used.
        trials: every duration tried, sorted by duration.
        model: the leg's parts, limits and the start rule applied.
        elapsed_s: wall time of the estimate [s].
        trajectory: the motion of the FAST trial (at most ``MAX_TRAJECTORY_SAMPLES`` samples, a subset of
            the trial's profile times); None when no duration passes.
        max_loop_residual_m: largest loop-closure error over the simulated swings of every trial [m]
            (None for a leg without loops).
        fast_bound_s: the controller-free bound [s] (:mod:`~decart_kin.fast.bound`); None when gravity alone
            exceeds a limit on the reference path. bound: its :class:`~decart_kin.fast.bound.FastBound`.
        floor_s: the search floor [s] (docs/fast.md "Definition"); every grid duration from it to FAST failed.
        scan_capped: the scan passed ``MAX_SCAN`` grid steps above the floor and bisected the rest.
        non_monotone: every (passing T, longer failing T) pair among the trials [s].
    """

    leg: str
    fast_s: float | None
    status: FastStatus
    message: str
    swing_length_m: float
    apex_m: float
    stretched_length_m: float
    walking_velocity_mps: float | None
    limiting: Limiting
    parameters: FastParams
    trials: tuple[TrialResult, ...]
    model: ModelInfo
    elapsed_s: float = 0.0
    trajectory: Trajectory | None = None
    max_loop_residual_m: float | None = field(default=None)
    fast_bound_s: float | None = None
    bound: Any = None
    floor_s: float | None = None
    scan_capped: bool = False
    non_monotone: tuple[tuple[float, float], ...] = ()

    @property
    def fast_over_bound(self) -> float | None:
        """FAST / fast_bound_s (None without either)."""
        if self.fast_s is None or not self.fast_bound_s:
            return None
        return self.fast_s / self.fast_bound_s

    def to_dict(self, profiles: bool = True) -> dict[str, Any]:
        """The CLI's JSON object (no NaN: missing values are null)."""
        return finite({
            "leg": self.leg,
            "fast_s": self.fast_s,
            "fast_bound_s": self.fast_bound_s,
            "fast_over_bound": None if self.fast_over_bound is None else round(self.fast_over_bound, 4),
            "bound": None if self.bound is None else self.bound.to_dict(),
            "floor_s": self.floor_s,
            "scan_capped": self.scan_capped,
            "non_monotone": [list(p) for p in self.non_monotone],
            "status": self.status,
            "message": self.message,
            "swing_length_m": self.swing_length_m,
            "apex_m": self.apex_m,
            "stretched_length_m": self.stretched_length_m,
            "walking_velocity_mps": self.walking_velocity_mps,
            "limiting": self.limiting.to_dict(),
            "parameters": self.parameters.to_dict(),
            "model": self.model.to_dict(),
            "elapsed_s": self.elapsed_s,
            "trials": [t.to_dict(profiles) for t in self.trials],
            "trajectory": None if self.trajectory is None else self.trajectory.to_dict(),
            "constraints": self.model.constraints,
            "max_loop_residual_m": self.max_loop_residual_m,
            "actuated_joints": list(self.model.actuated_joints),
            "actuator_limits": [a.to_dict() for a in self.model.actuator_limits],
        })
