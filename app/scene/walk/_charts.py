"""The Walk tab's charts (viser uPlot): speed commanded vs actual, each motor's torque / limit, loop residual.

Each chart shows the last :data:`WINDOW_S` of walking and a time cursor: a vertical line at the time
drawn in the scene (two samples at that time, the data series repeating their value there, so the
x column stays sorted; the cursor series lies on the chart's floor elsewhere). No NaN is sent: one
NaN makes uPlot's auto range, and so the whole chart, blank (missing values are drawn as 0).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Any, Final

import numpy as np

WINDOW_S: Final = 12.0  #: charts show this much walking [s]
CURSOR_COLOR: Final = "#e8590c"
MOTOR_COLORS: Final = ("#1c7ed6", "#37b24d", "#f59f00", "#ae3ec9", "#e03131", "#0ca678")


class WalkHistory:
    """What the charts show, per frame: time, speeds, motor torque ratios, loop residual (bounded)."""

    def __init__(self, max_frames: int = 2400):
        """Keep at most ``max_frames`` frames (80 s at 30 frames/s)."""
        self.t: deque[float] = deque(maxlen=max_frames)
        self.speed_cmd: deque[float] = deque(maxlen=max_frames)
        self.speed: deque[float] = deque(maxlen=max_frames)
        self.ratio: deque[np.ndarray] = deque(maxlen=max_frames)
        self.residual_mm: deque[float] = deque(maxlen=max_frames)

    def add(self, t: float, speed_cmd: float, speed: float, ratio: np.ndarray | None, residual_m: float | None,
            n_motors: int) -> None:
        """One frame (missing values as NaN: the chart leaves a gap)."""
        self.t.append(t)
        self.speed_cmd.append(speed_cmd)
        self.speed.append(speed)
        self.ratio.append(np.full(n_motors, np.nan) if ratio is None else np.asarray(ratio, float))
        self.residual_mm.append(np.nan if residual_m is None else 1e3 * residual_m)

    def clear(self) -> None:
        """Forget every frame."""
        for d in (self.t, self.speed_cmd, self.speed, self.ratio, self.residual_mm):
            d.clear()

    def __len__(self) -> int:
        """Frames kept."""
        return len(self.t)


def _with_cursor(t: np.ndarray, cols: Sequence[np.ndarray], cursor_t: float,
                 lo: float, hi: float) -> tuple[np.ndarray, ...]:
    """x, the columns, and a cursor column: a vertical line from ``lo`` to ``hi`` at ``cursor_t``."""
    i = int(np.searchsorted(t, cursor_t))
    x = np.concatenate([t[:i], [cursor_t, cursor_t], t[i:]])
    out = [x]
    for c in cols:
        c = np.nan_to_num(np.asarray(c, float), nan=0.0)  # a NaN anywhere blanks uPlot's auto-ranged chart
        v = float(np.interp(cursor_t, t, c)) if len(t) else 0.0
        out.append(np.concatenate([c[:i], [v, v], c[i:]]))
    cur = np.full(len(x), float(lo))  # the cursor: a spike from the chart's floor up at the time drawn
    cur[i + 1] = hi
    out.append(cur)
    return tuple(out)


def chart_data(h: WalkHistory, cursor_t: float, motor_names: Sequence[str]) -> dict[str, tuple[np.ndarray, ...]]:
    """The three charts' data columns (x first) over the window ending at the cursor."""
    t = np.asarray(h.t, float)
    keep = t >= cursor_t - WINDOW_S
    t = t[keep]
    cmd, spd = np.asarray(h.speed_cmd, float)[keep], np.asarray(h.speed, float)[keep]
    n = len(motor_names)
    ratio = np.asarray(h.ratio, float).reshape(-1, n)[keep] if len(h) else np.zeros((0, n))
    res = np.asarray(h.residual_mm, float)[keep]
    top = max(1.0, float(np.nanmax(np.concatenate([cmd, spd, [0.0]])) * 1.1)) if len(t) else 1.0
    rtop = float(np.nanmax(res)) * 1.1 if len(res) and np.isfinite(res).any() else 0.1
    return {
        "speed": _with_cursor(t, [cmd, spd], cursor_t, 0.0, top),
        "torque": _with_cursor(t, [ratio[:, j] for j in range(n)] + [np.ones_like(t)], cursor_t, 0.0, 1.1),
        "residual": _with_cursor(t, [res], cursor_t, 0.0, max(rtop, 1e-3)),
    }


def _cursor_series() -> dict[str, Any]:
    return {"label": "now", "stroke": CURSOR_COLOR, "width": 1.5, "points": {"show": False}}


class WalkCharts:
    """The three uPlot charts, added to the current GUI container."""

    def __init__(self, gui: Any, motor_names: Sequence[str]):
        """Add the charts (empty until the first frames)."""
        self.motor_names = tuple(motor_names)
        empty = chart_data(WalkHistory(), 0.0, self.motor_names)
        x_scale = {"x": {"time": False, "auto": True}, "y": {"auto": True}}
        self.speed = gui.add_uplot(empty["speed"], (
            {"label": "t [s]"},
            {"label": "commanded [m/s]", "stroke": "#868e96", "width": 2, "dash": [6, 4]},
            {"label": "actual [m/s]", "stroke": "#1c7ed6", "width": 2},
            _cursor_series()), title="Speed: commanded vs actual [m/s]", scales=x_scale, aspect=2.2)
        motor_series: list[dict[str, Any]] = []
        for j, name in enumerate(self.motor_names):
            motor_series.append({"label": name, "stroke": MOTOR_COLORS[j % len(MOTOR_COLORS)], "width": 1.2,
                                 "dash": [] if name.startswith("left") else [4, 3]})
        self.torque = gui.add_uplot(empty["torque"], (
            {"label": "t [s]"}, *motor_series, {"label": "limit", "stroke": "#e03131", "width": 1, "dash": [2, 2]},
            _cursor_series()), title="Motor torque / limit (left solid, right dashed)", scales=x_scale, aspect=1.6)
        self.residual = gui.add_uplot(empty["residual"], (
            {"label": "t [s]"}, {"label": "loop residual [mm]", "stroke": "#ae3ec9", "width": 1.5},
            _cursor_series()), title="Closed-loop residual [mm]", scales=x_scale, aspect=2.2)

    def update(self, h: WalkHistory, cursor_t: float) -> None:
        """Redraw from the history, the cursor at ``cursor_t`` [s]."""
        d = chart_data(h, cursor_t, self.motor_names)
        self.speed.data = d["speed"]
        self.torque.data = d["torque"]
        self.residual.data = d["residual"]
