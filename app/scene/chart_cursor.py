"""A time cursor for a uPlot chart driven from the server: a thin spike at the sample shown.

uPlot's own cursor follows the mouse only, and viser's ``add_uplot`` takes no plugins, so the cursor
is a series of its own on the chart's time grid: the plot's bottom at every sample but the one shown,
where it rises to the plot's top; drawn, it is a narrow upright spike at that time (its foot lies on
the plot's lower edge). No NaN and no repeated time: viser's chart drew nothing with either.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .theme import CURSOR_STROKE

#: The cursor series' uPlot spec (appended after the chart's own series).
CURSOR_SERIES: dict[str, Any] = {"label": "now (playhead)", "stroke": CURSOR_STROKE, "width": 2,
                                 "points": {"show": False}}


def with_cursor(data: Sequence[np.ndarray], k: int, lo: float, hi: float) -> tuple[np.ndarray, ...]:
    """``data`` (x first, one column per series) and a cursor column: ``lo`` everywhere, ``hi`` at sample ``k``."""
    n = len(data[0])
    cursor = np.full(n, float(lo))
    cursor[int(min(max(k, 0), n - 1))] = hi
    return (*(np.asarray(c, float) for c in data), cursor)
