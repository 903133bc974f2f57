"""Foot velocity profiles of a FAST result against their references (matplotlib, imported lazily)."""

from __future__ import annotations

from pathlib import Path

from ..errors import DecartError


def plot_profiles(result, path: str | Path) -> Path:
    """Save |v_foot| and |v_ref| [m/s] over t [s] of every trial of ``result`` to a PNG; returns the path."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise DecartError(f"--plot needs matplotlib ({exc}); install it with `pip install matplotlib`") from None
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise DecartError(f"plot file {str(path)!r} must end in .png")
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    trials = sorted(result.trials, key=lambda t: t.duration_s)
    cmap = plt.get_cmap("viridis")
    for i, t in enumerate(trials):
        c = cmap(i / max(len(trials) - 1, 1))
        label = f"T={t.duration_s:.3f} s {'pass' if t.passed else 'fail'}"
        ax.plot(t.t_s, t.v_ref_mps, "--", color=c, lw=0.9)
        ax.plot(t.t_s, t.v_mps, "-", color=c, lw=1.6 if t.passed else 0.9, label=label)
    fast = "none" if result.fast_s is None else f"{result.fast_s:.3f} s"
    ax.set_title(f"{result.leg}: foot speed (solid) vs reference (dashed); FAST = {fast}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|v_foot| [m/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    try:
        fig.savefig(path)
    except OSError as exc:
        raise DecartError(f"cannot write {str(path)!r}: {exc}") from None
    finally:
        plt.close(fig)
    return path
