"""``decart walk --find max-speed|max-push``: the fastest walk and the hardest push a robot survives, by bisection.

The searched value (the commanded speed [m/s], or the push force [N]) takes values on a grid of the
search's resolution over its bracket (:class:`SearchSpec`; defaults :data:`MAX_SPEED_DEFAULTS`,
:data:`MAX_PUSH_DEFAULTS`). Every trial is a fresh simulation of ``trial_s`` seconds with the search's
seed (the same rough field for every trial); it **succeeds** when the robot did not fall and its
steady speed (``WalkResult.steady_speed_mps``: the last half of the run) is within
``max(tolerance_rel * commanded, tolerance_abs)`` of the commanded speed. A push is applied to the
torso at ``push_at_s`` for ``push_s`` seconds, forward (sagittal) or to the left (lateral).

Bisection, generalised to the workers at hand: the first round tries both ends of the bracket (and, with
more than two workers, evenly spaced points between); every later round tries ``workers`` evenly spaced
grid points strictly inside the current bracket [largest pass below the smallest fail, smallest fail],
so ``w`` workers cut the bracket ``w + 1``-fold per round (one worker: plain bisection). The search ends
when pass and fail are one grid step apart; the result is the passing end. If the bracket's low end
fails, the search found nothing (``max_* = None``); if its high end passes, the result is the high end
and ``limited_by`` says the bracket limited it. Either is a result, not an error. A pass above the
smallest fail (success not monotone in the value) is reported in ``non_monotone``.

Trials run on the study's backends (:mod:`decart_kin.study.execute`: a local process pool or Dask), or
in this process (:class:`Inline`: a server job, tests).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any, Final, Literal

from ..errors import Cancelled, InvalidInput
from .config import PUSH_DIRECTIONS, SPEED_RANGE_MPS, Push, PushDirection, RobotRef, Terrain, WalkConfig, WalkResult

SearchKind = Literal["max-speed", "max-push"]
SEARCH_KINDS: Final[tuple[str, ...]] = ("max-speed", "max-push")


@dataclass(frozen=True)
class _Defaults:
    bracket: tuple[float, float]
    resolution: float
    trial_s: float


#: max-speed: commanded speeds 0.2 to 3.0 m/s in steps of 0.05 m/s, 10 s trials.
MAX_SPEED_DEFAULTS: Final = _Defaults(bracket=(0.2, 3.0), resolution=0.05, trial_s=10.0)
#: max-push: forces 0 to 400 N in steps of 5 N, 10 s trials (push at 3 s for 0.2 s).
MAX_PUSH_DEFAULTS: Final = _Defaults(bracket=(0.0, 400.0), resolution=5.0, trial_s=10.0)
#: Walking speed of a push search unless told otherwise [m/s].
PUSH_SPEED_MPS: Final = 0.5
#: When the push starts in a push trial [s] (after the speed ramp; the steady window starts at half the trial).
PUSH_AT_S: Final = 3.0
#: Speed tracking tolerance: |steady - commanded| <= max(TOLERANCE_REL * commanded, TOLERANCE_ABS_MPS).
#: 20 %: the controller's steady speed scatters by 10-17 % around the command from run to run (measured in
#: full-length searches, docs/walk.md), so a 10 % band judged that scatter (a 5 N push "failing" for walking
#: at 0.559 instead of 0.5 m/s) rather than whether the robot walks at the speed it is asked for.
TOLERANCE_REL: Final = 0.2
TOLERANCE_ABS_MPS: Final = 0.1
#: Most grid points of a search's bracket (bounds the work of a request).
MAX_GRID_POINTS: Final = 2000
#: Push force bracket limits [N].
PUSH_BRACKET_N: Final = (0.0, 2000.0)


@dataclass(frozen=True)
class SearchSpec:
    """A search: what is searched, over which bracket at which resolution, with which trials.

    Attributes:
        kind: ``max-speed`` (commanded speed [m/s]) or ``max-push`` (push force [N]).
        terrain: the ground of every trial.
        seed: every trial's seed.
        direction: the push's direction (``max-push``).
        speed_mps: the walking speed of a push trial [m/s] (``max-push``).
        bracket: (low, high) of the searched value (None: the kind's default).
        resolution: grid step of the searched value (None: the kind's default).
        trial_s: simulated length of a trial [s] (None: the kind's default).
        push_at_s: when the push starts [s]. push_s: how long it lasts [s].
        tolerance_rel, tolerance_abs_mps: the speed-tracking tolerance (see the module docstring).
    """

    kind: str = "max-speed"
    terrain: Terrain = field(default_factory=Terrain)
    seed: int = 0
    direction: str = "sagittal"
    speed_mps: float = PUSH_SPEED_MPS
    bracket: tuple[float, float] | None = None
    resolution: float | None = None
    trial_s: float | None = None
    push_at_s: float = PUSH_AT_S
    push_s: float = 0.2
    tolerance_rel: float = TOLERANCE_REL
    tolerance_abs_mps: float = TOLERANCE_ABS_MPS

    def __post_init__(self) -> None:
        if self.kind not in SEARCH_KINDS:
            raise InvalidInput(f"--find {self.kind!r}; expected one of {', '.join(SEARCH_KINDS)}")
        if self.direction not in PUSH_DIRECTIONS:
            raise InvalidInput(f"--direction {self.direction!r}; expected one of {', '.join(PUSH_DIRECTIONS)}")
        d = self.defaults
        lo, hi = self.bracket if self.bracket is not None else d.bracket
        limits = SPEED_RANGE_MPS if self.kind == "max-speed" else PUSH_BRACKET_N
        unit = self.unit
        for name, v in (("bracket low", lo), ("bracket high", hi)):
            if not isinstance(v, int | float) or not math.isfinite(v) or not limits[0] <= v <= limits[1]:
                raise InvalidInput(f"{name} {v!r}: out of range; expected {limits[0]:g} to {limits[1]:g} {unit}")
        if not lo < hi:
            raise InvalidInput(f"bracket ({lo:g}, {hi:g}) {unit}: expected low < high")
        res = self.resolution if self.resolution is not None else d.resolution
        if not isinstance(res, int | float) or not math.isfinite(res) or not 0 < res <= hi - lo:
            raise InvalidInput(f"resolution {res!r}: expected above 0 and at most the bracket's width "
                               f"{hi - lo:g} {unit}")
        if (hi - lo) / res > MAX_GRID_POINTS:
            raise InvalidInput(f"resolution {res:g} {unit}: {math.ceil((hi - lo) / res)} grid steps over the bracket; "
                               f"at most {MAX_GRID_POINTS}")
        if self.kind == "max-push" and not self.length_s > self.push_at_s + self.push_s:
            raise InvalidInput(f"--duration {self.length_s:g}: a push trial must outlast its push (at "
                               f"{self.push_at_s:g} s for {self.push_s:g} s); expected above "
                               f"{self.push_at_s + self.push_s:g} s, up to 120 s")
        # the trial's configuration validates speed, duration, push time and length
        self.config(hi)

    @property
    def defaults(self) -> _Defaults:
        """The kind's default bracket, resolution and trial length."""
        return MAX_SPEED_DEFAULTS if self.kind == "max-speed" else MAX_PUSH_DEFAULTS

    @property
    def unit(self) -> str:
        """Unit of the searched value."""
        return "m/s" if self.kind == "max-speed" else "N"

    @property
    def length_s(self) -> float:
        """A trial's simulated length [s] (a max-speed trial at a high speed is longer: :meth:`length_at`)."""
        return self.trial_s if self.trial_s is not None else self.defaults.trial_s

    def length_at(self, value: float) -> float:
        """The simulated length of the trial at ``value`` [s].

        Given ``trial_s``: that. Otherwise a push trial lasts :attr:`length_s`, and a max-speed trial at
        least twice as long as the controller's speed ramp (its settling time plus speed / ramp
        acceleration, :mod:`decart_kin.walk.simulate`), rounded up to 0.5 s, and at least
        :attr:`length_s`: the steady window (the last half) then never holds the ramp.
        """
        if self.trial_s is not None or self.kind != "max-speed":
            return self.length_s
        from .alip import GaitParams
        from .simulate import SETTLE_S

        ramp_end = SETTLE_S + value / GaitParams().accel_mps2
        return max(self.length_s, math.ceil(2 * ramp_end * 2 - 1e-9) / 2)

    def grid(self) -> list[float]:
        """The values the search may try, low to high (rounded to 9 decimals: the same on every platform)."""
        lo, hi = self.bracket if self.bracket is not None else self.defaults.bracket
        res = self.resolution if self.resolution is not None else self.defaults.resolution
        n = int(math.floor((hi - lo) / res + 1e-9))
        values = [round(lo + i * res, 9) for i in range(n + 1)]
        if hi - values[-1] > 1e-9:
            values.append(round(hi, 9))
        return values

    def config(self, value: float) -> WalkConfig:
        """The trial of ``value``: a walk at that speed, or a push of that force at the push search's speed."""
        if self.kind == "max-speed":
            return WalkConfig(speed_mps=value, duration_s=self.length_at(value), seed=self.seed, terrain=self.terrain)
        direction: PushDirection = "lateral" if self.direction == "lateral" else "sagittal"
        pushes = (Push(force_n=value, at_s=self.push_at_s, direction=direction, duration_s=self.push_s),) \
            if value > 0 else ()
        return WalkConfig(speed_mps=self.speed_mps, duration_s=self.length_s, seed=self.seed, pushes=pushes,
                          terrain=self.terrain)

    def tolerance(self, commanded_mps: float) -> float:
        """The speed-tracking tolerance at ``commanded_mps`` [m/s]."""
        return max(self.tolerance_rel * commanded_mps, self.tolerance_abs_mps)

    def criterion(self) -> str:
        """The success criterion, in words."""
        length = f"{self.length_s:g} s" if self.trial_s is not None or self.kind != "max-speed" else \
            f"{self.length_s:g} s (or twice the speed ramp, if longer)"
        return (f"no fall in a {length} trial and steady speed (last half of the trial) within "
                f"max({self.tolerance_rel:g} x commanded, {self.tolerance_abs_mps:g} m/s) of the commanded speed")

    def max_trials(self, workers: int) -> int:
        """An upper bound on the trials the search runs with ``workers`` workers."""
        n = len(self.grid()) - 1
        w = max(1, workers)
        first = max(2, min(w, n + 1))
        rounds = 0
        gap = n
        while gap > 1:
            gap = math.ceil(gap / (w + 1))
            rounds += 1
        return min(n + 1, first + rounds * w)


def judge(spec: SearchSpec, config: WalkConfig, result: WalkResult) -> tuple[bool, str]:
    """Whether a trial succeeded, and why (or why not), by the search's criterion."""
    if not result.walked:
        where = "" if result.fell_at_s is None else f" at {result.fell_at_s:.2f} s"
        return False, f"fell{where}" + (f" ({result.limited_by})" if result.limited_by else "")
    v = result.steady_speed_mps if result.steady_speed_mps is not None else result.mean_speed_mps
    tol = spec.tolerance(config.speed_mps)
    if not math.isfinite(v) or abs(v - config.speed_mps) > tol:
        return False, f"tracked {v:.3f} m/s, outside {config.speed_mps:g} +- {tol:.3f} m/s"
    return True, f"walked, tracked {v:.3f} m/s"


_ROBOTS: dict[RobotRef, Any] = {}
#: Robots kept built per process (the most recently used; a server's worker sees many designs).
ROBOT_CACHE: Final = 3


def robot_of(ref: RobotRef) -> Any:
    """The robot of ``ref``, built once per process (a worker builds it at its first trial)."""
    robot = _ROBOTS.pop(ref, None)
    if robot is None:
        robot = ref.build()
    _ROBOTS[ref] = robot  # most recent last
    while len(_ROBOTS) > ROBOT_CACHE:
        _ROBOTS.pop(next(iter(_ROBOTS)))
    return robot


def run_trial(ref: RobotRef, spec: SearchSpec, value: float, progress: Callable[[float], None] | None = None,
              cancel: Callable[[], bool] | None = None) -> dict[str, Any]:
    """One trial of ``spec`` at ``value`` (in a worker): a fresh seeded simulation, judged; a JSON-ready dict."""
    from . import simulate

    t0, c0 = time.perf_counter(), time.process_time()
    config = spec.config(value)
    result = simulate(robot_of(ref), config, progress=progress, cancel=cancel)
    row = trial_row(spec, value, config, result, time.perf_counter() - t0)
    row["cpu_s"] = round(time.process_time() - c0, 3)  # this process's CPU time: the trial's cost on a free core
    return row


def trial_row(spec: SearchSpec, value: float, config: WalkConfig, result: WalkResult, wall_s: float) -> dict[str, Any]:
    """The trial's record in the search's JSON."""
    ok, reason = judge(spec, config, result)
    peak = max(result.peak_torque_ratio.items(), key=lambda kv: kv[1], default=(None, None))
    return {"value": value, "trial_s": config.duration_s, "success": ok, "reason": reason, "walked": result.walked,
            "fell_at_s": result.fell_at_s,
            "steady_speed_mps": result.steady_speed_mps, "mean_speed_mps": result.mean_speed_mps,
            "steps": result.steps, "peak_motor": peak[0], "peak_torque_ratio": peak[1],
            "real_time_factor": result.real_time_factor, "wall_s": round(wall_s, 3), "limited_by": result.limited_by}


class _Done:
    """A finished future (of :class:`Inline`)."""

    def __init__(self, fn: Callable[..., Any], args: tuple[Any, ...]):
        self._exc: BaseException | None = None
        self._value: Any = None
        try:
            self._value = fn(*args)
        except Exception as exc:  # handed back by result(), as a pool's future does
            self._exc = exc

    def result(self) -> Any:
        if self._exc is not None:
            raise self._exc
        return self._value

    def cancel(self) -> bool:
        return False


class Inline:
    """Runs each trial at once in this process (a server job's worker, tests); ``workers`` sets the round size."""

    kind = "inline"

    def __init__(self, workers: int = 1):
        """A backend of ``workers`` notional workers (trials still run one after another)."""
        self.workers = max(1, workers)

    def submit(self, fn: Callable[..., Any], *args: Any) -> _Done:
        """Run ``fn(*args)`` now."""
        return _Done(fn, args)

    def wait_first(self, futures: Iterable[Any], timeout_s: float | None = None) -> tuple[set[Any], set[Any]]:
        """Every future is done already."""
        return set(futures), set()

    def close(self) -> None:
        """Nothing to stop."""


def stop_now(backend: Any) -> None:
    """Kill a local pool's worker processes at once (Ctrl-C: closing the pool would wait for running trials).

    Reaches into :class:`concurrent.futures.ProcessPoolExecutor`'s process table (``_processes``); other
    backends are left to their ``close``.
    """
    pool = getattr(backend, "_pool", None)
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        try:
            proc.kill()
        except (OSError, AttributeError):
            pass


@dataclass
class SearchResult:
    """What a search found (a failed search is a result: ``found`` is None).

    Attributes:
        kind: ``max-speed`` or ``max-push``.
        found: the largest passing value (m/s or N), or None when the bracket's low end failed.
        bracket: [largest pass, smallest fail] of the last round (either may be None).
        trials: every trial, in the order they ran (value, success, reason, ...).
        limited_by: what ended the search, in words.
        non_monotone: passing values above the smallest failing one.
    """

    kind: str
    robot: str
    found: float | None
    bracket: tuple[float | None, float | None]
    resolution: float
    unit: str
    trials: list[dict[str, Any]]
    limited_by: str
    non_monotone: list[float]
    spec: SearchSpec
    backend: str
    workers: int
    elapsed_s: float

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` object: ``max_speed_mps`` or ``max_push_n``, the bracket, the trials, how they were judged."""
        from .config import _finite

        key = "max_speed_mps" if self.kind == "max-speed" else "max_push_n"
        s = self.spec
        lo, hi = s.bracket if s.bracket is not None else s.defaults.bracket
        out: dict[str, Any] = {
            key: self.found, "find": self.kind, "robot": self.robot, "bracket": list(self.bracket),
            "resolution": self.resolution, "unit": self.unit, "search_range": [lo, hi],
            "trial_s": s.length_s, "criterion": s.criterion(), "tolerance_rel": s.tolerance_rel,
            "tolerance_abs_mps": s.tolerance_abs_mps, "seed": s.seed, "terrain": str(s.terrain),
            "limited_by": self.limited_by, "non_monotone": self.non_monotone, "trials": self.trials,
            "backend": self.backend, "workers": self.workers, "elapsed_s": round(self.elapsed_s, 3),
        }
        if self.kind == "max-push":
            out.update(direction=s.direction, speed_mps=s.speed_mps, push_at_s=s.push_at_s, push_s=s.push_s)
        return _finite(out)


Trial = Callable[[RobotRef, SearchSpec, float], dict[str, Any]]


def _next_points(lo: int, hi: int, workers: int) -> list[int]:
    """``workers`` grid indices evenly spaced strictly between ``lo`` and ``hi`` (fewer when the gap is small)."""
    gap = hi - lo
    pts = sorted({lo + round(k * gap / (workers + 1)) for k in range(1, workers + 1)})
    return [p for p in pts if lo < p < hi]


def find(ref: RobotRef, spec: SearchSpec, backend: Any = None, trial: Trial = run_trial,
         progress: Callable[[float, str], None] | None = None, bar: bool = False,
         cancel: Callable[[], bool] | None = None) -> SearchResult:
    """Run the search ``spec`` for robot ``ref`` (see the module docstring); returns its result.

    Args:
        ref: the robot (built once in every worker).
        spec: what to search.
        backend: a :mod:`decart_kin.study.execute` backend (pool, Dask) or :class:`Inline` (default: Inline(1)).
        trial: the trial function, picklable for a pool (tests pass a deterministic fake).
        progress: called with (fraction of the worst-case trial count, message) after every trial.
        bar: show a tqdm progress bar on stderr.
        cancel: polled while trials run; True raises :class:`~decart_kin.errors.Cancelled`.
    """
    t0 = time.perf_counter()
    backend = backend if backend is not None else Inline(1)
    grid = spec.grid()
    n = len(grid) - 1
    w = max(1, int(backend.workers))
    total = spec.max_trials(w)
    outcome: dict[int, dict[str, Any]] = {}
    order: list[dict[str, Any]] = []
    tq = None
    if bar:
        from tqdm import tqdm

        tq = tqdm(total=total, unit="trial", desc=f"{spec.kind} {ref.label()}", dynamic_ncols=True, leave=True)

    def run_round(points: list[int]) -> None:
        futures = {backend.submit(trial, ref, spec, grid[i]): i for i in points}
        try:
            while futures:
                if cancel is not None:
                    if cancel():
                        raise Cancelled("the search was cancelled")
                    done, _ = backend.wait_first(futures, timeout_s=0.2)
                else:
                    done, _ = backend.wait_first(futures)
                for fut in done:
                    i = futures.pop(fut)
                    row = fut.result()
                    outcome[i] = row
                    order.append(row)
                    msg = f"{grid[i]:g} {spec.unit}: {'pass' if row['success'] else 'fail'}"
                    if tq is not None:
                        tq.set_postfix_str(msg)
                        tq.update(1)
                    if progress is not None:
                        progress(min(1.0, len(order) / total), msg)
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise

    def state() -> tuple[int | None, int | None]:
        fails = [i for i, r in outcome.items() if not r["success"]]
        f = min(fails) if fails else None
        passes = [i for i, r in outcome.items() if r["success"] and (f is None or i < f)]
        return (max(passes) if passes else None), f

    try:
        first = {0, n}
        first.update(_next_points(0, n, w - 2) if w > 2 else [])
        run_round(sorted(first))
        while True:
            lo, hi = state()
            if lo is None or hi is None or hi - lo <= 1:
                break
            run_round(_next_points(lo, hi, w))
    finally:
        if tq is not None:
            tq.total = len(order)
            tq.refresh()
            tq.close()
    lo, hi = state()
    fails = [i for i, r in outcome.items() if not r["success"]]
    f = min(fails) if fails else None
    non_monotone = sorted(grid[i] for i, r in outcome.items() if r["success"] and f is not None and i > f)
    u = spec.unit
    if lo is None:
        found = None
        limited_by = f"the bracket's low end {grid[0]:g} {u} failed: {outcome[f]['reason']}" if f is not None else \
            "no trial passed"
    elif hi is None:
        found = grid[lo]
        limited_by = f"the bracket: its high end {grid[n]:g} {u} passed (the search range limits the figure)"
    else:
        found = grid[lo]
        r = outcome[hi]
        limited_by = f"{grid[hi]:g} {u} failed: {r['reason']}"
    return SearchResult(kind=spec.kind, robot=ref.name, found=found,
                        bracket=(None if lo is None else grid[lo], None if hi is None else grid[hi]),
                        resolution=spec.resolution if spec.resolution is not None else spec.defaults.resolution,
                        unit=u, trials=order, limited_by=limited_by, non_monotone=non_monotone, spec=spec,
                        backend=str(getattr(backend, "kind", "inline")), workers=w,
                        elapsed_s=time.perf_counter() - t0)


__all__ = ["MAX_PUSH_DEFAULTS", "MAX_SPEED_DEFAULTS", "PUSH_AT_S", "PUSH_SPEED_MPS", "SEARCH_KINDS", "Inline",
           "SearchResult", "SearchSpec", "find", "judge", "robot_of", "run_trial", "stop_now", "trial_row"]
