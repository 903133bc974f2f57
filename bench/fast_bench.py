"""Benchmark FAST, cold: one estimate per leg with model loading, against a plain per-step reference loop.

Legs: DecARt and DecARt-S of the default design and the peers G1, GR1T2, T1 (from ``../shared/peers``;
G1 from ``example-robot-data`` when the peers are absent). Cassie is timed with ``--cassie`` (its
reference loop has no loop constraints, so only our side runs).

*Cold* means, in one process with the imports done once: every cache of ``decart_kin`` emptied (models,
swing geometry, bound), then the model loaded (the design's URDF built and parsed, or the peer's URDF read
and reduced), the swing geometry computed and the FAST search run. Both sides pay the same loading and
geometry; the figure is the wall time of the whole estimate, median of ``--repeat`` alternating runs.

* **ours**: :func:`decart_kin.fast.fast_for_leg`: the controller-free bound, the scan from the floor
  (docs/fast.md "Definition"), the optimised trial runner.
* **reference**: ``decart_kin.fast.reference.ReferenceRunner`` (a new proxsuite QP per step, no warm start,
  no shortcut, dynamics evaluated twice, ``pinocchio.integrate``, no early stop) through the search FAST
  used before the bound (first guess ``t_guess_s``, ×1.5 bracket, bisection): the plain loop doing the
  FAST search. Its FAST must equal ours (``same_result``).
* **reference, our trials**: the reference runner on exactly the durations our search tried (what the
  runner alone buys at equal trials).

Also the per-step floor (CPU µs): the Pinocchio calls one control step needs (forward kinematics with
the Jacobians and the classical acceleration, crba, nle) and its two Cholesky solves, timed alone, and
one warm-started proxsuite solve on a saturated step (steps at a limit add it), against our CPU µs per
step. Wall times are in the table too; on a machine shared with other work the CPU times are the
figures to compare. Last line: one JSON object of the figures, with the load average.

Usage: python bench/fast_bench.py [--repeat N] [--cassie]
"""

from __future__ import annotations

import argparse
import functools
import gc
import json
import math
import os
import statistics
import sys
import time

import numpy as np

from decart_kin.design import default_design
from decart_kin.fast import FastParams, TrialRunner, fast_for_leg, leg_for_design, leg_from_urdf
from decart_kin.fast._geometry import geometry_for
from decart_kin.fast.peers import PEERS, example_robot_data_g1, peer_path
from decart_kin.fast.reference import ReferenceRunner


def clear_caches() -> int:
    """Empty every functools cache of the loaded ``decart_kin`` modules and the bound's memos; count them."""
    n = 0
    for name, mod in list(sys.modules.items()):
        if not name.startswith("decart_kin") or mod is None:
            continue
        for obj in list(vars(mod).values()):
            if isinstance(obj, functools._lru_cache_wrapper) and getattr(obj, "__module__", "") == name:
                obj.cache_clear()
                n += 1
    from decart_kin.fast import bound

    bound._MEMO.clear()
    bound._PATHS.clear()
    return n


def loaders(cassie: bool = False):
    """{name: a function that loads the leg from scratch} (absent peers skipped)."""
    out = {"DecARt": lambda: leg_for_design(default_design()),
           "DecARt-S": lambda: leg_for_design(default_design(), serial=True)}
    for name in ("G1", "GR1T2", "T1"):
        s = PEERS[name]
        p = peer_path(name) or (example_robot_data_g1() if name == "G1" else None)
        if p is None:
            print(f"{name}: absent, skipped")
            continue
        out[name] = functools.partial(leg_from_urdf, p, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint)
    if cassie:
        from bench.fast_table import CASSIE_LEG
        from decart_kin.fast.peers import peers_dir

        p = peers_dir() / "cassie" / "cassie_fixed.xml"
        if p.is_file():
            out["Cassie"] = functools.partial(leg_from_urdf, p, "left-foot", "left-hip-pitch", CASSIE_LEG, "left-knee")
    return out


def legacy_search(leg, params: FastParams, runner_cls) -> tuple[float | None, list[float]]:
    """FAST by the search used before the bound: ×1.5 bracket from ``t_guess_s``, then bisection.

    Returns (FAST [s] or None, durations tried). Assumes pass/fail monotone in T (true on these legs at
    the defaults: docs/fast.md "Monotonicity").
    """
    runner = runner_cls(leg, geometry_for(leg, params), params)
    r = params.resolution_s
    n_min = max(1, math.ceil(params.t_min_s / r - 1e-9))
    n_max = max(n_min, math.floor(params.t_max_s / r + 1e-9))
    seen: dict[int, bool] = {}

    def trial(n: int) -> bool:
        if n not in seen:
            seen[n] = runner.run(n * r).passed
        return seen[n]

    n = min(max(int(round(params.t_guess_s / r)), n_min), n_max)
    lo = hi = None
    if trial(n):
        hi = n
        while hi > n_min:
            n = max(n_min, min(hi - 1, int(hi / 1.5)))
            if trial(n):
                hi = n
            else:
                lo = n
                break
    else:
        lo = n
        while lo < n_max:
            n = min(n_max, max(lo + 1, int(math.ceil(lo * 1.5))))
            if trial(n):
                hi = n
                break
            lo = n
    if hi is not None and lo is not None:
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if trial(mid):
                hi = mid
            else:
                lo = mid
    return (None if hi is None else round(hi * r, 9)), [round(k * r, 9) for k in sorted(seen)]


def cold(fn):
    """(result, wall time [s], CPU time [s]) of ``fn()`` after emptying the caches (garbage collected first)."""
    clear_caches()
    gc.collect()
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def us_per_step(runner_cls, leg, params, T=1.0, repeat=3):
    """CPU µs per control step of one trial of duration T [s] (best of ``repeat``)."""
    runner = runner_cls(leg, geometry_for(leg, params), params)
    runner.run(0.02)  # warm up
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        res = runner.run(T)
        best = min(best, (time.process_time() - t0) / res.steps * 1e6)
    return best


def floor_us(leg, params, n: int = 300) -> tuple[float, float]:
    """The per-step floor, CPU µs: (the Pinocchio calls of a step and its Cholesky solves, one proxsuite solve).

    A step whose unconstrained minimiser meets the limits (most steps) needs forward kinematics with the
    Jacobians and the classical foot acceleration, ``crba``, ``nle`` and two Cholesky solves (the QP's
    minimiser, the simulation's M⁻¹(τ − h)); a step at a limit (lift-off of a fast swing) adds one
    warm-started proxsuite solve, timed here on a real saturated step of the leg's controller.
    """
    import pinocchio as pin
    from scipy.linalg import lapack

    from decart_kin.fast._search import default_runner

    m = leg.model
    d = m.createData()
    g = geometry_for(leg, params)
    q = np.array(g.q_start, float)
    v = np.full(m.nv, 0.1)
    z = np.zeros(m.nv)
    fid = leg.foot_frame_id
    lwa = pin.LOCAL_WORLD_ALIGNED
    best_calls = best_qp = math.inf
    runner = default_runner(leg)(leg, g, params)
    ctrl = runner.ctrl
    pb = ctrl.build(q, z, g.p_start, z[:3], 400.0 * (g.p_end - g.p_start))  # a saturating lift-off
    for _ in range(3):
        t0 = time.process_time()
        for _ in range(n):
            pin.forwardKinematics(m, d, q, v, z)
            pin.computeJointJacobians(m, d)
            pin.updateFramePlacement(m, d, fid)
            pin.getFrameJacobian(m, d, fid, lwa)
            pin.getFrameClassicalAcceleration(m, d, fid, lwa)
            M = pin.crba(m, d, q, pin.Convention.WORLD)
            h = pin.nle(m, d, q, v)
            lapack.dposv(M, h)
            lapack.dposv(M, h)
        best_calls = min(best_calls, (time.process_time() - t0) / n * 1e6)
        t0 = time.process_time()
        for i in range(n):
            ctrl._warm_solve(ctrl._qp, ctrl._init or i > 0, pb.H, pb.g, None, None, pb.C, pb.l, pb.u, pb.lb, pb.ub)
            ctrl._init = True
        best_qp = min(best_qp, (time.process_time() - t0) / n * 1e6)
    return best_calls, best_qp


def main() -> None:
    """Time every leg cold, ours vs the reference; print the table, last line one JSON object."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="cold estimates per leg and side (median)")
    ap.add_argument("--cassie", action="store_true", help="also time Cassie (ours only)")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat}: at least 1")
    params = FastParams()
    load0 = os.getloadavg()
    figures = {}
    legs = loaders(args.cassie)
    for fn in legs.values():  # imports and first-call costs outside the timings
        leg = fn()
        fast_for_leg(leg, params)
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}")
    print(f"{'leg':9s} {'FAST':>6s} {'bound':>7s} {'ref FAST':>8s} {'ours [ms]':>9s} {'ref [ms]':>9s} {'speedup':>7s} "
          f"{'CPU ours':>8s} {'CPU ref':>8s} {'speedup':>7s} "
          f"{'trials':>6s} {'ref trials':>10s} {'ref@ours':>9s} {'us/step':>7s} {'floor':>6s} {'+QP':>6s}")
    for name, load in legs.items():
        ours_t, ref_t, ref_same_t, ours_c, ref_c = [], [], [], [], []
        res = ref = None
        for _ in range(args.repeat):
            res, t, c = cold(lambda load=load: fast_for_leg(load(), params))
            ours_t.append(t)
            ours_c.append(c)
            if name == "Cassie":
                continue
            ref, t, c = cold(lambda load=load: legacy_search(load(), params, ReferenceRunner))
            ref_t.append(t)
            ref_c.append(c)
        if res is None:
            continue
        leg = load()
        if ref is not None:  # the reference runner on our search's durations
            def same(leg=leg, res=res):
                runner = ReferenceRunner(leg, geometry_for(leg, params), params)
                return [runner.run(t.duration_s).passed for t in res.trials]

            verdicts, t, c = cold(same)
            ref_same_t.append(c)
            agree = verdicts == [t.passed for t in res.trials]
        us = us_per_step(TrialRunner, leg, params) if not leg.loops else None
        fl, fl_qp = floor_us(leg, params) if not leg.loops else (None, None)
        est, est_ref = statistics.median(ours_t), (statistics.median(ref_t) if ref_t else None)
        cpu, cpu_ref = statistics.median(ours_c), (statistics.median(ref_c) if ref_c else None)
        row = {"fast_s": res.fast_s, "fast_bound_s": res.fast_bound_s, "trials": len(res.trials),
               "steps": sum(t.steps for t in res.trials), "cold_estimate_s": round(est, 4),
               "cold_estimate_cpu_s": round(cpu, 4), "cold_estimate_runs_s": [round(t, 4) for t in ours_t]}
        if est_ref is not None and cpu_ref is not None and ref is not None:
            row.update({"reference_fast_s": ref[0], "same_result": ref[0] == res.fast_s,
                        "reference_trials": len(ref[1]), "reference_cold_estimate_s": round(est_ref, 4),
                        "reference_cold_estimate_cpu_s": round(cpu_ref, 4),
                        "reference_cold_runs_s": [round(t, 4) for t in ref_t],
                        "speedup_cold": round(est_ref / est, 2), "speedup_cold_cpu": round(cpu_ref / cpu, 2),
                        "reference_on_our_trials_cpu_s": round(ref_same_t[0], 4),
                        "reference_on_our_trials_same_verdicts": agree,
                        "speedup_at_equal_trials_cpu": round(ref_same_t[0] / cpu, 2)})
        if us is not None:
            row.update({"cpu_us_per_step": round(us, 1), "floor_calls_cpu_us": round(fl, 1),
                        "floor_proxsuite_solve_cpu_us": round(fl_qp, 1),
                        "us_per_step_over_floor": round(us / fl, 2)})
        figures[name] = row
        print(f"{name:9s} {res.fast_s:6.3f} {res.fast_bound_s or 0:7.4f} "
              f"{(ref[0] if ref else float('nan')) or float('nan'):8.3f} {est * 1e3:9.1f} "
              f"{(est_ref or float('nan')) * 1e3:9.1f} {row.get('speedup_cold', float('nan')):7.2f} "
              f"{cpu * 1e3:8.1f} {(cpu_ref or float('nan')) * 1e3:8.1f} "
              f"{row.get('speedup_cold_cpu', float('nan')):7.2f} "
              f"{len(res.trials):6d} {row.get('reference_trials', 0):10d} "
              f"{row.get('speedup_at_equal_trials_cpu', float('nan')):9.2f} {us or float('nan'):7.1f} "
              f"{fl or float('nan'):6.1f} {fl_qp or float('nan'):6.1f}"
              + ("" if row.get("same_result", True) else "  MISMATCH"))
    load1 = os.getloadavg()
    print(f"load average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    print(json.dumps({"bench": "fast", "params": "defaults", "mode": "cold, model loading included",
                      "repeat": args.repeat, "load_average_before": [round(x, 2) for x in load0],
                      "load_average_after": [round(x, 2) for x in load1], "legs": figures}))


if __name__ == "__main__":
    main()
