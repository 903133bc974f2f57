"""Charts of FAST results: the limit chart (matplotlib, imported lazily)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DecartError

# -- the chart that explains the limit (issue 13: the explorer's FAST tab and ``decart fast --plot``) -------------


@dataclass(frozen=True)
class JointTrace:
    """One actuated joint over a trial, against its limits.

    Attributes:
        joint: the joint. torque_nm, speed_radps: (n,) signed values at the trial's ``t_s``.
        torque_limit_nm, speed_limit_radps: the limits the simulation used (inf: none).
        torque_saturated, speed_saturated: (first_s, last_s) spans where the limit was reached.
    """

    joint: str
    torque_nm: tuple[float, ...]
    speed_radps: tuple[float, ...]
    torque_limit_nm: float
    speed_limit_radps: float
    torque_saturated: tuple[tuple[float, float], ...]
    speed_saturated: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class TrialTrace:
    """A trial drawn in the chart: times, the foot velocity error and every actuated joint."""

    duration_s: float
    passed: bool
    t_s: tuple[float, ...]
    velocity_error_mps: tuple[float, ...]
    joints: tuple[JointTrace, ...]


@dataclass(frozen=True)
class LimitChart:
    """The fastest passing trial and the first failing one (the failing trial just faster than FAST).

    Attributes:
        leg: the leg's label. fast_s: FAST [s] (None without a passing trial).
        velocity_bound_mps: the foot velocity error bound of the acceptance test.
        passing, failing: the two trials (either may be None).
    """

    leg: str
    fast_s: float | None
    velocity_bound_mps: float
    passing: TrialTrace | None
    failing: TrialTrace | None


def _trace(result: Any, trial: Any) -> TrialTrace:
    model, params = result.model, result.parameters
    names = list(model.joints)
    actuated = [j for j in (model.actuated_joints or model.joints) if j in names]
    traces = []
    tau = np.asarray(trial.tau_nm, float).reshape(len(trial.t_s), -1) if trial.tau_nm else None
    qd = np.asarray(trial.qd_radps, float).reshape(len(trial.t_s), -1) if trial.qd_radps else None
    for j in actuated:
        i = names.index(j)
        eff = float(model.effort_limits_nm[i]) * float(params.torque_limit_scale)
        vel = float(model.velocity_limits_radps[i]) * float(params.velocity_limit_scale)
        sat = {(s.kind, s.joint): (s.first_s, s.last_s) for s in trial.saturations}
        traces.append(JointTrace(
            joint=j,
            torque_nm=tuple(tau[:, i].tolist()) if tau is not None else (),
            speed_radps=tuple(qd[:, i].tolist()) if qd is not None else (),
            torque_limit_nm=eff if eff > 0 else math.inf,
            speed_limit_radps=vel if vel > 0 else math.inf,
            torque_saturated=(sat[("torque", j)],) if ("torque", j) in sat else (),
            speed_saturated=(sat[("velocity", j)],) if ("velocity", j) in sat else (),
        ))
    return TrialTrace(trial.duration_s, trial.passed, tuple(trial.t_s), tuple(trial.v_err_mps), tuple(traces))


def moving_joints(chart: LimitChart, floor: float = 0.01) -> tuple[str, ...]:
    """Joints whose torque or speed reaches ``floor`` of its limit in either trial (the others stay still)."""
    out: list[str] = []
    for trial in (chart.passing, chart.failing):
        for jt in () if trial is None else trial.joints:
            for vals, lim in ((jt.torque_nm, jt.torque_limit_nm), (jt.speed_radps, jt.speed_limit_radps)):
                if vals and math.isfinite(lim) and max(abs(v) for v in vals) >= floor * lim and jt.joint not in out:
                    out.append(jt.joint)
    return tuple(out)


def limit_chart(result: Any) -> LimitChart:
    """The data of the chart that explains a FAST result's limit, from its trial records."""
    trials = sorted(result.trials, key=lambda t: t.duration_s)
    passing = next((t for t in trials if t.passed), None)
    below = [t for t in trials if not t.passed and (passing is None or t.duration_s < passing.duration_s)]
    failing = below[-1] if below else next((t for t in reversed(trials) if not t.passed), None)
    return LimitChart(
        leg=result.leg, fast_s=result.fast_s, velocity_bound_mps=float(result.parameters.velocity_tolerance_mps),
        passing=None if passing is None else _trace(result, passing),
        failing=None if failing is None else _trace(result, failing),
    )


def plot_limits(results: Sequence[Any], path: str | Path) -> Path:
    """Save the limit chart of one or more FAST results (one column each) to a PNG; returns the path.

    Rows: |τ|/τ_max and |q̇|/q̇_max of every actuated joint (1 = the limit; thick: saturated spans),
    and the foot velocity error against its bound. Solid: the fastest passing trial; dashed: the
    first failing one.
    """
    plt = _pyplot()
    path = _png(path)
    charts = [limit_chart(r) for r in results]
    fig, axes = plt.subplots(3, len(charts), figsize=(6.5 * len(charts), 8.5), dpi=110, squeeze=False)
    for col, ch in enumerate(charts):
        ax_tau, ax_v, ax_err = axes[:, col]
        shown = moving_joints(ch)
        for trial, style in ((ch.passing, "-"), (ch.failing, "--")):
            if trial is None:
                continue
            tag = f"T={trial.duration_s:.3f} s {'pass' if trial.passed else 'fail'}"
            for k, jt in enumerate(trial.joints):
                if jt.joint not in shown:
                    continue
                c = plt.get_cmap("tab10")(k % 10)
                for ax, vals, lim, spans in ((ax_tau, jt.torque_nm, jt.torque_limit_nm, jt.torque_saturated),
                                             (ax_v, jt.speed_radps, jt.speed_limit_radps, jt.speed_saturated)):
                    if not vals or not math.isfinite(lim):
                        continue
                    r = np.abs(np.asarray(vals)) / lim
                    ax.plot(trial.t_s, r, style, color=c, lw=1.2, label=f"{jt.joint} ({tag})")
                    for a, b in spans:
                        m = (np.asarray(trial.t_s) >= a) & (np.asarray(trial.t_s) <= b)
                        ax.plot(np.asarray(trial.t_s)[m], r[m], style, color=c, lw=4, alpha=0.6)
            ax_err.plot(trial.t_s, trial.velocity_error_mps, style, color="k", lw=1.4, label=tag)
        for ax, ylabel in ((ax_tau, "|τ| / τ_max"), (ax_v, "|q̇| / q̇_max")):
            ax.axhline(1.0, color="grey", lw=1)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=6, ncol=2)
        ax_err.axhline(ch.velocity_bound_mps, color="r", lw=1, label=f"bound {ch.velocity_bound_mps:g} m/s")
        ax_err.set_ylabel("|v_foot − v_ref| [m/s]")
        ax_err.set_xlabel("t [s]")
        ax_err.grid(alpha=0.3)
        ax_err.legend(fontsize=7)
        fast = "none" if ch.fast_s is None else f"{ch.fast_s:.3f} s"
        res = results[col]
        extra = ""
        if res is not None and getattr(res, "fast_bound_s", None) is not None:
            extra = f", bound {res.fast_bound_s:.4f} s"
        pairs = getattr(res, "non_monotone", ()) if res is not None else ()
        if pairs:
            extra += "; non-monotone: " + ", ".join(f"{a:.3f} ✓ / {b:.3f} ✗" for a, b in pairs)
        ax_tau.set_title(f"{ch.leg}: FAST = {fast}{extra} (solid: fastest pass, dashed: first fail; thick: saturated)",
                         fontsize=8)
    fig.tight_layout()
    return _save(fig, plt, path)


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise DecartError(f"--plot needs matplotlib ({exc}); install it with `pip install matplotlib`") from None
    return plt


def _png(path: str | Path) -> Path:
    p = Path(path)
    if p.suffix.lower() != ".png":
        raise DecartError(f"plot file {str(p)!r} must end in .png")
    return p


def _save(fig: Any, plt: Any, path: Path) -> Path:
    try:
        fig.savefig(path)
    except OSError as exc:
        raise DecartError(f"cannot write {str(path)!r}: {exc}") from None
    finally:
        plt.close(fig)
    return path
