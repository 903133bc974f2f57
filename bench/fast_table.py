"""FAST comparison table: Cassie, GR1T2, G1, T1 (from ../shared/peers), DecARt and DecARt-S.

Every leg under the default start-pose rule and the other one, Cassie also with compliant springs (a column),
the controller-free bound and FAST/bound. Wall and CPU times are printed and in the JSON line only, so the
markdown regenerates byte-identically. Writes docs/fast_table.md (markdown) and docs/fast_table.png (bar
chart of FAST and walking velocity under both rules),
and, with ``--scan``, checks on every leg that pass/fail is monotone in T with a trial at every
millisecond of ``--scan-range`` (the finding goes into the markdown). Also measures what makes DecARt-S
slower than DecARt (motor limits changed with ``Design.with_values``, the design file untouched).
Last line: one JSON object of the figures.

Usage: python bench/fast_table.py [--scan] [--scan-range 0.05 0.8] [--out docs]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from decart_kin.design import default_design
from decart_kin.errors import InvalidInput
from decart_kin.fast import (
    FastParams,
    fast_for_design,
    fast_for_leg,
    first_non_monotone,
    leg_for_design,
    leg_from_urdf,
    scan,
)
from decart_kin.fast.peers import PEERS, peer_path, peers_dir

REPO = Path(__file__).resolve().parents[1]


CASSIE_LEG = ("left-hip-roll", "left-hip-yaw", "left-hip-pitch", "left-knee", "left-shin", "left-tarsus", "left-foot")


def all_legs(springs: str = "rigid"):
    """{name: (LegSpec, source)} of the six legs in the comparison's order (absent peers skipped)."""
    d = default_design()
    legs = {}
    cassie = peers_dir() / "cassie" / "cassie_fixed.xml"
    if cassie.is_file():
        leg = leg_from_urdf(cassie, "left-foot", "left-hip-pitch", CASSIE_LEG, "left-knee", springs=springs)
        legs["Cassie"] = (leg, "shared/peers/cassie/cassie_fixed.xml")
    else:
        print("Cassie: absent from ../shared/peers, skipped")
    for name in ("GR1T2", "G1", "T1"):
        s = PEERS[name]
        p = peer_path(name)
        if p is None:
            print(f"{name}: absent from ../shared/peers, skipped")
            continue
        legs[name] = (leg_from_urdf(p, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint),
                      f"shared/peers/{s.file}")
    legs["DecARt"] = (leg_for_design(d), "default design (decart_kin/data/decart.toml)")
    legs["DecARt-S"] = (leg_for_design(d, serial=True), "serial twin of the default design")
    return legs


def estimate(leg, params: FastParams) -> dict:
    """FAST of one leg under ``params`` with its wall time, or the error that refuses the rule."""
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        res = fast_for_leg(leg, params)
    except InvalidInput as exc:
        return {"fast_s": None, "error": str(exc), "estimate_s": round(time.perf_counter() - t0, 3),
                "cpu_s": round(time.process_time() - c0, 3)}
    lim = res.limiting
    b = res.bound
    return {
        "fast_s": res.fast_s, "status": res.status, "swing_length_m": round(res.swing_length_m, 4),
        "fast_bound_s": None if res.fast_bound_s is None else round(res.fast_bound_s, 4),
        "fast_over_bound": None if res.fast_over_bound is None else round(res.fast_over_bound, 3),
        "bound_limit": f"{b.kind} {', '.join(b.active) if b.active else (b.joint or '')}".strip(),
        "bound_at_tau": b.at_tau, "floor_s": res.floor_s,
        "stretched_length_m": round(res.stretched_length_m, 4), "apex_m": round(res.apex_m, 4),
        "walking_velocity_mps": None if res.walking_velocity_mps is None else round(res.walking_velocity_mps, 3),
        "limiting": f"{lim.kind} {lim.joint or ''}".strip(), "trials": len(res.trials),
        "max_loop_residual_m": res.max_loop_residual_m, "estimate_s": round(time.perf_counter() - t0, 3),
        "cpu_s": round(time.process_time() - c0, 3),
        "reason": None if res.fast_s is not None else res.message,
        "fastest_fail_at_s": next((t.failed_at_s for t in sorted(res.trials, key=lambda t: -t.duration_s)
                                   if not t.passed and (res.fast_s is None or t.duration_s < res.fast_s)), None),
    }


def sensitivity(params: FastParams) -> list[dict]:
    """See the module docstring."""
    d = default_design()
    rows = []
    for label, changes in [
        ("default design", {}),
        ("leg-pitch motor 139 N·m", {"leg_pitch_motor.effort": 139.0}),
        ("leg-pitch motor 200 N·m", {"leg_pitch_motor.effort": 200.0}),
        ("leg-pitch motor 300 N·m", {"leg_pitch_motor.effort": 300.0}),
        ("leg-length motor 15 rad/s", {"leg_length_motor.velocity": 15.0}),
        ("leg-length motor 10 rad/s", {"leg_length_motor.velocity": 10.0}),
    ]:
        des = d.with_values(changes) if changes else d
        a = fast_for_design(des, params=params)
        b = fast_for_design(des, serial=True, params=params)
        pa = next(t for t in a.trials if t.duration_s == a.fast_s)
        pb = next(t for t in b.trials if t.duration_s == b.fast_s)
        rows.append({
            "case": label, "changes": changes, "decart_fast_s": a.fast_s, "serial_fast_s": b.fast_s,
            "ratio": round(b.fast_s / a.fast_s, 3),
            "decart_limit": f"{a.limiting.kind} {a.limiting.joint}",
            "serial_limit": f"{b.limiting.kind} {b.limiting.joint}",
            "decart_peak_leg_length_radps": round(pa.peak_speed_radps["leg_length"], 1),
            "serial_peak_knee_radps": round(pb.peak_speed_radps["knee"], 1),
            "decart_peak_leg_pitch_nm": round(pa.peak_torque_nm["leg_pitch"], 1),
            "serial_peak_leg_pitch_nm": round(pb.peak_torque_nm["leg_pitch"], 1),
        })
    return rows


def main() -> None:
    """Run every leg under both start rules (and Cassie compliant), write the markdown and the chart."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scan", action="store_true", help="dense 1 ms monotonicity scan of every leg")
    ap.add_argument("--scan-range", nargs=2, type=float, default=(0.05, 0.8), metavar=("LO", "HI"))
    ap.add_argument("--no-sensitivity", action="store_true", help="skip the DecARt-S motor-limit study")
    ap.add_argument("--out", default=str(REPO / "docs"), help="output folder (default docs/)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    params = FastParams()
    other = "flat" if params.start_foot == "leg_tilt" else "leg_tilt"
    rows = []
    for name, (leg, source) in all_legs().items():
        row = {"leg": name, "source": source, **estimate(leg, params),
               "hip_pitch_limits": f"{leg.model.effortLimit[leg.hip_pitch_v]:g} N·m / "
                                   f"{leg.model.velocityLimit[leg.hip_pitch_v]:.4g} rad/s"}
        row["other_rule"] = estimate(leg, params.replace(start_foot=other))
        if leg.loops:
            compliant, _ = all_legs("compliant")["Cassie"]
            row["compliant"] = estimate(compliant, params.replace(springs="compliant"))
        if args.scan:
            lo, hi = args.scan_range
            Ts = np.round(np.arange(lo, hi + 1e-9, params.resolution_s), 6)
            t1 = time.perf_counter()
            trials = scan(leg, Ts, params)
            bad = first_non_monotone(trials)
            passing = [t.duration_s for t in trials if t.passed]
            row["scan"] = {"range_s": [lo, hi], "trials": len(trials), "monotone": bad is None,
                           "first_pass_s": passing[0] if passing else None,
                           "counterexample_s": bad, "scan_s": round(time.perf_counter() - t1, 1)}
        rows.append(row)
        o = row["other_rule"]
        print(f"{name:9s} FAST {row['fast_s']} s  bound {row['fast_bound_s']} s  FAST/bound {row['fast_over_bound']}  "
              f"L {row['swing_length_m']} m  v {row['walking_velocity_mps']} m/s  "
              f"{row['limiting']}  ({row['estimate_s']} s)  {other}: {o['fast_s'] if o['fast_s'] else o.get('error')}"
              + (f"  scan monotone={row['scan']['monotone']}" if args.scan else ""))
    sens = [] if args.no_sensitivity else sensitivity(params)
    write_markdown(out / "fast_table.md", rows, sens, args.scan, params.start_foot, other)
    write_png(out / "fast_table.png", rows, params.start_foot, other)
    print(f"wrote {out / 'fast_table.md'} and {out / 'fast_table.png'}")
    print(json.dumps({"bench": "fast_table", "default_rule": params.start_foot, "legs": rows,
                      "serial_sensitivity": sens}))


def _compliant_note(c: dict) -> str:
    """The compliant row's note: why it is slower, or why it was refused."""
    if c.get("fast_s") is None:
        return (c.get("reason") or c.get("error") or "")[:160].replace("|", "/")
    at = c.get("fastest_fail_at_s")
    when = f" (the fastest failing trial, just below FAST, at t = {at:.3f} s)" if at is not None else ""
    return ("springs free (file's stiffness and damping), static-equilibrium start, motor-side controller; "
            f"no limit saturates: faster swings fail at lift-off while the springs deflect{when}")


def _f(v, spec: str = ".3f") -> str:
    return "–" if v is None else format(v, spec)


def write_markdown(path: Path, rows, sens, scanned: bool, rule: str, other: str) -> None:
    """The comparison table (default rule, the other rule, Cassie compliant) and the DecARt-S study."""
    lines = ["# FAST comparison (generated by `python bench/fast_table.py" + (" --scan" if scanned else "") + "`)", "",
             f"Default `FastParams` (docs/fast.md), start-pose rule `start_foot={rule}` for every leg. Foot point: "
             "the ankle (DecARt, DecARt-S), the peer models' ankle-link frames, Cassie's `left-foot` body. "
             "Cassie: MJCF with its two loop constraints, limits from its `<actuator>` block, springs rigid; "
             "its `springs=compliant` column has the springs free (stiffness and damping of the file), the "
             "static equilibrium start and the motor-side controller (docs/fast.md, \"Compliant springs\").", "",
             "The bound `fast_bound_s` is controller-free: the shortest duration at which the reference swing "
             "(hip pitch and knee on the foot path, the other joints on the posture target, the redundant joints' "
             "accelerations free) needs torques and speeds within every limit, by inverse dynamics alone "
             "(docs/fast.md \"The controller-free bound\"). FAST/bound < 1: the controller passes by saturating "
             "that limit for a few ms within the 0.1 m/s tolerance.", "",
             f"| leg | FAST [s] | bound [s] | FAST/bound | bound set by | L [m] | L/FAST [m/s] | limited by | "
             f"FAST `{other}` [s] | limited by (`{other}`) | "
             f"change | FAST `springs=compliant` [s] | trials | stretched l [m] | "
             f"apex h [m] | hip-pitch limits | model |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        o = r["other_rule"]
        if o["fast_s"] is not None and r["fast_s"] is not None:
            change = f"{100 * (o['fast_s'] - r['fast_s']) / r['fast_s']:+.1f} %"
            o_fast, o_lim = f"{o['fast_s']:.3f}", o["limiting"]
        else:
            change = "–"
            o_fast = "refused" if o.get("error") else "none passes"
            o_lim = (o.get("error") or o.get("reason") or "")[:140].replace("|", "/")
        comp = r.get("compliant")
        c_fast = "no springs" if comp is None else (_f(comp.get("fast_s")) if comp.get("fast_s") else "none passes")
        lines.append(f"| {r['leg']} | {_f(r['fast_s'])} | {_f(r['fast_bound_s'], '.4f')} | "
                     f"{_f(r['fast_over_bound'], '.3f')} | {r['bound_limit']} | {r['swing_length_m']:.3f} | "
                     f"{_f(r['walking_velocity_mps'])} | "
                     f"{r['limiting']} | {o_fast} | {o_lim} | {change} | {c_fast} | {r['trials']} | "
                     f"{r['stretched_length_m']:.3f} | {r['apex_m']:.3f} | {r['hip_pitch_limits']} | {r['source']} |")
    names = {"Cassie": "Agility Cassie (loops, rigid springs)", "GR1T2": "Fourier GR1T2", "G1": "Unitree G1",
             "T1": "Booster T1"}
    lines += ["", "## The README's table", "",
              f"| leg | FAST [s] | bound [s] | FAST/bound | L [m] | L/FAST [m/s] | limited by | FAST `{other}` [s] |",
              "|---|---|---|---|---|---|---|---|"]
    order = ["DecARt", "DecARt-S", "Cassie", "GR1T2", "G1", "T1"]
    for r in sorted(rows, key=lambda r: order.index(r["leg"]) if r["leg"] in order else len(order)):
        o = r["other_rule"]
        o_fast = f"{o['fast_s']:.3f}" if o.get("fast_s") is not None else ("refused" if o.get("error") else "none")
        lines.append(f"| {names.get(r['leg'], r['leg'])} | {_f(r['fast_s'])} | {_f(r['fast_bound_s'], '.4f')} | "
                     f"{_f(r['fast_over_bound'], '.3f')} | {r['swing_length_m']:.3f} | "
                     f"{_f(r['walking_velocity_mps'], '.2f')} | {r['limiting']} | {o_fast} |")
        c = r.get("compliant")
        if c is not None:
            lines.append(f"| Agility Cassie, `springs=compliant` | {_f(c.get('fast_s'))} | "
                         f"{_f(c.get('fast_bound_s'), '.4f')} (twin) | {_f(c.get('fast_over_bound'), '.3f')} | "
                         f"{c.get('swing_length_m', 0):.3f} | {_f(c.get('walking_velocity_mps'), '.2f')} | "
                         f"{c.get('limiting', '–')} | – |")
    cassie = next((r for r in rows if "compliant" in r), None)
    if cassie is not None:
        c = cassie["compliant"]
        lines += ["", "## Cassie: rigid and compliant springs, loop residuals", "",
                  "| springs | FAST [s] | bound [s] | L/FAST [m/s] | limited by | max loop residual [m] | note |",
                  "|---|---|---|---|---|---|---|",
                  f"| rigid (default) | {_f(cassie['fast_s'])} | {_f(cassie['fast_bound_s'], '.4f')} | "
                  f"{_f(cassie['walking_velocity_mps'])} | "
                  f"{cassie['limiting']} | {_f(cassie['max_loop_residual_m'], '.1e')} | |",
                  f"| compliant | {_f(c.get('fast_s'))} | {_f(c.get('fast_bound_s'), '.4f')} (springs-locked twin) | "
                  f"{_f(c.get('walking_velocity_mps'))} | {c.get('limiting', '–')} | "
                  f"{_f(c.get('max_loop_residual_m'), '.1e')} | {_compliant_note(c)} |"]
    if scanned:
        lines += ["", "## Monotonicity of pass/fail in T (a trial at every 1 ms)", "",
                  "| leg | range [s] | trials | monotone | first passing T [s] | counterexample |",
                  "|---|---|---|---|---|---|"]
        for r in rows:
            s = r["scan"]
            lines.append(f"| {r['leg']} | {s['range_s'][0]}–{s['range_s'][1]} | {s['trials']} | {s['monotone']} | "
                         f"{s['first_pass_s']} | {s['counterexample_s'] or '-'} |")
    if sens:
        lines += ["", "## What DecARt-S pays for (motor limits changed in memory, design file untouched)", "",
                  "| case | DecARt FAST [s] | DecARt-S FAST [s] | ratio | DecARt limited by | DecARt-S limited by | "
                  "peak leg_length speed DecARt [rad/s] | peak knee speed DecARt-S [rad/s] | "
                  "peak leg_pitch torque DecARt / DecARt-S [N·m] |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for s in sens:
            lines.append(f"| {s['case']} | {s['decart_fast_s']} | {s['serial_fast_s']} | {s['ratio']} | "
                         f"{s['decart_limit']} | {s['serial_limit']} | {s['decart_peak_leg_length_radps']} | "
                         f"{s['serial_peak_knee_radps']} | "
                         f"{s['decart_peak_leg_pitch_nm']} / {s['serial_peak_leg_pitch_nm']} |")
    path.write_text("\n".join(lines) + "\n")


def write_png(path: Path, rows, rule: str, other: str) -> None:
    """Bar chart: FAST and L/FAST of every leg under the default rule, the other rule beside it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [r["leg"] for r in rows]
    x = np.arange(len(names))
    fast = [r["fast_s"] or 0.0 for r in rows]
    fast_o = [r["other_rule"]["fast_s"] or 0.0 for r in rows]
    vel = [r["walking_velocity_mps"] or 0.0 for r in rows]
    vel_o = [r["other_rule"].get("walking_velocity_mps") or 0.0 for r in rows]
    comp = [(i, r["compliant"]) for i, r in enumerate(rows) if r.get("compliant", {}).get("fast_s")]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.2), dpi=110)
    for ax, a, b, fmt, label in ((a1, fast, fast_o, "{:.3f}", "FAST [s] (lower is faster)"),
                                 (a2, vel, vel_o, "{:.2f}", "theoretical walking velocity L/FAST [m/s]")):
        w3 = 0.27
        ax.bar(x - w3, a, w3, label=f"start_foot={rule} (default)", color="#1f77b4")
        ax.bar(x, b, w3, label=f"start_foot={other}", color="#aec7e8")
        for i, (u, w) in enumerate(zip(a, b, strict=True)):
            ax.text(i - w3, u, fmt.format(u), ha="center", va="bottom", fontsize=6)
            ax.text(i, w, fmt.format(w) if w else "refused", ha="center", va="bottom", fontsize=6)
        for i, c in comp:  # Cassie with compliant springs, the third bar of its group
            u = c["fast_s"] if ax is a1 else c["walking_velocity_mps"]
            ax.bar(i + w3, u, w3, color="#ff7f0e", label="springs=compliant (Cassie)")
            ax.text(i + w3, u, fmt.format(u), ha="center", va="bottom", fontsize=6)
        ax.set_xticks(x, names)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    a1.legend(fontsize=8)
    fig.suptitle("FAST, fixed-base leg swing, one start-pose rule for every leg (default FastParams)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


if __name__ == "__main__":
    main()
