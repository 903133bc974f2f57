"""Every free choice of the FAST metric, as one frozen dataclass with documented defaults."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal, get_args

from ..errors import InvalidInput

#: Posture references the controller can regularise toward.
Posture = Literal["neutral", "start"]
POSTURES: tuple[str, ...] = get_args(Posture)
#: Start/end pose rules (docs/fast.md "Start-pose rule").
StartFoot = Literal["leg_tilt", "flat"]
START_FOOT: tuple[str, ...] = get_args(StartFoot)
#: Spring joints of a leg (MJCF stiffness): locked, or springs with the file's stiffness.
Springs = Literal["rigid", "compliant"]
SPRINGS: tuple[str, ...] = get_args(Springs)
#: How the ankle joint torques and speeds of DecARt are limited.
AnkleLimits = Literal["joint", "rods"]
ANKLE_LIMITS: tuple[str, ...] = get_args(AnkleLimits)
FootFrame = Literal["ankle", "sole"]
FOOT_FRAMES: tuple[str, ...] = get_args(FootFrame)
#: The choices of every string-valued field.
#: The valid range of each number field: (lower, upper, lower bound open); sim_substeps: integers in [1, 100].
RANGES: dict[str, tuple[float, float, bool]] = {
    "length_factor": (0.0, 1.0, True),
    "loop_kp": (0.0, 1e8, False),
    "loop_kd": (0.0, 1e5, False),
    "tilt_deg": (0.0, 80.0, True),
    **{name: (0.0, 1e7, False) for name in ("foot_kp", "foot_kd", "posture_kp", "posture_kd")},
    "foot_weight": (0.0, 1e6, True),
    "posture_weight": (0.0, 1e6, True),
    "foot_orientation_weight": (0.0, 1e6, False),
    "torque_limit_scale": (0.0, math.inf, True),
    "velocity_limit_scale": (0.0, math.inf, True),
    "qp_eps_abs": (1e-14, 1e-2, False),
    "position_brake_radps2": (0.0, math.inf, True),
    "dt_s": (1e-5, 0.05, False),
    "end_tolerance_frac": (0.0, 1.0, True),
    "velocity_tolerance_mps": (0.0, 100.0, True),
    "t_min_s": (0.0, 100.0, True),
    "t_max_s": (0.0, 100.0, True),
    "t_guess_s": (0.0, 100.0, True),
    "resolution_s": (1e-5, 1.0, False),
    "profile_dt_s": (1e-5, 1.0, False),
    "floor_fraction": (0.0, 1.0, True),
    "monotone_check_s": (0.0, 1.0, False),
}
SUBSTEPS_RANGE: tuple[int, int] = (1, 100)

CHOICES: dict[str, tuple[str, ...]] = {
    "posture": POSTURES, "start_foot": START_FOOT, "springs": SPRINGS, "ankle_limits": ANKLE_LIMITS,
    "decart_foot_frame": FOOT_FRAMES,
}


@dataclass(frozen=True)
class FastParams:
    """Parameters of a FAST estimate (DECART.md §6). SI units; every field has a default.

    Geometry:
        length_factor: stretched leg length is multiplied by this to stay off the singularity [-].
        tilt_deg: start/end tilt of the leg about the hip-pitch axis, backward then forward [deg].
        decart_foot_frame: foot point of the DecARt / DecARt-S legs (``ankle``, as the peer models'
            ankle-link frames; ``sole`` is the IK target 0.05 m lower).
        start_foot: the start/end pose rule, the same for every leg. ``leg_tilt`` (default): the whole
            leg tilted ±tilt_deg about the hip-pitch axis with every non-swing joint at its neutral
            value (the foot tilts with the leg). ``flat``: the ankle joints turn the foot back to its
            neutral orientation at start and end; a leg whose ankle range cannot is an error naming the
            joint and the angle. The posture target follows the rule (docs/fast.md).
        springs: spring joints (MJCF ``stiffness``, e.g. Cassie's shin and heel springs): ``rigid``
            (default, locked at their rest angle) or ``compliant`` (free, with the file's stiffness).
        ankle_limits: DecARt's ankle joints limited by their joint-level limits (``joint``, default) or
            by the two ankle motors through the rod linkage at each pose (``rods``).

    Closed loops (legs with loop constraints, e.g. Cassie; docs/fast.md):
        loop_kp [1/s²], loop_kd [1/s]: Baumgarte stabilisation of the loop rows in the QP and the
            simulation, J_c a + γ_c = -loop_kp e - loop_kd ė (default ω = 50 rad/s, critically damped).

    Controller (one QP per control step over the joint accelerations a [rad/s²]):
        foot_kp [1/s²], foot_kd [1/s]: PD gains of the foot position task.
        foot_weight [-]: weight of the foot position task in the QP cost.
        foot_orientation_weight [-]: weight of an optional foot orientation task (hold the foot flat,
            its neutral orientation; same PD gains). Default 0: the position-only task of the metric
            (a flat-foot task fails on G1, whose ankle range cannot keep the foot flat at lift-off).
        posture_kp [1/s²], posture_kd [1/s]: PD gains of the posture regularisation.
        posture_weight [-]: weight of the posture task (small: it only fills the null space).
        posture: ``neutral`` (q = 0, Pinocchio's neutral) or ``start`` (the swing's start pose).
        torque_limit_scale, velocity_limit_scale [-]: multiply the URDF/design limits (1 = as given;
            ``math.inf`` removes them). Used for sensitivity studies and tests.
        position_limits: also bound a so that the joints brake before their range ends and the next
            step stays within range.
        position_brake_radps2: with a finite value, the joints also brake toward a range end with this
            deceleration [rad/s²]; ``inf`` (default) keeps only the one-step bound.
        qp_eps_abs: proxsuite absolute tolerance.
        qp_shortcut: when the unconstrained minimiser of the QP satisfies every constraint, take it
            (it is then the QP's unique solution) and skip proxsuite; a speed-up only.

    Simulation:
        dt_s: control and integration step [s] (semi-implicit Euler, a = M⁻¹(τ − h)).
        sim_substeps: integration substeps per control step (torque held; M, h recomputed).

    Acceptance and search:
        end_tolerance_frac: the foot must end within this fraction of L of its destination [-].
        velocity_tolerance_mps: the foot velocity error must never exceed this [m/s].
        t_min_s, t_max_s: search bounds on the swing duration [s].
        t_guess_s: no longer used by the search (FAST has no start point; docs/fast.md "Definition");
            kept so that parameter sets that name it still parse [s].
        floor_fraction: the search floor is this fraction of the controller-free bound ``fast_bound_s``;
            FAST is the shortest passing grid duration above the floor [-].
        monotone_check_s: also run the grid durations in (FAST, FAST + this] and report every pass
            followed by a longer failing duration in ``non_monotone`` (0: none run) [s]. FAST is unchanged.
        resolution_s: search resolution [s] (FAST is a multiple of it).
        early_stop: stop a trial as soon as it has failed (its velocity error exceeded the
            tolerance); the pass/fail verdict is unchanged, the profile is truncated.
        profile_dt_s: sampling of the foot-velocity profiles stored in the results [s].
    """

    length_factor: float = 0.98
    tilt_deg: float = 30.0
    decart_foot_frame: FootFrame = "ankle"
    start_foot: StartFoot = "leg_tilt"
    springs: Springs = "rigid"
    ankle_limits: AnkleLimits = "joint"
    loop_kp: float = 2500.0
    loop_kd: float = 100.0
    foot_kp: float = 900.0
    foot_kd: float = 60.0
    foot_weight: float = 1.0
    foot_orientation_weight: float = 0.0
    posture_kp: float = 100.0
    posture_kd: float = 20.0
    posture_weight: float = 1e-4
    posture: Posture = "neutral"
    torque_limit_scale: float = 1.0
    velocity_limit_scale: float = 1.0
    position_limits: bool = True
    position_brake_radps2: float = math.inf
    qp_eps_abs: float = 1e-9
    qp_shortcut: bool = True
    dt_s: float = 0.001
    sim_substeps: int = 1
    end_tolerance_frac: float = 0.03
    velocity_tolerance_mps: float = 0.1
    t_min_s: float = 0.02
    t_max_s: float = 2.0
    t_guess_s: float = 0.25
    floor_fraction: float = 1.0
    monotone_check_s: float = 0.0
    resolution_s: float = 0.001
    early_stop: bool = True
    profile_dt_s: float = 0.005

    def __post_init__(self) -> None:
        """Validate the fields (raises InvalidInput naming each bad one)."""
        problems: list[str] = []

        def rng(name: str, lo: float, hi: float, lo_open: bool = False) -> None:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or (isinstance(v, float) and math.isnan(v)):
                problems.append(f"{name}={_short(v)}: not a number")
                return
            ok = (lo < v if lo_open else lo <= v) and v <= hi
            if not ok:
                problems.append(f"{name}={_short(v)}: valid range {'(' if lo_open else '['}{lo:g}, {hi:g}]")

        for name, (lo, hi, lo_open) in RANGES.items():
            rng(name, lo, hi, lo_open=lo_open)
        sub = self.sim_substeps
        if not isinstance(sub, int) or isinstance(sub, bool) or not SUBSTEPS_RANGE[0] <= sub <= SUBSTEPS_RANGE[1]:
            problems.append(f"sim_substeps={_short(sub)}: an integer in [1, 100]")
        for name, choices in CHOICES.items():
            if getattr(self, name) not in choices:
                problems.append(f"{name}={getattr(self, name)!r}: choices {', '.join(choices)}")
        for f in dataclasses.fields(self):
            if f.type in ("bool",) and not isinstance(getattr(self, f.name), bool):
                problems.append(f"{f.name}={getattr(self, f.name)!r}: true or false")
        if not problems and self.t_min_s >= self.t_max_s:
            problems.append(f"t_min_s={self.t_min_s!r} must be below t_max_s={self.t_max_s!r}")
        if not problems and self.resolution_s < self.dt_s * (1 - 1e-9):
            problems.append(f"resolution_s={self.resolution_s!r} must be at least dt_s={self.dt_s!r}")
        if problems:
            raise InvalidInput("invalid FastParams: " + "; ".join(problems))

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any] | None) -> FastParams:
        """FastParams from a mapping of field names to values: the one parser of the CLI and the app.

        Values may be typed (JSON: numbers, booleans, strings) or text (the CLI's ``--param k=v``):
        numbers from ``"400"``/``"1e-4"``/``"inf"``, booleans from ``true/false/1/0``, choices as given.
        Raises InvalidInput naming the key, the value and the valid names, type or range.
        """
        if values is None:
            return cls()
        if not isinstance(values, Mapping):
            raise InvalidInput(f"FAST parameters must be a mapping of names to values, got {type(values).__name__}")
        fields = {f.name: f for f in dataclasses.fields(cls)}
        defaults = cls()
        changes: dict[str, Any] = {}
        problems: list[str] = []
        for key, raw in values.items():
            if not isinstance(key, str) or key not in fields:
                problems.append(f"unknown parameter {str(key)[:60]!r}; valid: {', '.join(fields)}")
                continue
            try:
                changes[key] = _coerce(key, raw, getattr(defaults, key))
            except InvalidInput as exc:
                problems.append(str(exc))
        if problems:
            raise InvalidInput("invalid FastParams: " + "; ".join(problems))
        return cls(**changes)

    @classmethod
    def from_items(cls, items: Iterable[str]) -> FastParams:
        """FastParams from ``NAME=VALUE`` strings (the CLI's ``--param``, the app's form) by :meth:`from_mapping`.

        Raises InvalidInput naming an item that is not ``NAME=VALUE``, else as :meth:`from_mapping` does.
        """
        values: dict[str, str] = {}
        for item in items:
            name, sep, text = item.partition("=")
            if not sep or not name.strip():
                raise InvalidInput(f"--param {item[:80]!r}: expected NAME=VALUE (e.g. --param start_foot=flat)")
            values[name.strip()] = text
        return cls.from_mapping(values)

    def replace(self, **changes: Any) -> FastParams:
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The parameters as JSON-safe values (an infinite scale becomes the string ``"inf"``)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = "inf" if isinstance(v, float) and math.isinf(v) else v
        return out


def _short(v: Any) -> str:
    """A value as shown in an error: its repr, an integer of hundreds of digits cut short."""
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) >= 10**30:
        return f"an integer of more than 30 digits ({'-' if v < 0 else ''}~1e{v.bit_length() * 0.30103:.0f})"
    return repr(v)[:60]


def _coerce(key: str, raw: Any, default: Any) -> Any:
    """``raw`` as the type of ``default`` (bool, int, float or a choice string); InvalidInput otherwise."""
    shown = repr(raw)[:60]
    if isinstance(default, bool):
        if isinstance(raw, bool):
            return raw
        if isinstance(raw, str) and raw.strip().lower() in ("true", "false", "1", "0"):
            return raw.strip().lower() in ("true", "1")
        raise InvalidInput(f"{key}={shown}: expected true or false")
    if isinstance(default, int):
        if isinstance(raw, int) and not isinstance(raw, bool):
            return raw
        if isinstance(raw, str):
            try:
                return int(raw.strip())
            except ValueError:
                pass
        raise InvalidInput(f"{key}={shown}: expected an integer")
    if isinstance(default, float):
        if isinstance(raw, (int, float)) and not isinstance(raw, bool):
            try:
                return float(raw)
            except OverflowError:  # a JSON integer like 10**400
                raise InvalidInput(f"{key}: an integer too large for a number; expected a finite number") from None
        if isinstance(raw, str):
            try:
                return float(raw.strip())
            except ValueError:
                pass
        raise InvalidInput(f"{key}={shown}: expected a number")
    if not isinstance(raw, str):
        raise InvalidInput(f"{key}={shown}: expected one of {', '.join(CHOICES.get(key, ()))}")
    return raw.strip()


# -- the work of one estimate (bounds for servers) ---------------------------------------------------

#: Most integration steps (control steps × ``sim_substeps``, summed over its trials) one estimate runs: the
#: search stops there (status ``work_limit``). The default parameters' estimates take 300-3,000.
MAX_WORK_STEPS = 1_000_000
#: :func:`check_work` refuses parameters under which MAX_WORK_STEPS affords fewer full-length trials than this.
MIN_FULL_TRIALS = 20
#: Most grid steps the search's linear scan takes above the floor before it gives way to a ladder and a
#: bisection (:mod:`decart_kin.fast._search`).
MAX_SCAN = 300
#: Ratio of the search's ladders: the floor's downward one (when the floor passes) and the one past MAX_SCAN.
LADDER = 1.25
#: Largest memory estimate (:attr:`FastWork.memory_bytes`) :func:`check_work` accepts [bytes].
MAX_WORK_BYTES = 512 * 1024 * 1024
_BYTES_PER_SAMPLE_VALUE = 32  #: one Python float kept in a trial's profile tuples [bytes]


@dataclass(frozen=True)
class FastWork:
    """Upper bounds on the work of one FAST estimate, from its parameters alone.

    Attributes:
        steps_per_trial: integration steps of the longest trial, ``ceil(t_max_s / dt_s) · sim_substeps``.
        max_trials: most trials the search can run (the floor's ladder, the scan, the ladder and bisection
            past the scan cap, the monotone check).
        max_steps: ``steps_per_trial · max_trials``, at most MAX_WORK_STEPS (where the search stops).
        memory_bytes: estimate of the peak memory of the estimate's arrays and kept profiles [bytes].
    """

    steps_per_trial: int
    max_trials: int
    max_steps: int
    memory_bytes: int


def _search_grid(p: FastParams) -> tuple[int, int, int]:
    r = p.resolution_s
    n_min = max(1, math.ceil(p.t_min_s / r - 1e-9))
    n_max = max(n_min, math.floor(p.t_max_s / r + 1e-9))
    return n_min, n_max, min(max(int(round(p.t_guess_s / r)), n_min), n_max)


def fast_work(params: FastParams, nv: int = 12) -> FastWork:
    """Bounds on the work of a FAST estimate with ``params`` on a leg of ``nv`` joints (see :class:`FastWork`).

    Worst case of the search (:mod:`decart_kin.fast._search`): the floor's downward ladder, the linear scan
    (at most ``MAX_SCAN`` + 1 grid steps), the ×1.25 ladder past it, the bisection, the monotone check.
    """
    n_min, n_max, _ = _search_grid(params)
    down, hi = 0, n_max  # the floor stepping down
    while hi > n_min:
        hi = max(n_min, min(hi - 1, int(hi / LADDER)))
        down += 1
    up, lo = 0, n_min  # the ladder past the scan cap
    while lo < n_max:
        lo = min(n_max, max(lo + 1, int(math.ceil(lo * LADDER))))
        up += 1
    bisect = math.ceil(math.log2(max(2, n_max - n_min)))
    check = int(round(params.monotone_check_s / params.resolution_s + 1e-9))
    trials = 1 + down + min(MAX_SCAN + 1, n_max - n_min) + up + bisect + check
    control = math.ceil(n_max * params.resolution_s / params.dt_s - 1e-9) + 1
    steps = control * params.sim_substeps
    per_step = (15 + 3 * nv) * 8  # foot and reference arrays, torques, velocities, q [bytes]
    samples = math.ceil(n_max * params.resolution_s / max(params.profile_dt_s, params.dt_s)) + 2
    per_trial_kept = samples * ((3 + nv) * _BYTES_PER_SAMPLE_VALUE + 120)
    memory = control * per_step + trials * per_trial_kept
    return FastWork(steps_per_trial=steps, max_trials=trials, max_steps=min(steps * trials, MAX_WORK_STEPS),
                    memory_bytes=memory)


def check_work(params: FastParams, nv: int = 12, max_steps: int = MAX_WORK_STEPS,
               max_bytes: int = MAX_WORK_BYTES) -> FastWork:
    """The :class:`FastWork` of ``params``; raises InvalidInput naming the bound when it exceeds one.

    Refused: parameters under which ``max_steps`` affords fewer than MIN_FULL_TRIALS full-length trials
    (the search itself stops at ``max_steps``), or whose memory estimate exceeds ``max_bytes``.
    """
    work = fast_work(params, nv)
    problems = []
    if work.steps_per_trial * MIN_FULL_TRIALS > max_steps:
        problems.append(
            f"{MIN_FULL_TRIALS} full-length trials need {work.steps_per_trial * MIN_FULL_TRIALS:,} integration steps "
            f"({work.steps_per_trial:,} steps per trial = ceil(t_max_s / dt_s) · sim_substeps); the bound is "
            f"{max_steps:,} steps per estimate (raise dt_s or resolution_s, lower t_max_s or sim_substeps)")
    if work.memory_bytes > max_bytes:
        problems.append(
            f"an estimated {work.memory_bytes / 2**20:,.0f} MiB of memory; the bound is {max_bytes / 2**20:,.0f} MiB "
            "(raise dt_s or profile_dt_s, lower t_max_s)")
    if problems:
        raise InvalidInput("FastParams too costly: " + "; ".join(problems))
    return work
