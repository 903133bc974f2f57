"""Study throughput: points/s of a grid on 1 and 2 local workers, with and without warm starts.

Baselines in the same run: 1 worker (for the scaling efficiency of 2 workers) and cold FAST searches
(for the trials and the worker CPU time per point saved by warm starts; CPU time is the figure that
survives a machine shared with other jobs, wall-clock points/s do not). Also the workers' resident
memory before and after the study (flat = no leak) and their peak. Every run starts its own pool and
warms it up with one point before timing (imports, first model build). The last line is one JSON object.

Where 2 workers lose against 1, three figures of each run tell why: ``cpu_s_per_trial`` (the cost of a
FAST trial: rises when workers compete for cores, e.g. with extra BLAS threads), ``busy_fraction``
(share of the study's wall time each worker spent computing points: below 1 = idle workers, waiting
for work) and ``cpu_over_wall_in_points`` (CPU time over wall time while computing: below 1 = the
worker was runnable but had no core: other processes, the coordinator). ``parent_cpu_s`` is the
coordinator's own CPU time, and the 1-minute load average is printed before and after every run.
Last, the same fixed work (cold points, identical trials) runs on 1 worker alone and then on each of 2
workers at once: the CPU ratio is what sharing the machine itself costs a worker, warm starts aside.

    python bench/study_bench.py                # 8 x 8 = 64 points, default FAST parameters
    python bench/study_bench.py --n 2          # tiny (smoke test)
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pyarrow.parquet as pq  # noqa: E402

from decart_kin.study import LocalPool, run_study, space_from_args  # noqa: E402
from decart_kin.study.evaluate import single_threaded_blas  # noqa: E402


def worker_memory() -> tuple[int, float, float]:
    """(pid, resident memory now [MB], peak resident memory [MB]) of the calling worker process."""
    with open("/proc/self/statm") as fh:
        rss_pages = int(fh.read().split()[1])
    return os.getpid(), rss_pages * os.sysconf("SC_PAGE_SIZE") / 2**20, resource.getrusage(
        resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _memory(pool: LocalPool) -> dict[int, tuple[float, float]]:
    seen: dict[int, tuple[float, float]] = {}
    for _ in range(6):  # tasks land on arbitrary workers: ask a few times
        for pid, now, peak in (f.result() for f in [pool.submit(worker_memory) for _ in range(4 * pool.workers)]):
            seen[pid] = (now, peak)
        if len(seen) >= pool.workers:
            break
    return seen


def run(n: int, workers: int, warm: bool, params) -> dict:
    """One timed study of an n x n grid on a fresh pool of ``workers`` processes."""
    grid = [f"leg_length_motor.velocity=8:32:{n}", f"leg_pitch_motor.effort=60:240:{n}"]
    pool = LocalPool(workers)
    try:
        with tempfile.TemporaryDirectory() as warmup:
            run_study(space_from_args(vary=["leg_pitch_motor.effort=100:100:1"]), warmup, params=params,
                      backend=pool, progress=False)
            # every worker warm: one single-point study per worker
            for k in range(1, workers):
                run_study(space_from_args(vary=[f"leg_pitch_motor.effort={100 + k}:{100 + k}:1"]), warmup,
                          params=params, backend=pool, progress=False, overwrite=True)
        before = _memory(pool)
        load0 = os.getloadavg()[0]
        with tempfile.TemporaryDirectory() as out:
            r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
            s = run_study(space_from_args(vary=grid), out, params=params, backend=pool, warm=warm, progress=False)
            elapsed = time.perf_counter() - t0
            r1 = resource.getrusage(resource.RUSAGE_SELF)
            rows = pq.read_table(Path(out) / "results.parquet",
                                 columns=["cpu_s", "elapsed_s", "worker", "trials_decart", "trials_serial"]).to_pylist()
        load1 = os.getloadavg()[0]
        threads = [f.result() for f in [pool.submit(single_threaded_blas) for _ in range(workers)]]
        after = _memory(pool)
    finally:
        pool.close()
    cpu = sum(r["cpu_s"] for r in rows)
    trials = sum(r["trials_decart"] + r["trials_serial"] for r in rows)
    busy: dict[str, float] = {}
    for r in rows:
        busy[r["worker"]] = busy.get(r["worker"], 0.0) + r["elapsed_s"]
    return {
        "workers": workers, "warm": warm, "points": s.points, "elapsed_s": round(elapsed, 3),
        "points_per_s": round(s.points / elapsed, 3), "trials_per_point": s.trials_per_point,
        "cpu_s_per_point": round(cpu / s.points, 4), "cpu_s_per_trial": round(cpu / trials, 5),
        "busy_fraction": [round(b / elapsed, 3) for b in busy.values()],
        "cpu_over_wall_in_points": round(cpu / sum(busy.values()), 3),
        "parent_cpu_s": round(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime, 3),
        "blas_threads": sorted({n for t in threads for _, n in t}),
        "load_1min_before_after": [round(load0, 2), round(load1, 2)],
        "rss_before_mb": [round(v[0], 1) for v in before.values()],
        "rss_after_mb": [round(v[0], 1) for v in after.values()],
        "peak_rss_mb": [round(v[1], 1) for v in after.values()],
    }


def same_work(base_toml: str, params, n: int) -> tuple[float, float, int]:
    """(CPU s, wall s, trials) of ``n`` fixed cold points on the calling worker (the same work on every call)."""
    from decart_kin.study.evaluate import PointTask, evaluate_batch

    tasks = [PointTask(i, f"probe{i}", {"leg_length_motor.velocity": 10.0 + 2.0 * i}) for i in range(n)]
    c0, t0 = time.process_time(), time.perf_counter()
    rows = evaluate_batch(base_toml, params, tasks, False)
    trials = sum(r["trials_decart"] + r["trials_serial"] for r in rows)
    return time.process_time() - c0, time.perf_counter() - t0, trials


def contention(params, n: int = 6) -> dict:
    """The same fixed work on 1 worker alone, then on each of 2 workers at once: CPU s of each (ratio = contention).

    Identical points, cold searches (the same trials every time): any rise in CPU with 2 workers comes
    from the workers sharing the machine (cores, caches, threads), not from the warm starts.
    """
    from decart_kin.design import default_design, dumps

    text = dumps(default_design())
    out = {}
    for workers in (1, 2):
        pool = LocalPool(workers)
        try:
            for f in [pool.submit(same_work, text, params, 1) for _ in range(2 * workers)]:  # start and warm
                f.result()
            res = [f.result() for f in [pool.submit(same_work, text, params, n) for _ in range(workers)]]
        finally:
            pool.close()
        out[workers] = res
    cpu1 = out[1][0][0]
    cpu2 = sum(r[0] for r in out[2]) / 2
    return {"points": n, "trials": out[1][0][2], "cpu_s_1_worker": round(cpu1, 3),
            "cpu_s_2_workers": [round(r[0], 3) for r in out[2]],
            "wall_s_2_workers": [round(r[1], 3) for r in out[2]], "cpu_ratio_2_over_1": round(cpu2 / cpu1, 3)}


def main() -> int:
    """Run the four configurations and print a table and the JSON figures."""
    from decart_kin.fast import FastParams

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=8, help="grid values per axis (n x n points)")
    args = ap.parse_args()
    params = FastParams()
    runs = [run(args.n, 1, True, params), run(args.n, 2, True, params), run(args.n, 1, False, params)]
    same = contention(params, n=max(1, min(6, args.n * args.n)))
    w1, w2, cold = runs
    print(f"{'workers':>7} {'warm':>5} {'points':>6} {'elapsed [s]':>11} {'points/s':>9} {'trials/pt':>9} "
          f"{'CPU s/pt':>8} {'ms/trial':>8} {'busy':>11} {'CPU/wall':>8} {'parent CPU s':>12} {'load':>11} "
          f"{'RSS before -> after [MB]':>26} {'peak [MB]':>10}")
    for r in runs:
        mem = f"{'/'.join(map(str, r['rss_before_mb']))} -> {'/'.join(map(str, r['rss_after_mb']))}"
        print(f"{r['workers']:>7} {str(r['warm']):>5} {r['points']:>6} {r['elapsed_s']:>11.2f} "
              f"{r['points_per_s']:>9.2f} {r['trials_per_point']:>9.2f} {r['cpu_s_per_point']:>8.3f} "
              f"{1000 * r['cpu_s_per_trial']:>8.2f} {'/'.join(map(str, r['busy_fraction'])):>11} "
              f"{r['cpu_over_wall_in_points']:>8.3f} {r['parent_cpu_s']:>12.3f} "
              f"{'->'.join(map(str, r['load_1min_before_after'])):>11} {mem:>26} "
              f"{max(r['peak_rss_mb']):>10.1f}")
    figures = {
        "grid": f"{args.n}x{args.n}",
        "points_per_s_1_worker": w1["points_per_s"],
        "points_per_s_2_workers": w2["points_per_s"],
        "scaling_efficiency": round(w2["points_per_s"] / (2 * w1["points_per_s"]), 3),
        "trials_per_point_warm": w1["trials_per_point"],
        "trials_per_point_cold": cold["trials_per_point"],
        "trials_ratio_cold_over_warm": round(cold["trials_per_point"] / w1["trials_per_point"], 3),
        "speedup_warm_over_cold_1_worker": round(w1["points_per_s"] / cold["points_per_s"], 3),
        "cpu_s_per_point_warm": w1["cpu_s_per_point"],
        "cpu_s_per_point_cold": cold["cpu_s_per_point"],
        "cpu_ratio_cold_over_warm": round(cold["cpu_s_per_point"] / w1["cpu_s_per_point"], 3),
        "trials_per_point_warm_2_workers": w2["trials_per_point"],
        "cpu_s_per_trial_1_worker": w1["cpu_s_per_trial"],
        "cpu_s_per_trial_2_workers": w2["cpu_s_per_trial"],
        "load_1min_start_end": [runs[0]["load_1min_before_after"][0], round(os.getloadavg()[0], 2)],
        "same_work_cpu_ratio_2_over_1_workers": same["cpu_ratio_2_over_1"],
        "peak_rss_mb_per_worker": max(max(r["peak_rss_mb"]) for r in runs),
        "rss_growth_mb_per_worker": round(max(max(r["rss_after_mb"]) - min(r["rss_before_mb"]) for r in runs), 1),
        "cpu_count": os.cpu_count(),
        "runs": runs,
        "same_work": same,
    }
    print(f"same work (cold, {same['points']} points, {same['trials']} trials) on 1 worker alone: "
          f"{same['cpu_s_1_worker']:.3f} CPU s; on each of 2 workers at once: "
          f"{'/'.join(map(str, same['cpu_s_2_workers']))} CPU s (ratio {same['cpu_ratio_2_over_1']:.3f})")
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
