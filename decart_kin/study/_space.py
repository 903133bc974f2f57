"""The design points of a study: a grid, a quasi-random sample and a product of catalogue actuators.

A point is a mapping of changes to the base design: flat design keys (``leg_pitch_motor.effort``) to
numbers, and motors (``leg_pitch_motor``) to catalogue actuator names. Bad specifications raise
:class:`~decart_kin.errors.InvalidInput` naming the bad value and the valid range.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from ..actuators import load_catalogue
from ..conventions import MOTORS
from ..design import FIELD_MAP
from ..errors import InvalidInput

#: Most points of one study (grid, sample and actuator product multiplied).
MAX_POINTS = 100_000
#: Most values along one grid axis, and most samples.
MAX_AXIS = 1000
#: Largest sampler seed (NumPy's seeds are 32-bit unsigned).
MAX_SEED = 2**32 - 1
SampleMethod = Literal["sobol", "halton"]
Point = Mapping[str, float | str]


@dataclass(frozen=True)
class Axis:
    """A grid axis: ``n`` evenly spaced values of ``key`` from ``lo`` to ``hi`` (both included)."""

    key: str
    lo: float
    hi: float
    n: int

    def values(self) -> list[float]:
        """The axis values (``lo`` alone when n = 1)."""
        if self.n == 1:
            return [self.lo]
        return [self.lo + (self.hi - self.lo) * i / (self.n - 1) for i in range(self.n)]


@dataclass(frozen=True)
class Range:
    """A sampled key: uniform in [lo, hi] (quasi-random)."""

    key: str
    lo: float
    hi: float


@dataclass(frozen=True)
class Choice:
    """A motor and the catalogue actuators it takes in turn."""

    motor: str
    actuators: tuple[str, ...]


def _key(key: str, flag: str) -> None:
    if key not in FIELD_MAP:
        raise InvalidInput(f"{flag} {key!r}: unknown design key; valid keys: {', '.join(FIELD_MAP)}")


def _number(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InvalidInput(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise InvalidInput(f"{what}: {text!r} is not a finite number")
    return v


def _bounds(flag: str, key: str, lo: float, hi: float) -> None:
    spec = FIELD_MAP[key]
    for v in (lo, hi):
        if not spec.lower <= v <= spec.upper:
            raise InvalidInput(f"{flag} {key}: {v:g} is out of range; valid range of {key} "
                               f"[{spec.lower:g}, {spec.upper:g}] {spec.unit}")
    if lo > hi:
        raise InvalidInput(f"{flag} {key}: LO {lo:g} is above HI {hi:g}; need LO <= HI")


def parse_vary(text: str) -> Axis:
    """``KEY=LO:HI:N`` -> :class:`Axis` (N values from LO to HI, 1 <= N <= MAX_AXIS)."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    parts = rest.split(":")
    if not sep or len(parts) != 3:
        raise InvalidInput(f"--vary {text!r}: expected KEY=LO:HI:N, e.g. leg_pitch_motor.effort=60:240:4")
    _key(key, "--vary")
    lo, hi = _number(parts[0], f"--vary {key} LO"), _number(parts[1], f"--vary {key} HI")
    try:
        n = int(parts[2])
    except ValueError:
        raise InvalidInput(f"--vary {key} N: {parts[2]!r} is not an integer; valid range [1, {MAX_AXIS}]") from None
    if not 1 <= n <= MAX_AXIS:
        raise InvalidInput(f"--vary {key} N: {n} is out of range; valid range [1, {MAX_AXIS}]")
    _bounds("--vary", key, lo, hi)
    if n > 1 and lo == hi:
        raise InvalidInput(f"--vary {key}: LO = HI = {lo:g} with N = {n}; use N = 1 or LO < HI")
    return Axis(key, lo, hi, n)


def parse_sample(text: str) -> Range:
    """``KEY=LO:HI`` -> :class:`Range`."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    parts = rest.split(":")
    if not sep or len(parts) != 2:
        raise InvalidInput(f"--sample {text!r}: expected KEY=LO:HI, e.g. thigh_mass=0.2:1.5")
    _key(key, "--sample")
    lo, hi = _number(parts[0], f"--sample {key} LO"), _number(parts[1], f"--sample {key} HI")
    _bounds("--sample", key, lo, hi)
    return Range(key, lo, hi)


def parse_actuator(text: str) -> Choice:
    """``MOTOR=a,b,c`` -> :class:`Choice`; every name must be in the catalogue."""
    motor, sep, rest = text.partition("=")
    motor = motor.strip()
    if not sep or motor not in MOTORS:
        raise InvalidInput(f"--actuator {text!r}: expected MOTOR=NAME[,NAME...] with MOTOR one of {', '.join(MOTORS)}")
    names = tuple(n.strip() for n in rest.split(",") if n.strip())
    if not names:
        raise InvalidInput(f"--actuator {motor}: no actuator names; valid names: {', '.join(load_catalogue())}")
    cat = load_catalogue()
    for n in names:
        cat[n]  # raises naming the valid names
    if len(set(names)) != len(names):
        raise InvalidInput(f"--actuator {motor}: a name repeats: {', '.join(names)}")
    return Choice(motor, names)


@dataclass(frozen=True)
class Space:
    """A study's design space: grid axes × actuator choices, times an optional quasi-random sample."""

    axes: tuple[Axis, ...] = ()
    ranges: tuple[Range, ...] = ()
    choices: tuple[Choice, ...] = ()
    n_samples: int = 0
    method: SampleMethod = "sobol"
    seed: int = 0

    def __post_init__(self) -> None:
        """Check that keys do not repeat, sample settings agree, and the point count stays bounded."""
        keys = [a.key for a in self.axes] + [r.key for r in self.ranges]
        if len(set(keys)) != len(keys):
            raise InvalidInput(f"a design key is varied twice: {', '.join(keys)}")
        motors = [c.motor for c in self.choices]
        if len(set(motors)) != len(motors):
            raise InvalidInput(f"--actuator names a motor twice: {', '.join(motors)}")
        for k in keys:
            owner = k.split(".", 1)[0]
            if owner in motors:
                raise InvalidInput(f"{k} is varied and {owner} takes catalogue actuators; choose one")
        if self.ranges and not 1 <= self.n_samples <= MAX_AXIS:
            raise InvalidInput(f"--n {self.n_samples}: out of range; with --sample give --n in [1, {MAX_AXIS}]")
        if self.n_samples and not self.ranges:
            raise InvalidInput("--n needs at least one --sample KEY=LO:HI")
        if self.method not in ("sobol", "halton"):
            raise InvalidInput(f"--method {self.method!r}: choices sobol, halton")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed <= MAX_SEED:
            raise InvalidInput(f"--seed {self.seed!r}: out of range; valid range [0, {MAX_SEED}]")
        if self.size > MAX_POINTS:
            raise InvalidInput(f"the study has {self.size} points; at most {MAX_POINTS}")
        if self.size == 0:
            raise InvalidInput("an empty study: give --vary, --sample with --n, or --actuator")

    @property
    def size(self) -> int:
        """Number of points."""
        n = math.prod(a.n for a in self.axes) * math.prod(len(c.actuators) for c in self.choices)
        if self.ranges:
            n *= self.n_samples
        return n if (self.axes or self.choices or self.ranges) else 0

    @property
    def columns(self) -> tuple[str, ...]:
        """The varied keys and motors, in point order (outermost first)."""
        return tuple([c.motor for c in self.choices] + [a.key for a in self.axes] + [r.key for r in self.ranges])

    @property
    def row_length(self) -> int:
        """Points along the fastest-varying grid axis (1 for a sampled study): the grid's row length."""
        inner = [len(c.actuators) for c in self.choices] + [a.n for a in self.axes]
        return 1 if self.ranges or not inner else inner[-1]

    def neighbours(self, i: int, reverse: bool = False) -> tuple[int, int, int, int, int, int]:
        """Indices of point ``i``'s warm-start neighbours (left, up, diag, left2, up2, diag2; -1 for none).

        Left is one step back along the fastest-varying grid axis, up one step back along the next
        axis (up2 two steps), diag/diag2 back along both; a sampled study has no grid, so none.
        ``reverse`` mirrors them (one step *forward* along each axis): the neighbours of a point
        when the grid is walked from its last point back to its first.
        """
        inner = [len(c.actuators) for c in self.choices] + [a.n for a in self.axes]
        if self.ranges or not inner:
            return (-1, -1, -1, -1, -1, -1)
        n = inner[-1]
        rows = inner[-2] if len(inner) >= 2 else 1
        col = i % n
        row = (i // n) % rows
        if reverse:  # mirror: column n-1-col and row rows-1-row, steps of +1 and +n
            col, row, step, line = n - 1 - col, rows - 1 - row, 1, n
        else:
            step, line = -1, -n
        left = i + step if col >= 1 else -1
        left2 = i + 2 * step if col >= 2 else -1
        up = i + line if row >= 1 else -1
        diag = up + step if up >= 0 and col >= 1 else -1
        up2 = i + 2 * line if row >= 2 else -1
        diag2 = up2 + step if up2 >= 0 and col >= 1 else -1
        return (left, up, diag, left2, up2, diag2)

    def _samples(self) -> list[dict[str, float]]:
        if not self.ranges:
            return [{}]
        from scipy.stats import qmc

        d = len(self.ranges)
        if self.method == "sobol":
            gen = qmc.Sobol(d, scramble=True, seed=self.seed)
            u = gen.random(self.n_samples)  # not a power of two: scipy warns, the points stay valid
        else:
            u = qmc.Halton(d, scramble=True, seed=self.seed).random(self.n_samples)
        return [{r.key: float(r.lo + (r.hi - r.lo) * x) for r, x in zip(self.ranges, row, strict=True)} for row in u]

    def points(self) -> list[dict[str, float | str]]:
        """Every point in a fixed order: actuator choices, then grid axes (the last fastest), then samples."""
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Sobol balance warning for n not a power of two
            samples = self._samples()
        out: list[dict[str, float | str]] = []
        grids = [a.values() for a in self.axes]
        for acts in itertools.product(*(c.actuators for c in self.choices)):
            for vals in itertools.product(*grids):
                for s in samples:
                    p: dict[str, float | str] = {c.motor: a for c, a in zip(self.choices, acts, strict=True)}
                    p.update({a.key: v for a, v in zip(self.axes, vals, strict=True)})
                    p.update(s)
                    out.append(p)
        return out


def space_from_args(vary: Sequence[str] = (), sample: Sequence[str] = (), actuator: Sequence[str] = (),
                    n: int = 0, method: str = "sobol", seed: int = 0) -> Space:
    """A :class:`Space` from the CLI's ``--vary``, ``--sample``, ``--actuator``, ``--n`` strings."""
    return Space(tuple(parse_vary(v) for v in vary), tuple(parse_sample(s) for s in sample),
                 tuple(parse_actuator(a) for a in actuator), int(n), method, int(seed))  # type: ignore[arg-type]
