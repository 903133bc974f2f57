"""FAST's sensitivity to its free parameters on the default design: DecARt and DecARt-S, one change at a time.

Each row changes one ``FastParams`` field (or a pair of gains) from the defaults, under the default
start-pose rule unless the row says otherwise, and runs the same search on both legs. Prints a
markdown table (the one in docs/fast.md) and, last line, one JSON object of the figures with the
machine's load average.

Usage: python bench/fast_sensitivity.py
"""

from __future__ import annotations

import json
import os
import time

from decart_kin.design import default_design
from decart_kin.fast import FastParams, fast_for_design

#: (label, FastParams changes): the rows of the table.
ROWS: list[tuple[str, dict]] = [
    ("defaults", {}),
    ("posture_weight=1e-3", {"posture_weight": 1e-3}),
    ("posture_weight=1e-5", {"posture_weight": 1e-5}),
    ("foot_kp=400, foot_kd=40", {"foot_kp": 400.0, "foot_kd": 40.0}),
    ("foot_kp=2500, foot_kd=100", {"foot_kp": 2500.0, "foot_kd": 100.0}),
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


def main() -> None:
    """Run every row on both legs; print the markdown table, then the JSON line."""
    d = default_design()
    base = FastParams()
    rows = []
    t0 = time.perf_counter()
    print(f"rule: start_foot={base.start_foot} (default); load average before: {os.getloadavg()}")
    print("| change | DecARt | DecARt-S | ratio | DecARt limited by | DecARt-S limited by |")
    print("|---|---|---|---|---|---|")
    for label, changes in ROWS:
        p = base.replace(**changes)
        a = fast_for_design(d, params=p)
        b = fast_for_design(d, serial=True, params=p)
        ratio = None if not (a.fast_s and b.fast_s) else round(b.fast_s / a.fast_s, 3)
        rows.append({"change": label, "params": changes, "decart_fast_s": a.fast_s, "serial_fast_s": b.fast_s,
                     "ratio": ratio, "decart_limit": _limit(a), "serial_limit": _limit(b)})
        print(f"| {label} | {a.fast_s:.3f} | {b.fast_s:.3f} | {ratio:.3f} | {_limit(a)} | {_limit(b)} |")
    wall = time.perf_counter() - t0
    print(json.dumps({"bench": "fast_sensitivity", "default_rule": base.start_foot, "rows": rows,
                      "wall_s": round(wall, 1), "load_average": os.getloadavg()}))


if __name__ == "__main__":
    main()
