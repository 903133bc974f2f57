"""PNG pictures of study results: the DecARt-S/DecARt map, FAST against one key, and a Pareto front.

matplotlib is an optional dependency (``pip install decart-explorer[plot]``); without it the
functions raise :class:`~decart_kin.errors.InvalidInput` saying how to install it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import InvalidInput

#: The contours drawn on every ratio map: the 1.25 of the issue and the published DecARt-S/DecARt 1.47.
RATIO_LEVELS = (1.25, 1.47)


def require_matplotlib() -> Any:
    """The ``matplotlib.pyplot`` module (Agg backend), or InvalidInput naming the extra to install."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InvalidInput("--plot needs matplotlib: pip install 'decart-explorer[plot]' (or matplotlib)") from None
    return plt


def _rows(path: str | Path) -> list[dict[str, Any]]:
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


def _numeric(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> list[str]:
    return [c for c in columns if rows and all(isinstance(r.get(c), (int, float)) for r in rows)
            and len({r.get(c) for r in rows}) > 1]


def _label(key: str) -> str:
    from ..design import FIELD_MAP

    spec = FIELD_MAP.get(key)
    return f"{key} [{spec.unit}]" if spec else key


#: Short names of the limits of :data:`decart_kin.fast.LimitKind`, for a map cell.
_KIND_TAGS = {"torque": "τ", "velocity": "q̇", "motor_torque": "motor τ", "motor_velocity": "motor q̇"}


def limit_tag(kind: Any, joint: Any) -> str:
    """What stopped a leg's FAST, short enough for a map cell: ``τ leg_pitch``, ``q̇ knee``, ``none``, ``?``.

    ``kind`` and ``joint`` are a row's ``limiting_<leg>_kind`` and ``limiting_<leg>_joint`` (None when the
    row has no such column, e.g. an older results file).
    """
    if kind is None:
        return "?"
    if kind == "none":
        return "none"
    return f"{_KIND_TAGS.get(str(kind), str(kind))} {joint or ''}".strip()


def ratio_map_axes(plt: Any, rows: Sequence[Mapping[str, Any]], xkey: str, ykey: str, title: str | None,
                   limits: bool = False):
    """(figure, axes, {row index: (x, y) data coordinates}, (cell width, cell height)) of a ratio map.

    With ``limits`` each cell also says what stopped each leg (``D:`` DecARt, ``S:`` DecARt-S,
    :func:`limit_tag`), so a cell where DecARt-S is the faster says why.
    """
    import numpy as np

    xv = sorted({r[xkey] for r in rows})
    yv = sorted({r[ykey] for r in rows})
    # Catalogue actuators (names) are categories: cells at 0, 1, 2, ... with the names as tick labels.
    categorical = any(isinstance(v, str) for v in xv + yv)
    xs = list(range(len(xv))) if categorical else xv
    ys = list(range(len(yv))) if categorical else yv
    z = np.full((len(ys), len(xs)), np.nan)
    cells: dict[tuple[int, int], Mapping[str, Any]] = {}
    for r in rows:
        if r.get("valid") and r.get("ratio") is not None:
            z[yv.index(r[ykey]), xv.index(r[xkey])] = r["ratio"]
            cells[(yv.index(r[ykey]), xv.index(r[xkey]))] = r
    fig, ax = plt.subplots(figsize=(7.2, 5.6) if categorical else (6.4, 4.8), dpi=120)
    ax.set_facecolor("#bbbbbb")  # invalid / no FAST
    vmax = max(1.6, float(np.nanmax(z)) if np.isfinite(z).any() else 1.6)
    vmin = min(1.0, float(np.nanmin(z)) if np.isfinite(z).any() else 1.0)  # below 1: DecARt-S is the faster
    mesh = ax.pcolormesh(xs, ys, z, shading="nearest", cmap="viridis", vmin=vmin, vmax=vmax)
    fig.colorbar(mesh, ax=ax, label="FAST DecARt-S / FAST DecARt")
    if categorical:
        ax.set_xticks(xs, [str(v) for v in xv], rotation=45, ha="right", fontsize=7)
        ax.set_yticks(ys, [str(v) for v in yv], fontsize=7)
    elif len(xs) >= 2 and len(ys) >= 2 and np.isfinite(z).sum() >= 4:
        zz = np.where(np.isfinite(z), z, 1.0)
        cs = ax.contour(xs, ys, zz, levels=list(RATIO_LEVELS), colors=["white", "red"], linewidths=1.8)
        ax.clabel(cs, fmt={RATIO_LEVELS[0]: "1.25", RATIO_LEVELS[1]: "1.47 (paper)"}, fontsize=8)
    if len(xs) * len(ys) <= 100:
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                if math.isfinite(z[i, j]):
                    text = f"{z[i, j]:.2f}"
                    if limits:
                        r = cells[(i, j)]
                        text += (f"\nD: {limit_tag(r.get('limiting_decart_kind'), r.get('limiting_decart_joint'))}"
                                 f"\nS: {limit_tag(r.get('limiting_serial_kind'), r.get('limiting_serial_joint'))}")
                    ax.text(x, y, text, ha="center", va="center", fontsize=6 if limits else 7,
                            color="white" if z[i, j] < 1.3 else "black")
    ax.set_xlabel(_label(xkey))
    ax.set_ylabel(_label(ykey))
    ax.set_title(title or "Where decoupling pays: DecARt-S / DecARt FAST ratio")
    at = {int(r["index"]): (xs[xv.index(r[xkey])], ys[yv.index(r[ykey])]) for r in rows if "index" in r}
    cell = (_step(xs), _step(ys))
    return fig, ax, at, cell


def _step(values: Sequence[float]) -> float:
    """The smallest spacing of sorted distinct values (1 for a single value): a grid cell's size."""
    gaps = [b - a for a, b in zip(values, values[1:], strict=False) if b > a]
    return float(min(gaps)) if gaps else 1.0


def plot_ratio_map(rows: Sequence[Mapping[str, Any]], xkey: str, ykey: str, path: str | Path,
                   title: str | None = None) -> Path:
    """Heatmap of DecARt-S/DecARt over two grid keys, contours at :data:`RATIO_LEVELS`; invalid cells grey."""
    plt = require_matplotlib()
    fig, _, _, _ = ratio_map_axes(plt, rows, xkey, ykey, title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def fast_lines_axes(plt: Any, rows: Sequence[Mapping[str, Any]], xkey: str, group: str | None, max_lines: int):
    """(figure, axes, {row index: [(x, FAST DecARt), (x, FAST DecARt-S)]}) of the FAST lines."""
    groups = sorted({r[group] for r in rows}) if group else [None]
    if len(groups) > max_lines:
        step = math.ceil(len(groups) / max_lines)
        groups = groups[::step]
    fig, ax = plt.subplots(figsize=(7.6, 4.4), dpi=120)
    at: dict[int, list[tuple[float, float]]] = {}
    for k, g in enumerate(groups):
        sel = sorted((r for r in rows if (group is None or r[group] == g) and r.get("valid")),
                     key=lambda r: r[xkey])
        colour = f"C{k % 10}"
        ax.plot([r[xkey] for r in sel], [r["fast_decart_s"] for r in sel], "-o", color=colour, ms=3,
                label="DecARt" if g is None else f"{g:.3g}")
        ax.plot([r[xkey] for r in sel], [r["fast_serial_s"] for r in sel], "--s", color=colour, ms=3,
                label="DecARt-S" if g is None else None)
        for r in sel:
            if "index" in r:
                at[int(r["index"])] = [(r[xkey], r["fast_decart_s"]), (r[xkey], r["fast_serial_s"])]
    if group:
        ax.plot([], [], "-", color="k", label="DecARt (solid)")
        ax.plot([], [], "--", color="k", label="DecARt-S (dashed)")
        ax.legend(fontsize=7, title=_label(group), title_fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    else:
        ax.legend(fontsize=8)
    ax.set_xlabel(_label(xkey))
    ax.set_ylabel("FAST [s]")
    ax.set_title("FAST of both legs (same motors, same masses)")
    ax.grid(alpha=0.3)
    return fig, ax, at


def plot_fast_lines(rows: Sequence[Mapping[str, Any]], xkey: str, path: str | Path, group: str | None = None,
                    max_lines: int = 6) -> Path:
    """FAST of DecARt (solid) and DecARt-S (dashed) against ``xkey``, one colour per value of ``group``."""
    plt = require_matplotlib()
    fig, _, _ = fast_lines_axes(plt, rows, xkey, group, max_lines)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the non-dominated points when both coordinates are minimised (ascending first coordinate)."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def plot_pareto(rows: Sequence[Mapping[str, Any]], path: str | Path, x: str = "leg_mass_kg",
                y: str = "fast_decart_s") -> Path:
    """Every trial's FAST against leg mass, the Pareto front (both minimised) joined by a line."""
    plt = require_matplotlib()
    ok = [r for r in rows if r.get("valid") and r.get(x) is not None and r.get(y) is not None]
    pts = [(r[x], r[y]) for r in ok]
    front = pareto_front(pts)
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, color="0.6", label="trials")
    ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "-o", color="C3", ms=5, label="Pareto front")
    ax.set_xlabel("leg mass [kg]" if x == "leg_mass_kg" else x)
    ax.set_ylabel("FAST DecARt [s]" if y == "fast_decart_s" else y)
    ax.set_title(f"Optimisation: FAST vs leg mass ({len(pts)} valid trials)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def plot_study(results: str | Path, columns: Sequence[str]) -> list[Path]:
    """The pictures a study's varied keys allow, written next to its results file; returns their paths.

    Two numeric keys give the ratio map and FAST lines (one line per value of the slower key); one key
    gives FAST lines.
    """
    rows = _rows(results)
    out_dir = Path(results).parent
    keys = _numeric(rows, columns)
    written = []
    if len(keys) >= 2:
        xkey, ykey = keys[-1], keys[-2]
        others = [k for k in keys if k not in (xkey, ykey)]
        sel = [r for r in rows if all(r[k] == rows[0][k] for k in others)]
        written.append(plot_ratio_map(sel, xkey, ykey, out_dir / "ratio_map.png"))
        written.append(plot_fast_lines(sel, xkey, out_dir / "fast_lines.png", group=ykey))
    elif len(keys) == 1:
        written.append(plot_fast_lines(rows, keys[0], out_dir / "fast_lines.png"))
    return written
