"""The FAST search: the shortest passing swing duration on the resolution grid above a floor set by the bound.

Definition (docs/fast.md, "Definition"): with the grid ``n · resolution_s`` and the controller-free bound
``fast_bound_s`` (:mod:`~decart_kin.fast.bound`), the **floor** is the grid duration at
``floor_fraction · fast_bound_s`` (at least ``t_min_s``). If the floor passes, it is stepped down ÷1.25
until a duration fails (or ``t_min_s`` passes: ``at_lower_bound``). **FAST is the shortest passing grid
duration above the floor**: every grid duration from the floor up is tried in turn until one passes,
so no monotonicity of pass/fail in T is assumed, and the answer depends on the leg and the parameters
only — not on a first guess or a warm start (``t_guess_s`` and ``hint_s`` no longer steer the search).
Failed trials stop at their first violation (``early_stop``; a few ms of simulation below FAST), so the
scan costs little more than its one passing trial. With ``monotone_check_s`` > 0 the grid durations in
(FAST, FAST + monotone_check_s] are also run, and every pass followed by a longer failing duration is
reported in ``non_monotone``.

After ``MAX_SCAN`` grid steps above the floor without a pass (a leg more than 0.3 s slower than its
bound), the scan gives way to a ×1.25 ladder and a bisection (``scan_capped`` in the result).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InvalidInput
from ._geometry import SwingGeometry, geometry_for
from ._leg import leg_for_design, leg_from_urdf
from ._leg_spec import LegSpec
from ._params import LADDER, MAX_SCAN, MAX_WORK_STEPS, FastParams
from ._result import FastResult, FastStatus, Limiting, ModelInfo, Trajectory
from ._simulate import Cancel, TrialResult, TrialRunner, check_cancel
from .bound import fast_bound
from .equilibrium import static_state

if TYPE_CHECKING:
    from ..design import Design

Progress = Callable[[float, str], None]
#: Most joint vectors kept in :attr:`FastResult.trajectory` (the JSON stays small).
MAX_TRAJECTORY_SAMPLES = 101


def q_joint_names(model) -> tuple[str, ...]:
    """Names of a Pinocchio model's configuration entries in q order (one per q index; mimic joints skipped)."""
    out = [""] * model.nq
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.nq == 0 or jm.idx_q < 0 or "Mimic" in jm.shortname():
            continue
        for k in range(jm.nq):
            out[jm.idx_q + k] = model.names[j] if jm.nq == 1 else f"{model.names[j]}[{k}]"
    return tuple(out)


def _trajectory(leg: LegSpec, geom: SwingGeometry, trial: TrialResult | None) -> Trajectory | None:
    """The replayable motion of ``trial``: at most MAX_TRAJECTORY_SAMPLES of its profile samples, ends kept."""
    if trial is None or not trial.q_rad:
        return None
    n = len(trial.q_rad)
    stride = max(1, math.ceil((n - 1) / (MAX_TRAJECTORY_SAMPLES - 1)))
    idx = list(range(0, n, stride))
    if idx[-1] != n - 1:
        idx.append(n - 1)
    return Trajectory(
        duration_s=trial.duration_s,
        joints=q_joint_names(leg.model),
        foot_frame=leg.foot_frame,
        t_s=tuple(trial.t_s[i] for i in idx),
        q_rad=tuple(tuple(round(v, 7) for v in trial.q_rad[i]) for i in idx),
        p_start_m=tuple(geom.p_start.tolist()),
        p_end_m=tuple(geom.p_end.tolist()),
    )


def _check_params(params: FastParams | None) -> FastParams:
    if params is None:
        return FastParams()
    if not isinstance(params, FastParams):
        raise InvalidInput(f"params must be a FastParams, got {type(params).__name__}")
    return params


class _WorkLimit(Exception):
    """The next trial would take the estimate past MAX_WORK_STEPS integration steps."""




def floor_index(bound_s: float | None, params: FastParams, n_min: int, n_max: int) -> int:
    """The grid index of the floor: ``floor_fraction · fast_bound_s`` rounded down (``t_min_s`` without a bound)."""
    r = params.resolution_s
    if bound_s is None or not math.isfinite(bound_s) or bound_s <= 0:
        return n_min
    return min(max(int(math.floor(params.floor_fraction * bound_s / r + 1e-9)), n_min), n_max)


def _canonical_search(trial, n_floor: int, n_min: int, n_max: int) -> tuple[int | None, int | None, bool, int]:
    """(lo failing, hi passing, scan capped, floor): the definition of FAST (module docstring) on the grid.

    ``trial(n)`` runs grid duration n (cached) and returns its verdict.
    """
    hi: int | None = None
    n = n_floor
    while trial(n):  # the floor must fail: step down until a duration does
        hi = n
        if n <= n_min:
            return None, hi, False, n
        n = max(n_min, min(n - 1, int(n / LADDER)))
    lo = n_floor = n
    k = lo + 1
    while k <= n_max and (hi is None or k < hi):
        if k - n_floor > MAX_SCAN:  # far above the floor: ladder up, then bisect
            hi2 = None
            m = k
            while m <= n_max:
                if trial(m):
                    hi2 = m
                    break
                lo = m
                m = min(n_max, max(m + 1, int(math.ceil(m * LADDER)))) if m < n_max else n_max + 1
            if hi2 is None:
                return lo, hi, True, n_floor
            hi = hi2
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if trial(mid):
                    hi = mid
                else:
                    lo = mid
            return lo, hi, True, n_floor
        if trial(k):
            return k - 1, k, False, n_floor
        lo = k
        k += 1
    if hi is not None:
        return hi - 1, hi, False, n_floor
    return lo, None, False, n_floor


def non_monotone_pairs(trials: Sequence[TrialResult]) -> list[tuple[float, float]]:
    """Every (passing T_a, failing T_b > T_a) found: each failing trial with the longest passing one below it."""
    out = []
    best_pass = None
    for t in sorted(trials, key=lambda t: t.duration_s):
        if t.passed:
            best_pass = t.duration_s
        elif best_pass is not None:
            out.append((best_pass, t.duration_s))
    return out


def fast_for_leg(leg: LegSpec, params: FastParams | None = None, progress: Progress | None = None,
                 cancel: Cancel = None, runner_factory=None, hint_s: float | None = None) -> FastResult:
    """FAST of any :class:`LegSpec` (see the module docstring for the search).

    Args:
        leg: the leg.
        params: FastParams (default ones when None).
        progress: ``progress(fraction, message)`` after every trial.
        cancel: an Event (or callable) that aborts the search with :class:`~decart_kin.errors.Cancelled`.
        runner_factory: ``runner_factory(leg, geometry, params)`` builds the trial runner (an object with
            ``run(duration_s, cancel) -> TrialResult``); default: the plain runner for a tree leg, the
            constrained one for a leg with loops or passive joints. The benchmark passes its reference here.
        hint_s: accepted for callers that warm-started the former search (a positive duration [s] or
            None, checked); FAST is defined without a start point, so it changes neither the trials nor FAST.
    """
    t0 = time.perf_counter()
    P = params = _check_params(params)
    if hint_s is not None and not (isinstance(hint_s, (int, float)) and not isinstance(hint_s, bool)
                                   and math.isfinite(hint_s) and hint_s > 0):
        raise InvalidInput(f"hint_s={hint_s!r}: a positive finite duration [s] or None")
    check_cancel(cancel)
    geom = geometry_for(leg, P)
    if runner_factory is None:
        runner_factory = default_runner(leg)
    runner = runner_factory(leg, geom, P)
    bound = fast_bound(runner if hasattr(runner, "ctrl") else default_runner(leg)(leg, geom, P))
    r = P.resolution_s
    n_min = max(1, math.ceil(P.t_min_s / r - 1e-9))
    n_max = max(n_min, math.floor(P.t_max_s / r + 1e-9))
    n_floor = floor_index(bound.fast_bound_s, P, n_min, n_max)
    n_est = max(n_floor + 1, round(1.25 * (bound.fast_bound_s or 0.0) / r))  # for the progress fraction only
    trials: dict[int, TrialResult] = {}
    used = [0]  # integration steps run so far (the work bound: MAX_WORK_STEPS)
    per_grid = r / P.dt_s * P.sim_substeps

    shown = [0.0]

    def report(message: str, remaining: float) -> None:
        if progress is not None:
            done = len(trials)
            shown[0] = max(shown[0], min(0.99, done / (done + max(remaining, 0.0) + 1e-9)))  # never goes back
            progress(shown[0], message)

    def trial(n: int) -> bool:
        check_cancel(cancel)
        if n not in trials:
            if used[0] + math.ceil(n * per_grid - 1e-9) > MAX_WORK_STEPS:
                raise _WorkLimit
            trials[n] = runner.run(n * r, cancel)
            used[0] += trials[n].steps * P.sim_substeps
        res = trials[n]
        report(f"T = {res.duration_s:.3f} s {'passed' if res.passed else 'failed'}", max(1.0, n_est - n))
        return res.passed

    limited = False
    lo: int | None = None
    hi: int | None = None
    capped = False
    try:
        lo, hi, capped, n_floor = _canonical_search(trial, n_floor, n_min, n_max)
        if hi is not None and P.monotone_check_s > 0:
            for k in range(hi + 1, min(n_max, hi + int(round(P.monotone_check_s / r + 1e-9))) + 1):
                trial(k)
    except _WorkLimit:
        limited = True
    tried = tuple(trials[k] for k in sorted(trials))
    info = model_info(leg, geom, P)
    L = geom.swing_length_m
    status: FastStatus
    if limited and hi is None:
        status = "work_limit"
        fast = None
        vel = None
        msg = (f"{leg.name}: the search stopped after {used[0]:,} integration steps (the bound per estimate, "
               f"{MAX_WORK_STEPS:,}) without a passing duration; raise dt_s or resolution_s")
        limiting = Limiting.of(trials[max(trials)], None) if trials else Limiting.of(None, None)
    elif hi is None:
        if lo is None:  # the search above sets lo whenever no duration passed; a real error, kept under -O
            raise RuntimeError("FAST search: no failing duration recorded although none passed")
        status = "no_passing_duration"
        fast = None
        vel = None
        msg = (f"{leg.name}: no swing duration in [{n_min * r:.3f}, {n_max * r:.3f}] s passes "
               f"(the slowest tried failed: {trials[max(trials)].reason})")
        limiting = Limiting.of(trials[max(trials)], None)
    else:
        fast = round(hi * r, 9)
        vel = L / fast
        if lo is None:
            status = "at_lower_bound"
            msg = f"{leg.name}: even the shortest duration {fast:.3f} s passes; FAST <= t_min_s"
        else:
            status = "ok"
            b = "none" if bound.fast_bound_s is None else f"{bound.fast_bound_s:.3f} s"
            msg = f"{leg.name}: FAST = {fast:.3f} s (bound {b}), L = {L:.3f} m, walking velocity {vel:.2f} m/s"
        limiting = Limiting.of(trials.get(lo) if lo is not None else None, trials[hi])
    if progress is not None:
        progress(1.0, msg)
    residuals = [t.max_loop_residual_m for t in tried if t.max_loop_residual_m is not None]
    return FastResult(
        leg=leg.name, fast_s=fast, status=status, message=msg, swing_length_m=L, apex_m=geom.apex_m,
        fast_bound_s=bound.fast_bound_s, bound=bound, floor_s=round(n_floor * r, 9), scan_capped=capped,
        non_monotone=tuple(non_monotone_pairs(tried)),
        stretched_length_m=geom.stretched_length_m, walking_velocity_mps=vel, limiting=limiting,
        parameters=P, trials=tried, model=info, elapsed_s=time.perf_counter() - t0,
        trajectory=_trajectory(leg, geom, None if hi is None else trials[hi]),
        max_loop_residual_m=max(residuals) if residuals else None,
    )


def model_info(leg: LegSpec, geom: SwingGeometry, params: FastParams) -> ModelInfo:
    """The :class:`ModelInfo` of ``leg`` with its swing ``geom`` under ``params``."""
    m = leg.model
    return ModelInfo(
        name=leg.name, source=leg.source, foot_frame=leg.foot_frame, hip_pitch_joint=leg.hip_pitch_joint,
        knee_joint=leg.knee_joint, joints=leg.joint_names,
        effort_limits_nm=tuple(float(x) for x in m.effortLimit),
        velocity_limits_radps=tuple(float(x) for x in m.velocityLimit),
        p_start_m=tuple(geom.p_start.tolist()), p_end_m=tuple(geom.p_end.tolist()),
        q_start_rad=tuple(geom.q_start.tolist()), start_foot=params.start_foot, foot_flat=geom.foot_flat,
        actuated_joints=leg.actuated_joints, constraints=len(leg.loops), springs=leg.springs,
        spring_joints=leg.spring_joints, locked_joints=leg.locked_joints,
        actuator_limits=leg.actuator_limits(),
        controller_model="rigid_twin_motor_side" if leg.rigid_twin is not None else "leg",
        start_rest_residual_nm=static_state(leg, geom.q_start).passive_residual_nm if leg.stiffness else None,
    )


def fast_for_design(design: Design, serial: bool = False, params: FastParams | None = None,
                    progress: Progress | None = None, cancel: Cancel = None,
                    hint_s: float | None = None) -> FastResult:
    """FAST of a design's DecARt leg, or with ``serial`` of its DecARt-S twin (model cached per design digest).

    ``hint_s`` is accepted and checked, and changes nothing (see :func:`fast_for_leg`).
    """
    params = _check_params(params)
    leg = leg_for_design(design, serial=serial, foot_frame=params.decart_foot_frame)
    return fast_for_leg(leg, params, progress, cancel, hint_s=hint_s)


def fast_for_urdf(path: str | Path, foot_frame: str, hip_pitch_joint: str, leg_joints: Sequence[str] | str,
                  knee_joint: str | None = None, params: FastParams | None = None,
                  progress: Progress | None = None, cancel: Cancel = None,
                  hint_s: float | None = None) -> FastResult:
    """FAST of a leg of any URDF or MJCF: ``leg_joints`` stay free, every other joint is locked.

    URDF: other joints locked at zero. MJCF: loaded with its ``<equality><connect>`` loops; the joints
    on a loop through the leg stay free (passive), other joints are locked at the file's pose; limits
    from its ``<actuator>`` block; ``params.springs`` decides the spring joints. ``knee_joint`` defaults
    to the single leg joint whose name contains 'knee'. A missing frame or joint, or a model FAST cannot
    take, raises :class:`~decart_kin.errors.InvalidInput` naming the problem and the valid choices.
    """
    params = _check_params(params)
    leg = leg_from_urdf(path, foot_frame, hip_pitch_joint, leg_joints, knee_joint, springs=params.springs)
    return fast_for_leg(leg, params, progress, cancel, hint_s=hint_s)


def default_runner(leg: LegSpec):
    """The trial-runner class for ``leg``: compliant (free springs), constrained (loops or passive joints) or plain."""
    if leg.rigid_twin is not None:
        from .compliant import CompliantTrialRunner

        return CompliantTrialRunner
    if leg.loops or not all(leg.actuated_v):
        from .constrained import LoopTrialRunner

        return LoopTrialRunner
    return TrialRunner


def scan(leg: LegSpec, durations_s: Sequence[float], params: FastParams | None = None,
         cancel: Cancel = None) -> list[TrialResult]:
    """Run a trial at every duration (e.g. a dense 1 ms grid) to check monotonicity of pass/fail in T."""
    params = _check_params(params)
    runner = default_runner(leg)(leg, geometry_for(leg, params), params)
    return [runner.run(float(T), cancel) for T in durations_s]


def first_non_monotone(trials: Sequence[TrialResult]) -> tuple[float, float] | None:
    """(a passing duration, a longer failing one) if pass/fail is not monotone in T, else None."""
    ordered = sorted(trials, key=lambda t: t.duration_s)
    best_pass = None
    for t in ordered:
        if t.passed and best_pass is None:
            best_pass = t.duration_s
        elif not t.passed and best_pass is not None:
            return (best_pass, t.duration_s)
    return None
