"""The FAST search: the shortest passing swing duration at a fixed resolution, and the public entry points.

Search (on the grid ``n · resolution_s``): try ``t_guess_s``; grow it ×1.5 while trials fail (up to
``t_max_s``) or shrink it ÷1.5 while they pass (down to ``t_min_s``) to bracket the answer between a
failing and a passing duration; then bisect until they are one grid step apart. FAST is the passing end.
Bisection assumes pass/fail is monotone in T; ``scan`` checks that densely (docs/fast.md reports it).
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
from ._params import FastParams
from ._result import FastResult, FastStatus, Limiting, ModelInfo, Trajectory
from ._simulate import Cancel, TrialResult, TrialRunner, check_cancel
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


def _bracket_cold(trial, n_guess: int, n_min: int, n_max: int) -> tuple[int | None, int | None]:
    """(lo failing, hi passing) from ``n_guess``: grow ×1.5 while failing, shrink ÷1.5 while passing."""
    lo, hi = None, None
    n = n_guess
    if trial(n, 8):
        hi = n
        while hi > n_min:
            n = max(n_min, min(hi - 1, int(hi / 1.5)))
            if trial(n, 4 + math.log2(max(hi - n, 1))):
                hi = n
            else:
                lo = n
                break
    else:
        lo = n
        while lo < n_max:
            n = min(n_max, max(lo + 1, int(math.ceil(lo * 1.5))))
            if trial(n, 4 + math.log2(max(n - lo, 1))):
                hi = n
                break
            lo = n
    return lo, hi


def _bracket_warm(trial, n_hint: int, n_min: int, n_max: int) -> tuple[int | None, int | None]:
    """(lo failing, hi passing) around a hinted grid point: steps of 1, 2, 4, ... grid points away from it.

    A good hint (the FAST of a nearby design) brackets the answer in two trials (hint - 1 fails, hint
    passes). Under monotone pass/fail (docs/fast.md) the bisection that follows ends on the same
    grid point as the cold search: both return the first passing duration of the grid.
    """
    lo, hi = None, None
    if trial(n_hint, 4):
        hi = n_hint
        step = 1
        while hi > n_min:
            n = max(n_min, hi - step)
            if trial(n, 3):
                hi = n
                step *= 2
            else:
                lo = n
                break
    else:
        lo = n_hint
        step = 1
        while lo < n_max:
            n = min(n_max, lo + step)
            if trial(n, 3):
                hi = n
                break
            lo = n
            step *= 2
    return lo, hi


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
        hint_s: a warm start [s] (e.g. the FAST of a nearby design): the bracket is searched in
            grid steps of 1, 2, 4, ... around it instead of ×1.5 from ``t_guess_s``. Same FAST, same
            verdict at every duration (a trial depends only on its duration), fewer trials when the hint
            is close. None: the cold search.
    """
    t0 = time.perf_counter()
    P = params = _check_params(params)
    check_cancel(cancel)
    geom = geometry_for(leg, P)
    if runner_factory is None:
        runner_factory = default_runner(leg)
    runner = runner_factory(leg, geom, P)
    r = P.resolution_s
    n_min = max(1, math.ceil(P.t_min_s / r - 1e-9))
    n_max = max(n_min, math.floor(P.t_max_s / r + 1e-9))
    n_guess = min(max(int(round(P.t_guess_s / r)), n_min), n_max)
    trials: dict[int, TrialResult] = {}

    shown = [0.0]

    def report(message: str, remaining: float) -> None:
        if progress is not None:
            done = len(trials)
            shown[0] = max(shown[0], min(0.99, done / (done + max(remaining, 0.0) + 1e-9)))  # never goes back
            progress(shown[0], message)

    def trial(n: int, remaining: float) -> bool:
        check_cancel(cancel)
        if n not in trials:
            trials[n] = runner.run(n * r, cancel)
        res = trials[n]
        report(f"T = {res.duration_s:.3f} s {'passed' if res.passed else 'failed'}", remaining)
        return res.passed

    if hint_s is None:
        lo, hi = _bracket_cold(trial, n_guess, n_min, n_max)
    else:
        if not (isinstance(hint_s, (int, float)) and math.isfinite(hint_s) and hint_s > 0):
            raise InvalidInput(f"hint_s={hint_s!r}: a positive finite duration [s] or None")
        n_hint = min(max(int(round(hint_s / r)), n_min), n_max)
        lo, hi = _bracket_warm(trial, n_hint, n_min, n_max)
    if hi is not None and lo is not None:
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if trial(mid, math.log2(hi - lo)):
                hi = mid
            else:
                lo = mid
    tried = tuple(trials[k] for k in sorted(trials))
    info = model_info(leg, geom, P)
    L = geom.swing_length_m
    status: FastStatus
    if hi is None:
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
            msg = f"{leg.name}: FAST = {fast:.3f} s, L = {L:.3f} m, walking velocity {vel:.2f} m/s"
        limiting = Limiting.of(trials.get(lo) if lo is not None else None, trials[hi])
    if progress is not None:
        progress(1.0, msg)
    residuals = [t.max_loop_residual_m for t in tried if t.max_loop_residual_m is not None]
    return FastResult(
        leg=leg.name, fast_s=fast, status=status, message=msg, swing_length_m=L, apex_m=geom.apex_m,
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

    ``hint_s`` warm-starts the duration search (see :func:`fast_for_leg`): same FAST, fewer trials.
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
