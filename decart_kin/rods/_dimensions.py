"""The ankle rod linkage as design parameters: the ``[rods]`` section of a design file.

This module only holds the data (a frozen dataclass, the flat keys with unit and
range, and parsing that collects every problem); the solver and the loop-closure
validation live in :mod:`decart_kin.rods`. See ``docs/rods.md`` for the geometry.

Angles about +y follow the leg's convention: a direction at angle ``a`` is
``u(a) = Ry(a) x = (cos a, 0, -sin a)`` (0 = forward, +pi/2 = straight down).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

SECTION = "rods"


@dataclass(frozen=True)
class RodGeometry:
    """Rod linkage of the two ankle motors (SI units: m, rad). One planar channel per motor.

    Channel ``a`` (motor ``ankle_motor_a``) lies in the plane y = +``lateral_offset``,
    channel ``b`` in y = -``lateral_offset``. Per channel: a quartered double crank
    on the motor drives an idler on the knee link through two parallel rods along the
    thigh (front and rear), that idler drives a lever on the lower knee axis through
    two parallel rods along the knee link (front and rear), and that lever drives the
    foot through one pushrod along the shin.
    """

    motor_x: float  #: [m] ankle motor axes, forward of the leg-length axis (hip_link frame)
    motor_height: float  #: [m] ankle motor axes above the leg-length axis (on the hip link)
    lateral_offset: float  #: [m] channel planes at y = +/- this (a left, b right)
    thigh_crank_radius: float  #: [m] motor crank and knee idler arms of the thigh rods
    thigh_front_phase: float  #: [rad] direction of the front thigh arm at motor angle 0
    thigh_rear_phase: float  #: [rad] direction of the rear thigh arm at motor angle 0
    knee_crank_radius: float  #: [m] idler and lever arms of the knee-link rods
    knee_front_phase: float  #: [rad] direction of the front knee arm at motor angle 0
    knee_rear_phase: float  #: [rad] direction of the rear knee arm at motor angle 0
    lever_radius: float  #: [m] pushrod lever arm on the lower knee axis
    foot_x: float  #: [m] pushrod attachment on the foot, forward of the ankle (foot frame)
    foot_z: float  #: [m] pushrod attachment on the foot, above the ankle (foot frame)
    foot_lateral_offset: float  #: [m] pushrod attachments at y = +/- this on the foot
    pushrod_length_over_shin: float  #: [m] pushrod length minus the shin length (thigh_length)
    ankle_pitch_lower: float  #: [rad] lower end of the ankle pitch the rods must serve
    ankle_pitch_upper: float  #: [rad] upper end of the ankle pitch the rods must serve
    ankle_roll_limit: float  #: [rad] the rods must serve ankle roll within +/- this


#: (key, unit, lower, upper, meaning) of every rod parameter; flat keys are ``rods.<key>``.
SPECS: tuple[tuple[str, str, float, float, str], ...] = (
    ("motor_x", "m", -0.2, 0.2, "ankle motor axes forward of the leg-length axis (hip_link frame)"),
    ("motor_height", "m", 0.0, 0.3, "ankle motor axes above the leg-length axis"),
    ("lateral_offset", "m", 0.005, 0.2, "channel planes at y = +/- this (motor a left, b right)"),
    ("thigh_crank_radius", "m", 0.005, 0.15, "arm length of the motor crank and knee idler (thigh rods)"),
    ("thigh_front_phase", "rad", -math.pi, math.pi, "front thigh arm direction at motor angle 0 (0 = forward)"),
    ("thigh_rear_phase", "rad", -math.pi, math.pi, "rear thigh arm direction at motor angle 0"),
    ("knee_crank_radius", "m", 0.005, 0.15, "arm length of the knee idler and lever (knee-link rods)"),
    ("knee_front_phase", "rad", -math.pi, math.pi, "front knee-link arm direction at motor angle 0"),
    ("knee_rear_phase", "rad", -math.pi, math.pi, "rear knee-link arm direction at motor angle 0"),
    ("lever_radius", "m", 0.005, 0.15, "pushrod lever arm on the lower knee axis"),
    ("foot_x", "m", -0.3, 0.3, "pushrod attachment on the foot, forward of the ankle"),
    ("foot_z", "m", -0.3, 0.3, "pushrod attachment on the foot, above the ankle"),
    ("foot_lateral_offset", "m", 0.005, 0.2, "pushrod attachments at y = +/- this on the foot"),
    ("pushrod_length_over_shin", "m", -0.2, 0.2, "pushrod length minus the shin length"),
    ("ankle_pitch_lower", "rad", -math.pi, math.pi, "lowest ankle pitch the rods must serve"),
    ("ankle_pitch_upper", "rad", -math.pi, math.pi, "highest ankle pitch the rods must serve"),
    ("ankle_roll_limit", "rad", 0.0, 1.5, "the rods must serve ankle roll within +/- this"),
)

_NAMES = tuple(f.name for f in dataclasses.fields(RodGeometry))
if tuple(s[0] for s in SPECS) != _NAMES:  # pragma: no cover - guards the two lists
    raise RuntimeError("rods_geometry.SPECS and RodGeometry fields disagree")


def parse(table: Any, problems: list[str]) -> RodGeometry | None:
    """A :class:`RodGeometry` from the ``[rods]`` TOML table; appends every problem to ``problems``.

    Each problem names the flat key (``rods.<key>``) and the valid range. Returns None
    when any field is bad (the caller raises one InvalidDesign with all problems).
    """
    if not isinstance(table, Mapping):
        problems.append(f"{SECTION}: expected a table, got {type(table).__name__}")
        return None
    for k in table:
        if k not in _NAMES:
            problems.append(f"{SECTION}.{k}: unknown field; valid fields: {', '.join(_NAMES)}")
    values: dict[str, float] = {}
    ok = True
    for key, unit, lo, hi, _ in SPECS:
        rng = f"valid range [{lo:g}, {hi:g}] {unit}"
        if key not in table:
            problems.append(f"{SECTION}.{key}: missing from [{SECTION}]; {rng}")
            ok = False
            continue
        v = table[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            problems.append(f"{SECTION}.{key}: {v!r} is not a number; {rng}")
            ok = False
            continue
        try:
            v = float(v)
        except OverflowError:  # an integer like 10**400
            problems.append(f"{SECTION}.{key}: an integer too large for a number is out of range; {rng}")
            ok = False
            continue
        if not math.isfinite(v) or not (lo <= v <= hi):
            problems.append(f"{SECTION}.{key}: {v!r} is out of range; {rng}")
            ok = False
            continue
        values[key] = v
    if ok and values["ankle_pitch_lower"] >= values["ankle_pitch_upper"]:
        problems.append(
            f"{SECTION}.ankle_pitch_lower: {values['ankle_pitch_lower']!r} must be below "
            f"{SECTION}.ankle_pitch_upper = {values['ankle_pitch_upper']!r}"
        )
        ok = False
    return RodGeometry(**values) if ok else None
