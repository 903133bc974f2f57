"""uPlot data of the chart that explains a FAST limit (:func:`decart_kin.fast.plot.limit_chart`).

Three plots per leg over the swing time t [s]: each moving joint's |τ|/τ_max and
|q̇|/q̇_max (1 = the limit) and the foot velocity error against its bound. The
fastest passing trial is drawn solid, the first failing one dashed; a saturated
span is drawn again, thick, over its trace. Both trials share one time grid (the
union of their sample times; a trial's series is empty past its end).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from decart_kin.fast.plot import LimitChart, TrialTrace, moving_joints

from ..theme import FAIL_STROKE, LIMIT_STROKE, PASS_STROKE, TRIAL_STROKES

Quantity = tuple[str, str]  #: (title, y label)
QUANTITIES: dict[str, Quantity] = {
    "torque": ("joint torque / its limit", "|τ|/τ_max"),
    "speed": ("joint speed / its limit", "|q̇|/q̇_max"),
    "error": ("foot velocity error vs its bound", "m/s"),
}


#: The line style in each series' legend label: uPlot's legend marker is a plain colour swatch, so a dashed
#: and a solid line of one colour looked alike there.
LINE_STYLE = {"pass": "── solid", "fail": "╌╌ dashed"}


@dataclass(frozen=True)
class UplotChart:
    """What ``gui.add_uplot`` takes: data columns (x first) and one series spec per column."""

    title: str
    data: tuple[np.ndarray, ...]
    series: tuple[dict[str, Any], ...]


def _grid(chart: LimitChart) -> np.ndarray:
    ts = [np.asarray(t.t_s, float) for t in (chart.passing, chart.failing) if t is not None and t.t_s]
    return np.unique(np.concatenate(ts)) if ts else np.zeros(1)


def _on(grid: np.ndarray, t: Sequence[float], v: Sequence[float] | np.ndarray) -> np.ndarray:
    t_arr = np.asarray(t, float)
    out = np.interp(grid, t_arr, np.asarray(v, float))
    out[(grid < t_arr[0] - 1e-12) | (grid > t_arr[-1] + 1e-12)] = np.nan
    return out


def _trials(chart: LimitChart) -> list[tuple[TrialTrace, str]]:
    return [(t, tag) for t, tag in ((chart.passing, "pass"), (chart.failing, "fail")) if t is not None and t.t_s]


def joint_chart(chart: LimitChart, kind: str) -> UplotChart:
    """|τ|/τ_max (``kind`` "torque") or |q̇|/q̇_max ("speed") of the moving joints, pass solid, fail dashed."""
    grid = _grid(chart)
    data: list[np.ndarray] = [grid, np.ones_like(grid)]
    series: list[dict[str, Any]] = [{"label": "t [s]"}, {"label": "limit", "stroke": LIMIT_STROKE, "width": 1}]
    shown = moving_joints(chart)
    for trial, tag in _trials(chart):
        for jt in trial.joints:
            if jt.joint not in shown:
                continue
            vals, lim, spans = ((jt.torque_nm, jt.torque_limit_nm, jt.torque_saturated) if kind == "torque"
                                else (jt.speed_radps, jt.speed_limit_radps, jt.speed_saturated))
            if not vals or not math.isfinite(lim):
                continue
            color = TRIAL_STROKES[shown.index(jt.joint) % len(TRIAL_STROKES)]
            ratio = _on(grid, trial.t_s, np.abs(np.asarray(vals, float)) / lim)
            style: dict[str, Any] = {"stroke": color, "width": 1.5}
            if tag == "fail":
                style["dash"] = (6, 4)
            data.append(ratio)
            series.append({"label": f"{jt.joint} T={trial.duration_s:.3f}s {tag} {LINE_STYLE[tag]}", **style})
            for a, b in spans:  # the saturated span, thick over the trace
                sat = np.where((grid >= a - 1e-12) & (grid <= b + 1e-12), ratio, np.nan)
                data.append(sat)
                series.append({"label": f"{jt.joint} saturated ({tag}) ━ thick", "stroke": color, "width": 6})
    title, _ = QUANTITIES[kind]
    return UplotChart(f"{chart.leg}: {title}", tuple(data), tuple(series))


def error_chart(chart: LimitChart) -> UplotChart:
    """The foot velocity error of both trials against the acceptance bound."""
    grid = _grid(chart)
    data: list[np.ndarray] = [grid, np.full_like(grid, chart.velocity_bound_mps)]
    series: list[dict[str, Any]] = [{"label": "t [s]"},
                                    {"label": f"bound {chart.velocity_bound_mps:g} m/s", "stroke": FAIL_STROKE,
                                     "width": 1}]
    for trial, tag in _trials(chart):
        data.append(_on(grid, trial.t_s, trial.velocity_error_mps))
        style: dict[str, Any] = {"stroke": PASS_STROKE if tag == "pass" else FAIL_STROKE, "width": 2}
        if tag == "fail":
            style["dash"] = (6, 4)
        series.append({"label": f"T={trial.duration_s:.3f}s {tag} {LINE_STYLE[tag]}", **style})
    return UplotChart(f"{chart.leg}: {QUANTITIES['error'][0]}", tuple(data), tuple(series))


def charts(chart: LimitChart) -> tuple[UplotChart, UplotChart, UplotChart]:
    """The three plots of one leg: torque, speed, foot velocity error."""
    return joint_chart(chart, "torque"), joint_chart(chart, "speed"), error_chart(chart)
