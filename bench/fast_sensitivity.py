"""FAST's sensitivity to the tracking controller's gains, on every leg of the table, and whether the ranking changes.

Part 1 (every leg of ``bench/fast_table.py``: DecARt, DecARt-S, Cassie, GR1T2, G1, T1; absent peers skipped):
FAST under each set of controller gains in ``GAINS`` (foot PD, posture PD, posture weight), one set at a
time from the defaults, under the default start-pose rule. The bound ``fast_bound_s`` does not depend on
the gains (it has no controller), so it is printed once per leg. For every set: the legs ranked by FAST
(fastest first) and whether that ranking equals the defaults' ranking.

Part 2 (``--other``, DecARt and DecARt-S): the former one-change-at-a-time table of the other free
parameters (step, substeps, foot point, orientation task, position limits, start rule).

Prints markdown tables (the ones in docs/fast.md) and, last line, one JSON object with the machine's load.

Usage: python bench/fast_sensitivity.py [--other]
"""

from __future__ import annotations

import argparse
import json
import os
import time

from bench.fast_table import all_legs
from decart_kin.design import default_design
from decart_kin.fast import FastParams, fast_for_design, fast_for_leg

#: (label, FastParams changes): the controller gains tried on every leg.
GAINS: list[tuple[str, dict]] = [
    ("defaults (foot 900/60, posture 100/20, w 1e-4)", {}),
    ("foot_kp=400, foot_kd=40", {"foot_kp": 400.0, "foot_kd": 40.0}),
    ("foot_kp=2500, foot_kd=100", {"foot_kp": 2500.0, "foot_kd": 100.0}),
    ("foot_kd=30 (ζ = 0.5)", {"foot_kd": 30.0}),
    ("posture_kp=25, posture_kd=10", {"posture_kp": 25.0, "posture_kd": 10.0}),
    ("posture_kp=400, posture_kd=40", {"posture_kp": 400.0, "posture_kd": 40.0}),
    ("posture_weight=1e-5", {"posture_weight": 1e-5}),
    ("posture_weight=1e-3", {"posture_weight": 1e-3}),
]

#: (label, FastParams changes): the other free parameters, DecARt and DecARt-S only (``--other``).
OTHER: list[tuple[str, dict]] = [
    ("defaults", {}),
    ("dt_s=0.0005", {"dt_s": 0.0005}),
    ("sim_substeps=4", {"sim_substeps": 4}),
    ("decart_foot_frame=sole", {"decart_foot_frame": "sole"}),
    ("foot_orientation_weight=1", {"foot_orientation_weight": 1.0}),
    ("position_limits=False", {"position_limits": False}),
    ("start_foot=flat", {"start_foot": "flat"}),
]


def _limit(res) -> str:
    lim = res.limiting
    return "none (regularisation)" if lim.kind in (None, "none") else f"{lim.kind} {lim.joint}"


def ranking(fast: dict[str, float | None]) -> list[str]:
    """Leg names by FAST, fastest first (ties keep the table's order; a leg without FAST last)."""
    order = list(fast)
    return sorted(order, key=lambda n: (fast[n] is None, fast[n] or 0.0, order.index(n)))


def _ties_only(r: dict, ref: dict) -> bool:
    """True when ``r`` orders every pair of legs as ``ref`` does or ties them."""
    f, g = r["fast_s"], ref["fast_s"]
    names = list(f)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if None in (f[a], f[b], g[a], g[b]):
                continue
            if (f[a] - f[b]) * (g[a] - g[b]) < 0:
                return False
    return True


def ranking_text(names: list[str], fast: dict[str, float | None]) -> str:
    """``A < B = C``: the ranking with ties (equal FAST at the resolution) shown as ``=``."""
    out = names[0]
    for a, b in zip(names, names[1:], strict=False):
        out += f" {'=' if fast[a] == fast[b] else '<'} {b}"
    return out


def gains_table() -> dict:
    """Part 1: FAST of every leg under every gain set, the rankings, and the bounds."""
    base = FastParams()
    legs = {name: leg for name, (leg, _) in all_legs().items()}
    order = [n for n in ("DecARt", "DecARt-S", "Cassie", "GR1T2", "G1", "T1") if n in legs]
    rows = []
    bounds: dict[str, float | None] = {}
    for label, changes in GAINS:
        p = base.replace(**changes)
        fast: dict[str, float | None] = {}
        for name in order:
            res = fast_for_leg(legs[name], p)
            fast[name] = res.fast_s
            bounds[name] = res.fast_bound_s
        rows.append({"gains": label, "params": changes, "fast_s": fast, "ranking": ranking(fast)})
    ref = rows[0]
    for r in rows:  # a tie broken the other way is no change of ranking
        r["same_ranking"] = ranking_text(r["ranking"], r["fast_s"]).replace("=", "<") == \
            ranking_text(ref["ranking"], ref["fast_s"]).replace("=", "<") or _ties_only(r, ref)
        r["change_pct"] = {n: (None if r["fast_s"][n] is None or ref["fast_s"][n] is None
                               else round(100 * (r["fast_s"][n] / ref["fast_s"][n] - 1), 1)) for n in order}
    spread = {n: round(100 * (max(r["fast_s"][n] for r in rows) / min(r["fast_s"][n] for r in rows) - 1), 1)
              for n in order if all(r["fast_s"][n] is not None for r in rows)}
    head = "| gains | " + " | ".join(order) + " | ranking (fastest first) | same ranking |"
    print(head)
    print("|---|" + "---|" * len(order) + "---|---|")
    print("| bound `fast_bound_s` (no controller) | " + " | ".join(
        "–" if bounds[n] is None else f"{bounds[n]:.4f}" for n in order) + " | | |")
    for r in rows:
        cells = []
        for n in order:
            f, c = r["fast_s"][n], r["change_pct"][n]
            cells.append("–" if f is None else (f"{f:.3f}" if r is ref else f"{f:.3f} ({c:+.1f} %)"))
        print(f"| {r['gains']} | " + " | ".join(cells) + f" | {ranking_text(r['ranking'], r['fast_s'])} | "
              f"{'yes' if r['same_ranking'] else '**no**'} |")
    print("| spread max/min − 1 | " + " | ".join(f"{spread.get(n, 0):.1f} %" for n in order) + " | | |")
    return {"legs": order, "bounds_s": bounds, "rows": rows, "spread_pct": spread,
            "ranking_changes": [r["gains"] for r in rows if not r["same_ranking"]]}


def other_table() -> list[dict]:
    """Part 2: the other free parameters on DecARt and DecARt-S."""
    d = default_design()
    base = FastParams()
    rows = []
    print("| change | DecARt | DecARt-S | ratio | DecARt limited by | DecARt-S limited by |")
    print("|---|---|---|---|---|---|")
    for label, changes in OTHER:
        p = base.replace(**changes)
        a = fast_for_design(d, params=p)
        b = fast_for_design(d, serial=True, params=p)
        ratio = None if not (a.fast_s and b.fast_s) else round(b.fast_s / a.fast_s, 3)
        rows.append({"change": label, "params": changes, "decart_fast_s": a.fast_s, "serial_fast_s": b.fast_s,
                     "ratio": ratio, "decart_limit": _limit(a), "serial_limit": _limit(b)})
        print(f"| {label} | {a.fast_s:.3f} | {b.fast_s:.3f} | {ratio:.3f} | {_limit(a)} | {_limit(b)} |")
    return rows


def main() -> None:
    """Run part 1 (and part 2 with ``--other``); print the tables, then the JSON line."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--other", action="store_true", help="also the other free parameters on DecARt and DecARt-S")
    args = ap.parse_args()
    t0 = time.perf_counter()
    load0 = os.getloadavg()
    print(f"rule: start_foot={FastParams().start_foot} (default); load average before: {load0}")
    gains = gains_table()
    other = other_table() if args.other else []
    print(json.dumps({"bench": "fast_sensitivity", "default_rule": FastParams().start_foot, "rows": gains["rows"],
                      "gains": gains,
                      "other": other, "wall_s": round(time.perf_counter() - t0, 1),
                      "load_average_before": load0, "load_average_after": os.getloadavg()}))


if __name__ == "__main__":
    main()
