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


def _delta(x: float | None, y: float | None, spec: str) -> str:
    """``y - x`` with its sign, or '' when either is missing or they are equal."""
    if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)) or x == y:
        return ""
    return format(y - x, "+" + spec.lstrip("+"))


def ab_table(a: DesignFigures, b: DesignFigures, fast_a: Mapping[LegName, FastResult | None],
             fast_b: Mapping[LegName, FastResult | None]) -> str:
    """A markdown table: one row per figure, columns A, B and B − A (the change of every figure that changed)."""
    rows: list[tuple[str, str, str, str]] = [
        ("design", a.digest[:8], b.digest[:8], "" if a.digest == b.digest else "changed"),
    ]
    for leg in LEGS:
        ra, rb = fast_a.get(leg), fast_b.get(leg)
        fa, fb = (None if ra is None else ra.fast_s), (None if rb is None else rb.fast_s)
        rows.append((f"FAST {leg} [s]", _f(fa, ".3f"), _f(fb, ".3f"), _delta(fa, fb, ".3f")))
        la, lb = (limiting_text(ra) if ra else "…"), (limiting_text(rb) if rb else "…")
        rows.append((f"limit {leg}", la, lb, "changed" if ra and rb and la != lb else ""))
    ma, mb = a.rod_margin_deg, b.rod_margin_deg
    rows += [
        ("reach [m]", f"{a.reach_m[0]:.3f}–{a.reach_m[1]:.3f}", f"{b.reach_m[0]:.3f}–{b.reach_m[1]:.3f}",
         " / ".join(d for d in (_delta(a.reach_m[0], b.reach_m[0], ".3f"), _delta(a.reach_m[1], b.reach_m[1], ".3f"))
                    if d) if a.reach_m != b.reach_m else ""),
        ("rod margin, pairs / pushrods [°]", _margins(ma), _margins(mb),
         "" if ma is None or mb is None or ma == mb else
         f"{_delta(ma[0], mb[0], '.1f') or '0'} / {_delta(ma[1], mb[1], '.1f') or '0'}"),
        ("leg mass [kg]", f"{a.leg_mass_kg:.2f}", f"{b.leg_mass_kg:.2f}", _delta(a.leg_mass_kg, b.leg_mass_kg, ".2f")),
    ]
    for m in MOTORS:
        short = m.removesuffix("_motor").replace("_", " ")
        (ea, va), (eb, vb) = a.motors[m], b.motors[m]
        d = ", ".join(x for x in (_delta(ea, eb, "g"), _delta(va, vb, "g")) if x)
        rows.append((f"{short} [N·m, rad/s]", f"{ea:g}, {va:g}", f"{eb:g}, {vb:g}", d))
    lines = ["| | A (pinned) | B (now) | B − A |", "|---|---|---|---|"]
    lines += [f"| {k} | {x} | {y} | {z} |" for k, x, y, z in rows]
    return "\n".join(lines)


def changed_keys(a: Design, b: Design) -> str:
    """Markdown: every design key whose value differs between A and B, as ``key: A → B (B − A)``."""
    va, vb = a.values(), b.values()
    keys = [k for k in sorted(set(va) | set(vb)) if va.get(k) != vb.get(k)]
    if not keys:
        return "**Changed keys**: none (B is A)."
    items = []
    for k in keys:
        x, y = va.get(k), vb.get(k)
        items.append(f"{k}: {_f(x, 'g')} → {_f(y, 'g')}" + (f" ({_delta(x, y, 'g')})" if x is not None and y is not None
                                                           else ""))
    return f"**Changed keys** ({len(keys)}): " + "; ".join(items) + "."
