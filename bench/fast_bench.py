"""Benchmark FAST: time per estimate and µs per control step, optimised loop vs a straightforward reference.

Legs: DecARt and DecARt-S of the default design, and Unitree G1's left leg from the
``example-robot-data`` package. The reference (``decart_kin.fast.reference.ReferenceRunner``) runs the
same method step by step without the optimisations (new proxsuite QP per step, no warm start, no
unconstrained shortcut, dynamics evaluated twice, no early stop of failed trials); both go through
the same search, so the FAST values must match. Last line: one JSON object of the figures.

Usage: python bench/fast_bench.py [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from decart_kin.design import default_design
from decart_kin.fast import FastParams, TrialRunner, fast_for_leg, leg_for_design, leg_from_urdf
from decart_kin.fast._geometry import geometry_for
from decart_kin.fast.peers import PEERS, example_robot_data_g1
from decart_kin.fast.reference import ReferenceRunner


def legs():
    """The legs to time: DecARt, DecARt-S and, when available, G1 (name -> LegSpec)."""
    d = default_design()
    out = {"DecARt": leg_for_design(d), "DecARt-S": leg_for_design(d, serial=True)}
    g1 = example_robot_data_g1()
    if g1 is not None:
        s = PEERS["G1"]
        out["G1"] = leg_from_urdf(g1, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint)
    else:
        print("G1: example-robot-data not found, skipped")
    return out


def us_per_step(runner_cls, leg, params, T=1.0, repeat=3):
    """Microseconds per simulation step of one trial of duration T [s] (best of ``repeat``)."""
    runner = runner_cls(leg, geometry_for(leg, params), params)
    runner.run(0.02)  # warm up
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = runner.run(T)
        best = min(best, (time.perf_counter() - t0) / res.steps * 1e6)
    return best


def main() -> None:
    """Time the FAST trial runners; print the figures, last line one JSON object."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="estimates timed per leg (median)")
    args = ap.parse_args()
    params = FastParams()
    figures = {}
    print(f"{'leg':10s} {'FAST [s]':>9s} {'ref FAST':>9s} {'est. [ms]':>10s} {'ref est. [ms]':>14s} {'ratio':>6s} "
          f"{'us/step':>8s} {'ref us/step':>12s} {'ratio':>6s}")
    for name, leg in legs().items():
        fast_for_leg(leg, params)  # geometry cached, imports warm
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            res = fast_for_leg(leg, params)
            times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ref = fast_for_leg(leg, params, runner_factory=ReferenceRunner)
        t_ref = time.perf_counter() - t0
        est = statistics.median(times)
        us = us_per_step(TrialRunner, leg, params)
        us_ref = us_per_step(ReferenceRunner, leg, params, repeat=1)
        same = res.fast_s == ref.fast_s
        figures[name] = {
            "fast_s": res.fast_s, "reference_fast_s": ref.fast_s, "same_result": same,
            "estimate_s": round(est, 4), "reference_estimate_s": round(t_ref, 4),
            "estimate_speedup": round(t_ref / est, 2),
            "us_per_step": round(us, 1), "reference_us_per_step": round(us_ref, 1),
            "step_speedup": round(us_ref / us, 2), "trials": len(res.trials),
        }
        print(f"{name:10s} {res.fast_s:9.3f} {ref.fast_s:9.3f} {est * 1e3:10.1f} {t_ref * 1e3:14.1f} "
              f"{t_ref / est:6.2f} {us:8.1f} {us_ref:12.1f} {us_ref / us:6.2f}{'' if same else '  MISMATCH'}")
    print(json.dumps({"bench": "fast", "params": "defaults", "legs": figures}))


if __name__ == "__main__":
    main()
