"""What one walking simulation is asked to do (:class:`WalkConfig`) and what it found (:class:`WalkResult`).

This module is the contract between the biped models (:mod:`decart_kin.biped`), the controller
and simulation loop (:mod:`decart_kin.walk`), and the shells around them (``decart walk``,
``POST /api/walk``, the Walk tab). Every value is validated here, once: a bad value raises
:class:`~decart_kin.errors.InvalidInput` naming the value and its valid range (the CLI exits 2).
Units are SI; frames follow DECART.md (x forward, y left, z up).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Final, Literal

from ..errors import InvalidInput

PushDirection = Literal["sagittal", "lateral"]
PUSH_DIRECTIONS: Final[tuple[str, ...]] = ("sagittal", "lateral")
TerrainKind = Literal["flat", "rough"]
RobotName = Literal["decart", "decart_s", "g1"]
#: The robots ``decart walk --robot`` knows: DecARt, its serial twin DecARt-S, the Unitree G1.
ROBOTS: Final[tuple[str, ...]] = ("decart", "decart_s", "g1")

#: Valid ranges (inclusive) of the configuration's numbers.
SPEED_RANGE_MPS: Final = (0.0, 3.0)
DURATION_RANGE_S: Final = (0.1, 120.0)
SEED_RANGE: Final = (0, 2**32 - 1)
PUSH_FORCE_RANGE_N: Final = (-2000.0, 2000.0)
PUSH_DURATION_RANGE_S: Final = (0.001, 2.0)
TERRAIN_HEIGHT_RANGE_M: Final = (0.0, 0.1)
#: A push lasts this long unless told otherwise [s] (the walking issue: 200 ms).
DEFAULT_PUSH_S: Final = 0.2


def _check_range(name: str, value: float, lo: float, hi: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidInput(f"{name}: {value!r} is not a number; expected {lo:g} to {hi:g} {unit}".rstrip())
    v = float(value)
    if not math.isfinite(v) or not lo <= v <= hi:
        raise InvalidInput(f"{name}: {value!r} is out of range; expected {lo:g} to {hi:g} {unit}".rstrip())
    return v


@dataclass(frozen=True)
class Push:
    """A force on the torso's centre of mass, held for ``duration_s`` from ``at_s``.

    Attributes:
        force_n: signed force [N]: + is forward (sagittal) or left (lateral), - backward or right.
        at_s: simulation time the push starts [s].
        direction: ``"sagittal"`` (along world x) or ``"lateral"`` (along world y).
        duration_s: how long the force is held [s].
    """

    force_n: float
    at_s: float
    direction: PushDirection = "sagittal"
    duration_s: float = DEFAULT_PUSH_S

    def __post_init__(self) -> None:
        _check_range("push force", self.force_n, *PUSH_FORCE_RANGE_N, "N")
        _check_range("push time", self.at_s, 0.0, DURATION_RANGE_S[1], "s")
        _check_range("push duration", self.duration_s, *PUSH_DURATION_RANGE_S, "s")
        if self.direction not in PUSH_DIRECTIONS:
            raise InvalidInput(f"push direction: {self.direction!r}; expected one of {', '.join(PUSH_DIRECTIONS)}")

    def force_world(self) -> tuple[float, float, float]:
        """The force as a world vector [N]."""
        return (self.force_n, 0.0, 0.0) if self.direction == "sagittal" else (0.0, self.force_n, 0.0)


@dataclass(frozen=True)
class Terrain:
    """The ground: ``flat``, or ``rough`` (a seeded heightfield of heights within +-``height_m``)."""

    kind: TerrainKind = "flat"
    height_m: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in ("flat", "rough"):
            raise InvalidInput(f"terrain: {self.kind!r}; expected 'flat' or 'rough:H' (H in m)")
        _check_range("terrain height", self.height_m, *TERRAIN_HEIGHT_RANGE_M, "m")
        if self.kind == "flat" and self.height_m != 0.0:
            raise InvalidInput(f"terrain height: {self.height_m!r} m on flat terrain; expected 0 (or use rough:H)")

    @classmethod
    def parse(cls, text: str) -> Terrain:
        """``"flat"`` or ``"rough:H"`` (H in metres, e.g. ``rough:0.05``)."""
        if text == "flat":
            return cls()
        kind, sep, h = text.partition(":")
        if kind != "rough" or not sep:
            raise InvalidInput(f"terrain: {text[:40]!r}; expected 'flat' or 'rough:H' (H in m, 0 to 0.1)")
        try:
            height = float(h)
        except ValueError:
            raise InvalidInput(f"terrain height: {h[:40]!r} is not a number; expected 0 to 0.1 m") from None
        return cls("rough", height)

    def __str__(self) -> str:
        return "flat" if self.kind == "flat" else f"rough:{self.height_m:g}"


@dataclass(frozen=True)
class WalkConfig:
    """One walking simulation: commanded speed, how long, seed, pushes, terrain.

    Attributes:
        speed_mps: commanded forward walking speed [m/s] (reached by a ramp, see the controller).
        duration_s: simulated time [s].
        seed: seeds everything random in the run (the terrain, any noise): same seed, same result.
        pushes: forces applied to the torso during the run.
        terrain: the ground.
    """

    speed_mps: float = 0.5
    duration_s: float = 10.0
    seed: int = 0
    pushes: tuple[Push, ...] = ()
    terrain: Terrain = field(default_factory=Terrain)

    def __post_init__(self) -> None:
        _check_range("speed", self.speed_mps, *SPEED_RANGE_MPS, "m/s")
        _check_range("duration", self.duration_s, *DURATION_RANGE_S, "s")
        seed_ok = isinstance(self.seed, int) and not isinstance(self.seed, bool)
        if not seed_ok or not SEED_RANGE[0] <= self.seed <= SEED_RANGE[1]:
            raise InvalidInput(f"seed: {self.seed!r}; expected an integer 0 to {SEED_RANGE[1]}")
        for p in self.pushes:
            if p.at_s > self.duration_s:
                raise InvalidInput(f"push time: {p.at_s:g} s is after the end of the run; "
                                   f"expected 0 to {self.duration_s:g} s")


@dataclass
class WalkResult:
    """What a walking simulation found. A fall is a result (``walked`` false), not an error.

    The first keys are the CLI's ``--json`` keys, named by the walking issue; keep them.

    Attributes:
        walked: the robot did not fall during the whole run.
        fell_at_s: simulation time of the fall [s], or None.
        distance_m: forward (x) distance of the torso from start to end (or to the fall) [m].
        mean_speed_mps: ``distance_m`` over the time walked [m/s].
        steps: footsteps taken (touch-downs).
        peak_torque_ratio: per motor (``left_leg_pitch_motor``, ...), the largest |torque| / limit over
            every control step, as applied in the plant.
        max_loop_residual_m: the largest closed-chain loop residual over the run [m] (0 for a serial robot).
        real_time_factor: simulated seconds per wall-clock second (above 1: faster than real time).
        p99_loop_residual_m: the 99th percentile of the loop residual over control steps [m].
        seed: the run's seed.
        timestep_s: the plant's (MuJoCo's) timestep [s].
        control_hz: the controller's rate [Hz].
        duration_s: the simulated time asked for [s].
        commanded_speed_mps: the commanded speed [m/s].
        limited_by: what ended or limited the run, in words (e.g. "fell: torso height 0.41 m < 0.5 m").
        robot: which robot walked (``decart``, ``decart_s``, ``g1``).
        terrain: the terrain, as ``flat`` or ``rough:H``.
        steady_speed_mps: mean forward (x) speed of the torso over the steady window, the last
            :data:`STEADY_FRACTION` of the run (after the speed ramp and any push), or None when it fell.
            The searches compare it with the commanded speed.
        extra: anything else the simulation reports; ``extra["record"]`` (the trajectory arrays of
            ``record=True``) is written by :mod:`decart_kin.walk.record`, never put in the JSON.
    """

    walked: bool
    fell_at_s: float | None
    distance_m: float
    mean_speed_mps: float
    steps: int
    peak_torque_ratio: dict[str, float]
    max_loop_residual_m: float
    real_time_factor: float
    p99_loop_residual_m: float = 0.0
    seed: int = 0
    timestep_s: float = 0.0
    control_hz: float = 0.0
    duration_s: float = 0.0
    commanded_speed_mps: float = 0.0
    limited_by: str = ""
    robot: str = ""
    terrain: str = "flat"
    steady_speed_mps: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The result as JSON-ready values (finite floats, None for no fall or a non-finite value).

        ``extra`` is merged in, except ``extra["record"]`` (arrays: see :mod:`decart_kin.walk.record`).
        """
        extra = {k: v for k, v in self.extra.items() if k != "record"}
        out = asdict(replace(self, extra={}))
        out.pop("extra")
        out.update(extra)
        return _finite(out)


#: The steady window of a run: its last fraction, over which ``steady_speed_mps`` is measured.
STEADY_FRACTION: Final = 0.5


def _finite(obj: Any) -> Any:
    """``obj`` with numpy scalars/arrays as Python values and non-finite floats as None."""
    if hasattr(obj, "tolist") and not isinstance(obj, str | bytes):
        obj = obj.tolist()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    return obj


@dataclass(frozen=True)
class RobotRef:
    """Which robot walks, as plain picklable values (sent to search workers, which build it once each).

    Attributes:
        name: ``decart`` (the design's biped), ``decart_s`` (its serial twin DecARt-S) or ``g1``.
        design_toml: the design's TOML text (DecARt and DecARt-S), None for the shipped default design.
        g1_urdf: path of the G1 URDF (``g1``), None for ``../shared/peers/g1`` (``$DECART_SHARED/peers``).
    """

    name: str = "decart"
    design_toml: str | None = None
    g1_urdf: str | None = None

    def __post_init__(self) -> None:
        if self.name not in ROBOTS:
            raise InvalidInput(f"robot: {self.name!r}; expected one of {', '.join(ROBOTS)}")
        if self.name == "g1" and self.design_toml is not None:
            raise InvalidInput("a design applies to DecARt and DecARt-S only, not to the G1")

    def build(self) -> Any:
        """The :class:`decart_kin.biped.WalkingRobot`.

        Raises:
            InvalidInput: it cannot be built, or cannot hold its standing pose
                (:func:`decart_kin.biped.standing_problems`: joint ranges, CoM over the feet, motor efforts).
        """
        from .. import biped
        from ..design import default_design, loads

        if self.name == "g1":
            from ..fast.peers import peer_path

            path = self.g1_urdf or peer_path("G1")
            if path is None:
                raise InvalidInput("robot g1: the G1 URDF is absent from ../shared/peers/g1 (set DECART_SHARED to "
                                   "the folder holding peers/)")
            robot = biped.g1_robot(str(path))
        else:
            design = loads(self.design_toml, source="design") if self.design_toml is not None else default_design()
            robot = biped.decart_robot(design, variant="serial" if self.name == "decart_s" else "decart")
        problems = biped.standing_problems(robot)
        if problems:
            more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
            raise InvalidInput(f"{self.label()} cannot stand on this design: {problems[0]}{more}")
        return robot

    def label(self) -> str:
        """A human name: DecARt, DecARt-S or G1."""
        return {"decart": "DecARt", "decart_s": "DecARt-S", "g1": "G1"}[self.name]
