"""A/B comparison figures of two designs (pure functions, no GUI): reach, rod margins, mass, motors, FAST."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from decart_kin.design import Design
from decart_kin.errors import DecartError
from decart_kin.fast import FastResult
from decart_kin.rods import solve_rods

from ..events import LEGS, LegName
from ..fast_text import limiting_text

MOTORS = ("leg_pitch_motor", "leg_length_motor")


@dataclass(frozen=True)
class DesignFigures:
    """The figures of one design compared in the A/B table.

    Attributes:
        digest: the design's digest. reach_m: (shortest, longest) hip-pitch axis to ankle [m].
        leg_mass_kg: the sum of every ``*_mass`` key. rod_margin_deg: (pairs, pushrods) smallest
        dead-centre margins over the rods' working range (:func:`rod_margin_deg`; None if refused).
        motors: "key" -> (effort [N·m], velocity [rad/s]) of the leg-pitch and leg-length motors.
    """

    digest: str
    reach_m: tuple[float, float]
    leg_mass_kg: float
    rod_margin_deg: tuple[float, float] | None
    motors: dict[str, tuple[float, float]]


def rod_margin_deg(design: Design, n: int = 5) -> tuple[float, float] | None:
    """(pairs, pushrods): the smallest dead-centre margins [deg] over an n×n×3 grid of the rods' working range.

    A front/rear pair carries the ankle as long as one of its two rods is away from a dead
    centre, so a pair's margin at a pose is the larger of its two; a pushrod's is its own.
    """
    ll = design.joints["leg_length"]
    lo, hi = design.get("rods.ankle_pitch_lower"), design.get("rods.ankle_pitch_upper")
    roll = design.get("rods.ankle_roll_limit")
    g = np.meshgrid(np.linspace(ll.lower, ll.upper, n), np.linspace(lo, hi, n), np.linspace(-roll, roll, 3),
                    indexing="ij")
    try:
        state = solve_rods(design, g[0].ravel(), g[2].ravel(), g[1].ravel())
    except DecartError:
        return None
    m = np.degrees(np.asarray(state.dead_centre_margin, float))  # (poses, 10), ROD_NAMES order
    pairs = [np.maximum(m[:, c + i], m[:, c + i + 1]) for c in (0, 5) for i in (0, 2)]
    pushrods = m[:, [4, 9]]
    return float(np.nanmin(pairs)), float(np.nanmin(pushrods))


def figures(design: Design) -> DesignFigures:
    """Every design figure of the A/B table."""
    mass = sum(v for k, v in design.values().items() if k.endswith("_mass"))
    return DesignFigures(
        digest=design.digest(),
        reach_m=tuple(float(x) for x in design.ankle_reach_m),  # type: ignore[arg-type]
        leg_mass_kg=float(mass),
        rod_margin_deg=rod_margin_deg(design),
        motors={m: (design.get(f"{m}.effort"), design.get(f"{m}.velocity")) for m in MOTORS},
    )


def _f(v: float | None, spec: str) -> str:
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def _margins(m: tuple[float, float] | None) -> str:
    return "–" if m is None else f"{m[0]:.1f} / {m[1]:.1f}"


def ab_table(a: DesignFigures, b: DesignFigures, fast_a: Mapping[LegName, FastResult | None],
             fast_b: Mapping[LegName, FastResult | None]) -> str:
    """A markdown table: one row per figure, columns A and B (the difference shows in the values)."""
    rows = [
        ("design", a.digest[:8], b.digest[:8]),
    ]
    for leg in LEGS:
        ra, rb = fast_a.get(leg), fast_b.get(leg)
        rows.append((f"FAST {leg} [s]", _f(None if ra is None else ra.fast_s, ".3f"),
                     _f(None if rb is None else rb.fast_s, ".3f")))
        rows.append((f"limit {leg}", limiting_text(ra) if ra else "…", limiting_text(rb) if rb else "…"))
    rows += [
        ("reach [m]", f"{a.reach_m[0]:.3f}–{a.reach_m[1]:.3f}", f"{b.reach_m[0]:.3f}–{b.reach_m[1]:.3f}"),
        ("rod margin, pairs / pushrods [°]", _margins(a.rod_margin_deg), _margins(b.rod_margin_deg)),
        ("leg mass [kg]", f"{a.leg_mass_kg:.2f}", f"{b.leg_mass_kg:.2f}"),
    ]
    for m in MOTORS:
        short = m.removesuffix("_motor").replace("_", " ")
        rows.append((f"{short} [N·m, rad/s]", f"{a.motors[m][0]:g}, {a.motors[m][1]:g}",
                     f"{b.motors[m][0]:g}, {b.motors[m][1]:g}"))
    lines = ["| | A (pinned) | B (now) |", "|---|---|---|"]
    lines += [f"| {k} | {x} | {y} |" for k, x, y in rows]
    return "\n".join(lines)
