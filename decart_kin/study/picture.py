"""A study picture as pixels that knows where each point is drawn, so a click on it can pick a point.

:func:`render_picture` draws the ratio map (two keys) or the FAST lines (one key) with
:mod:`decart_kin.study.plot`, optionally marks one point, and returns a :class:`Picture`: the RGBA
pixels and every point's marker centre in pixel coordinates. :meth:`Picture.nearest` turns a
click's pixel into the point under it (the explorer's Study tab uses it on its map in the scene).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ..errors import InvalidInput
from .plot import fast_lines_axes, ratio_map_axes, require_matplotlib

#: Colour of the mark around the selected point.
SELECTED_COLOUR = "#ff2a2a"
PictureKind = Literal["map", "lines"]


@dataclass(frozen=True)
class Picture:
    """The pixels of a study picture and where its points are.

    Attributes:
        image: (H, W, 4) uint8 RGBA, row 0 at the top.
        targets: (point index, column [px], row [px]) of every marker centre (the FAST lines give two per
            point: DecARt and DecARt-S).
        radius_px: a click this close to a marker centre picks it (half a grid cell, at least 10 px).
        kind: ``"map"`` (two keys) or ``"lines"`` (one key).
        selected: the marked point's index, or None.
    """

    image: np.ndarray
    targets: tuple[tuple[int, float, float], ...]
    radius_px: float
    kind: PictureKind
    selected: int | None = None

    @property
    def size_px(self) -> tuple[int, int]:
        """(width, height) [px]."""
        return int(self.image.shape[1]), int(self.image.shape[0])

    def nearest(self, col_px: float, row_px: float) -> int | None:
        """Index of the point whose marker is nearest to the pixel (within ``radius_px``), else None."""
        best, best_d = None, math.inf
        for index, c, r in self.targets:
            d = math.hypot(c - col_px, r - row_px)
            if d < best_d:
                best, best_d = index, d
        return best if best_d <= self.radius_px else None

    def centre_of(self, index: int) -> tuple[float, float] | None:
        """(column, row) [px] of the first marker of point ``index`` (None when it is not drawn)."""
        return next(((c, r) for i, c, r in self.targets if i == index), None)


def _pixels(fig: Any, ax: Any, points: Mapping[int, Sequence[tuple[Any, float]]]
            ) -> tuple[np.ndarray, tuple[tuple[int, float, float], ...]]:
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba()).copy()
    height = image.shape[0]
    targets = []
    for index, xys in points.items():
        for x, y in xys:
            c, r = ax.transData.transform((x, y))
            targets.append((index, float(c), float(height - r)))  # matplotlib counts rows from the bottom
    return image, tuple(targets)


def render_picture(rows: Sequence[Mapping[str, Any]], keys: Sequence[str], selected: int | None = None,
                   title: str | None = None) -> Picture:
    """The ratio map (two varied keys, the last along x) or the FAST lines (one key) of ``rows``, as pixels.

    Args:
        rows: study rows (``index``, the keys, ``valid``, ``ratio``, ``fast_decart_s``, ``fast_serial_s``).
        keys: the study's varied keys (outermost first, as :attr:`Space.columns`); a key with a single value
            in ``rows`` is not an axis.
        selected: index of a point to mark (a red frame around its cell, a red line through its FAST).
        title: the map's title (default: the ratio map's).

    Raises:
        InvalidInput: no rows, more than two varied keys, or matplotlib missing.
    """
    from matplotlib.patches import Rectangle

    if not rows:
        raise InvalidInput("no points to draw")
    plt = require_matplotlib()
    varied = [k for k in keys if len({r.get(k) for r in rows}) > 1]
    if len(varied) > 2:
        raise InvalidInput(f"{len(varied)} varied keys ({', '.join(varied)}); a picture shows one or two")
    if len(varied) == 2:
        ykey, xkey = varied
        fig, ax, at, (w, h) = ratio_map_axes(plt, rows, xkey, ykey, title, limits=True)
        points: dict[int, list[tuple[Any, float]]] = {i: [xy] for i, xy in at.items()}
        if selected in at:
            x, y = at[selected]
            ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, fill=False, edgecolor=SELECTED_COLOUR,
                                   linewidth=3.0, zorder=5))
        kind: PictureKind = "map"
    else:
        xkey = (varied or list(keys))[-1]
        fig, ax, lines_at = fast_lines_axes(plt, rows, xkey, None, 6)
        points = dict(lines_at.items())
        if selected in lines_at:
            (x, fd), (_, fs) = lines_at[selected]
            ax.axvline(x, color=SELECTED_COLOUR, linewidth=1.5, zorder=5)
            ax.plot([x, x], [fd, fs], "o", ms=9, mfc="none", mec=SELECTED_COLOUR, mew=2.0, zorder=6)
        kind, w, h = "lines", 0.0, 0.0
    fig.tight_layout()
    try:
        image, targets = _pixels(fig, ax, points)
        if kind == "map":  # half a cell, in pixels, along the tighter axis
            (c0, r0), (c1, r1) = ax.transData.transform([(0.0, 0.0), (w, h)])
            radius = max(10.0, 0.5 * min(abs(c1 - c0), abs(r1 - r0)))
        else:
            xs = sorted({c for _, c, _ in targets})
            radius = max(10.0, 0.5 * min((b - a for a, b in zip(xs, xs[1:], strict=False)), default=40.0))
    finally:
        plt.close(fig)
    return Picture(image=image, targets=targets, radius_px=float(radius), kind=kind,
                   selected=selected if selected in points else None)
