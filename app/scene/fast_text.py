"""Text and chart data of FAST results (pure functions of :class:`~decart_kin.fast.FastResult`; no GUI)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from decart_kin.fast import FastResult

from .events import LEGS, FastUpdated, LegName


@dataclass(frozen=True)
class Swing:
    """The joint motion of a FAST trial, for replaying it.

    Attributes:
        duration_s: T [s]. joints: names in q order. t_s: (n,) times [s]. q_rad: (n, nq) joints [rad].
    """

    duration_s: float
    joints: tuple[str, ...]
    t_s: np.ndarray
    q_rad: np.ndarray


def swing_of(result: FastResult | None) -> Swing | None:
    """The replayable motion of ``result`` (its ``trajectory``), or None without a passing trial."""
    traj = None if result is None else result.trajectory
    if traj is None:
        return None
    return Swing(float(traj.duration_s), tuple(traj.joints), np.asarray(traj.t_s, float),
                 np.asarray(traj.q_rad, float))


def limiting_text(result: FastResult | None) -> str:
    """The limit that made the fastest failing trial fail, in words ("torque of knee", ...)."""
    if result is None:
        return "–"
    lim = result.limiting
    kind, joint = lim.kind, lim.joint
    if kind in (None, "none"):
        return "tracking (no limit saturated)"
    return f"{kind} of {joint}" if joint else str(kind)


def _fmt(v: float | None, spec: str) -> str:
    return "–" if v is None else format(float(v), spec)


def results_table(results: Mapping[Any, FastResult | None], status: Mapping[Any, str]) -> str:
    """A markdown table: FAST, swing length, apex, walking velocity, limiting factor and status per leg.

    The legs are DecARt and DecARt-S, and any other leg (an uploaded robot) by its name.
    """
    cols = list(results)
    rows = (
        ("FAST [s]", lambda r: r.fast_s, ".3f"),
        ("swing L [m]", lambda r: r.swing_length_m, ".3f"),
        ("apex [m]", lambda r: r.apex_m, ".3f"),
        ("L/FAST [m/s]", lambda r: r.walking_velocity_mps, ".2f"),
        ("bound [s] (no controller)", lambda r: r.fast_bound_s, ".4f"),
        ("FAST / bound", lambda r: r.fast_over_bound, ".3f"),
    )
    lines = ["| | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for label, get, spec in rows:
        cells = (_fmt(None if results[c] is None else get(results[c]), spec) for c in cols)
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines.append("| status | " + " | ".join(status.get(c, "") for c in cols) + " |")
    lines.append("")
    lines.append("**Limiting factor** (what made the fastest failing trial fail): " + "; ".join(
        f"{c}: {limiting_text(results[c])}" for c in cols) + ".")
    pairs = [f"{c}: {non_monotone_text(results[c])}" for c in cols
             if results[c] is not None and results[c].non_monotone]  # type: ignore[union-attr]
    if pairs:
        lines.append("**Non-monotone** (a pass, then a longer duration that fails): " + "; ".join(pairs) + ".")
    return "\n".join(lines)


def non_monotone_text(result: FastResult | None) -> str:
    """The non-monotone pairs of a result ("0.135 s ✓ / 0.136 s ✗, ..."), or '' without any."""
    if result is None:
        return ""
    return ", ".join(f"{a:.3f} s ✓ / {b:.3f} s ✗" for a, b in result.non_monotone)


def bound_note(result: FastResult | None) -> str:
    """The bound beside FAST, and any non-monotone pairs, for the chart's note (markdown)."""
    if result is None or result.bound is None:
        return ""
    b = "none (gravity alone exceeds a limit)" if result.fast_bound_s is None else f"{result.fast_bound_s:.4f} s"
    ratio = "" if result.fast_over_bound is None else f", FAST/bound {result.fast_over_bound:.3f}"
    out = f" Controller-free bound {b}{ratio} ({result.bound.kind} {', '.join(result.bound.active)})."
    if result.non_monotone:
        out += f" Non-monotone: {non_monotone_text(result)}."
    return out


def bracket(result: FastResult) -> tuple[float | None, float | None]:
    """(failing, passing) durations [s] of the search's final bracket: the trial the chart draws dashed, and FAST.

    The failing end is the slowest failing trial below FAST (the slowest one tried when none passed),
    the rule of :func:`decart_kin.fast.plot.limit_chart`.
    """
    fast = result.fast_s
    below = [t.duration_s for t in result.trials if not t.passed and (fast is None or t.duration_s < fast)]
    return (max(below) if below else None), fast


def _mark(duration_s: float, passed: bool) -> str:
    return f"{duration_s:.3f} s {'✓' if passed else '✗'}"


def trial_lines(trials: Mapping[LegName, Sequence[str]],
                results: Mapping[LegName, FastResult | None] | None = None) -> str:
    """The trials of a run, one line per leg (markdown).

    A leg whose search has ended lists every trial of its result, shortest first, with the final
    bracket (the failing trial the chart draws dashed, and FAST) in bold between brackets; a leg still
    searching lists the trials reported so far.
    """
    out = []
    for leg, lines in trials.items():
        result = None if results is None else results.get(leg)
        if result is not None and result.trials:
            lo, hi = bracket(result)
            cells = []
            for t in sorted(result.trials, key=lambda t: t.duration_s):
                cell = _mark(t.duration_s, t.passed)
                if t.duration_s in (lo, hi):
                    cell = f"**[{cell}]**"
                cells.append(cell)
            out.append(f"**{leg}** trials ({len(cells)}, shortest first; bold: the final bracket): "
                       + " · ".join(cells))
        elif lines:
            marks = " · ".join(t.removeprefix("T = ").replace(" s passed", " s ✓").replace(" s failed", " s ✗")
                               for t in lines)
            out.append(f"**{leg}** trials so far: {marks}")
    return "  \n".join(out)


def summary_line(e: FastUpdated) -> str:
    """One line of a run's FAST results (the Design tab shows it beside its sliders)."""
    parts = []
    for leg in e.status:
        r = e.results.get(leg)
        fast = None if r is None else r.fast_s
        parts.append(f"{leg} {fast:.3f} s" if fast is not None else f"{leg} {e.status.get(leg, '')}")
    a, b = (None if e.results.get(k) is None else e.results[k].fast_s for k in LEGS)  # type: ignore[union-attr]
    ratio = f" (DecARt-S / DecARt = {b / a:.2f})" if a and b else ""
    return f"**FAST (run {e.run})**: " + " · ".join(parts) + ratio
