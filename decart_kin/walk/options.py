"""The options of ``decart walk`` (and of ``POST /api/walk``, which takes the same ones) checked into a plan.

:func:`walk_plan` is the one validator: every option is checked before anything runs, and a bad one
raises :class:`~decart_kin.errors.InvalidInput` whose message names the option, the value and its valid
range (the CLI prints it on one line and exits 2; the API answers 422). Options are the CLI's
(``speed``, ``duration``, ``serial``, ``robot``, ``seed``, ``push``, ``push_s``, ``terrain``, ``find``,
``direction``); each value may be the option's text (the CLI) or a JSON number/string (the API).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

from ..errors import InvalidInput
from .config import (
    DEFAULT_PUSH_S,
    DURATION_RANGE_S,
    PUSH_DIRECTIONS,
    PUSH_DURATION_RANGE_S,
    PUSH_FORCE_RANGE_N,
    ROBOTS,
    SEED_RANGE,
    SPEED_RANGE_MPS,
    Push,
    RobotRef,
    Terrain,
    WalkConfig,
)
from .search import SEARCH_KINDS, SearchSpec

#: Most pushes of one run.
MAX_PUSHES: Final = 32
#: Longest option text echoed back in an error [characters].
ECHO: Final = 40
#: The options :func:`walk_plan` takes.
OPTIONS: Final = ("speed", "duration", "serial", "robot", "seed", "push", "push_s", "terrain", "find", "direction")


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _show(value: Any) -> str:
    return repr(value[:ECHO]) if isinstance(value, str) else repr(value)


def number(flag: str, value: Any, default: float, lo: float, hi: float, unit: str) -> float:
    """A finite number within [lo, hi] from an option's text or JSON number (InvalidInput names value and range)."""
    if value is None:
        return default
    if isinstance(value, str):
        try:
            v = float(value)
        except ValueError:
            raise InvalidInput(f"{flag} {_show(value)}: not a number; expected {lo:g} to {hi:g} {unit}") from None
        shown = value[:ECHO]
    elif isinstance(value, int | float) and not isinstance(value, bool):
        v = float(value)
        shown = f"{v:g}"
    else:
        raise InvalidInput(f"{flag} {_show(value)}: not a number; expected {lo:g} to {hi:g} {unit}")
    if not math.isfinite(v) or not lo <= v <= hi:
        raise InvalidInput(f"{flag} {shown}: out of range; expected {lo:g} to {hi:g} {unit}")
    return v


def integer(flag: str, value: Any, default: int, lo: int, hi: int) -> int:
    """An integer within [lo, hi] from an option's text or JSON integer."""
    if value is None:
        return default
    if isinstance(value, str):
        try:
            v = int(value.strip(), 10)
        except ValueError:
            raise InvalidInput(f"{flag} {_show(value)}: not an integer; expected {lo} to {hi}") from None
    elif isinstance(value, int) and not isinstance(value, bool):
        v = value
    else:
        raise InvalidInput(f"{flag} {_show(value)}: not an integer; expected {lo} to {hi}")
    if not lo <= v <= hi:
        raise InvalidInput(f"{flag} {v}: out of range; expected an integer {lo} to {hi}")
    return v


def _choice(flag: str, value: Any, choices: Sequence[str]) -> str | None:
    if value is None:
        return None
    if not isinstance(value, str) or value not in choices:
        raise InvalidInput(f"{flag} {_show(value)}; expected one of {', '.join(choices)}")
    return value


def parse_push(text: Any, duration_s: float) -> Push:
    """A push from ``N@T[:sagittal|lateral]`` (N newtons from T seconds, for ``duration_s``)."""
    if not isinstance(text, str):
        raise InvalidInput(f"--push {_show(text)}: expected a string N@T[:sagittal|lateral] (e.g. 95@4:sagittal)")
    force, at, rest = text.partition("@")
    if not at:
        raise InvalidInput(f"--push {_show(text)}: expected N@T[:sagittal|lateral] (e.g. 95@4:sagittal)")
    when, colon, direction = rest.partition(":")
    if colon and direction not in PUSH_DIRECTIONS:
        raise InvalidInput(f"--push {_show(text)}: direction {_show(direction)}; expected sagittal or lateral")
    n = number("--push force", force, 0.0, *PUSH_FORCE_RANGE_N, "N")
    t = number("--push time", when, 0.0, 0.0, DURATION_RANGE_S[1], "s")
    return Push(force_n=n, at_s=t, direction="lateral" if direction == "lateral" else "sagittal", duration_s=duration_s)


@dataclass(frozen=True)
class WalkPlan:
    """What was asked: one run (``config``) or a search (``spec``), of the robot ``ref``."""

    ref: RobotRef
    config: WalkConfig | None = None
    spec: SearchSpec | None = None


def walk_plan(options: Mapping[str, Any], design_toml: str | None = None, design_given: bool = False) -> WalkPlan:
    """Check every option of ``decart walk`` (see the module docstring) and return the plan.

    Args:
        options: option name -> value (None or absent: the default).
        design_toml: the design of DecARt / DecARt-S (None: the shipped default).
        design_given: a design was named explicitly (``--design``): refused with ``robot=g1``.
    """
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise InvalidInput(f"unknown option {unknown[0][:ECHO]!r}; expected {', '.join(OPTIONS)}")
    o = dict.fromkeys(OPTIONS) | dict(options)
    find = _choice("--find", o["find"], SEARCH_KINDS)
    direction = _choice("--direction", o["direction"], PUSH_DIRECTIONS)
    serial = o["serial"]
    if serial is not None and not isinstance(serial, bool):
        raise InvalidInput(f"serial {_show(serial)}: expected true or false")
    robot = _choice("--robot", o["robot"], ROBOTS) or ("decart_s" if serial else "decart")
    if serial and robot != "decart_s":
        raise InvalidInput(f"--serial is DecARt-S; it cannot be combined with --robot {robot}")
    if robot == "g1" and design_given:
        raise InvalidInput("--design applies to DecARt and DecARt-S, not to --robot g1")
    terrain_text = o["terrain"] if o["terrain"] is not None else "flat"
    if not isinstance(terrain_text, str):
        raise InvalidInput(f"--terrain {_show(terrain_text)}: expected 'flat' or 'rough:H' (H in m, 0 to 0.1)")
    terrain = Terrain.parse(terrain_text)
    seed = integer("--seed", o["seed"], 0, *SEED_RANGE)
    push_s = number("--push-s", o["push_s"], DEFAULT_PUSH_S, *PUSH_DURATION_RANGE_S, "s")
    duration = number("--duration", o["duration"], 10.0, *DURATION_RANGE_S, "s")
    speed = number("--speed", o["speed"], 0.5, *SPEED_RANGE_MPS, "m/s")
    push_texts = o["push"] or []
    if isinstance(push_texts, str) or not isinstance(push_texts, Sequence):
        raise InvalidInput("--push: expected a list of N@T[:sagittal|lateral]")
    if len(push_texts) > MAX_PUSHES:
        raise InvalidInput(f"--push given {len(push_texts)} times; at most {MAX_PUSHES}")
    pushes = tuple(parse_push(t, push_s) for t in push_texts)
    ref = RobotRef(name=robot, design_toml=None if robot == "g1" else design_toml)
    if find is None:
        if direction is not None:
            raise InvalidInput("--direction applies to --find max-push only")
        config = WalkConfig(speed_mps=speed, duration_s=duration, seed=seed, pushes=pushes, terrain=terrain)
        return WalkPlan(ref=ref, config=config)
    if pushes:
        raise InvalidInput("--push applies to one run; --find max-push makes its own pushes (--direction, --push-s)")
    if find == "max-speed":
        for name in ("speed", "direction", "push_s"):
            if o[name] is not None:
                raise InvalidInput(f"{_flag(name)} applies to --find max-push or one run, not to --find max-speed")
    spec = SearchSpec(kind=find, terrain=terrain, seed=seed, direction=direction or "sagittal", speed_mps=speed,
                      trial_s=duration if o["duration"] is not None else None, push_s=push_s)
    return WalkPlan(ref=ref, spec=spec)


__all__ = ["MAX_PUSHES", "OPTIONS", "WalkPlan", "integer", "number", "parse_push", "walk_plan"]
