"""Server-side latency of the explorer: pose slider -> scene update, design change -> both legs' FAST.

A pose slider's callback to the queued scene update, and a design change to both legs' FAST results
(warm-started vs cold).

Builds one explorer session exactly as a browser tab gets it (every panel: pose,
rods, teach, design, FAST, export) on a viser server on a free loopback port, waits until
the tab's FAST worker processes have started and gone idle (their start takes both cores for a
few seconds after a tab opens), then moves the "height" and "x" sliders 1000 times. Each sample times the slider
assignment, which runs the callback synchronously: closed-form IK, the rod solver,
the leg's joint frames, the gizmo, the rods and teach overlays and the GUI text,
up to viser queueing the messages. No browser is needed (messages are queued the
same way with or without one). The baseline, in the same run on the same session and
poses, poses the leg as viser's stock ``ViserUrdf.update_cfg`` does (yourdfpy's scene graph,
every joint frame re-sent) instead of the app's
per-joint update.

The Teach tab's drawings are on in every run (part labels, meshing knee gears, 4-bar, motor
colours, leg axis and ankle path); a second run adds the capability views (velocity
ellipsoid of DecARt and of DecARt-S, shown beside it and posed by its own IK each time), a third
shows both legs' force polytopes instead.
Then the lesson's twin-swing step plays through the session's animator for ``--anim-s``
seconds: frames per second drawn, and the cost of one frame (leg, DecARt-S, every overlay,
one atomic batch) timed by scrubbing through every sample. Last line: one JSON object.

    python bench/ui_latency.py [--n 1000] [--anim-s 3]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import platform
import time

import numpy as np
import psutil  # installed with dask[distributed]; bench/soak.py uses it too
from _net import free_port  # bench/_net.py (this script's directory is on sys.path)


def _cpu_s(pid: int) -> float:
    """CPU seconds (user + system) a process has used so far (0 when it is gone)."""
    try:
        t = psutil.Process(pid).cpu_times()
    except psutil.NoSuchProcess:
        return 0.0
    return t.user + t.system


def _settle(state, timeout_s: float = 60.0) -> tuple[float, bool]:
    """Wait until the tab's pool of FAST workers has started and gone idle: (seconds it took, whether it did).

    A new tab starts its worker processes, and their imports take both cores for a few seconds:
    a pose timed then measures that start, not the pose path. Idle: the workers used under 10 ms
    of CPU in the last 0.5 s.
    """
    t0 = time.monotonic()
    jobs = state.jobs
    while len(jobs.worker_pids()) < jobs.limits.workers and time.monotonic() - t0 < timeout_s:
        time.sleep(0.05)
    started = len(jobs.worker_pids()) >= jobs.limits.workers
    last = sum(_cpu_s(p) for p in jobs.worker_pids())
    while started and time.monotonic() - t0 < timeout_s:
        time.sleep(0.5)
        now = sum(_cpu_s(p) for p in jobs.worker_pids())
        if now - last < 0.01:
            return time.monotonic() - t0, True
        last = now
    return time.monotonic() - t0, False


def main() -> int:
    """Measure the explorer's UI latency; print the figures, last line one JSON object."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="slider updates timed (default 1000)")
    ap.add_argument("--fast-n", type=int, default=8, help="design changes timed to both legs' FAST (default 8)")
    ap.add_argument("--anim-s", type=float, default=3.0, help="seconds of lesson animation played (default 3)")
    args = ap.parse_args()

    import viser

    from app.scene.panels import build_panels
    from app.scene.session import Session
    from app.state import ExplorerState

    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        state = ExplorerState()
        session = Session(server, state)
        panels = build_panels(session)
        settle_s, settled = _settle(state)  # a tab as a user has it: its FAST workers started and idle
        pose, teach = panels.pose, panels.teach
        height, x = pose.target_sliders["height"], pose.target_sliders["x"]
        rng = np.random.default_rng(0)
        heights = rng.uniform(0.35, 0.74, args.n + 50)
        xs = rng.uniform(-0.1, 0.1, args.n + 50)

        def run() -> tuple[np.ndarray, int]:
            samples, unreachable = [], 0
            for i in range(args.n + 50):  # the first 50 warm caches up and are not counted
                slider, value = (height, round(heights[i], 4)) if i % 2 == 0 else (x, round(xs[i], 4))
                t0 = time.perf_counter()
                slider.value = value  # runs the on_update callback synchronously, as a browser event does
                dt = time.perf_counter() - t0
                if i >= 50:
                    samples.append(dt)
                    unreachable += not session.last.reachable
            return np.array(samples) * 1e3, unreachable

        ms, unreachable = run()
        # With the capability views: DecARt-S beside (its IK each pose) and both legs' velocity ellipsoids.
        teach.show_serial.value = True
        teach.cap_view.value = "Velocity ellipsoid"
        ms_cap, _ = run()
        caps_drawn = sorted(teach.scene.capability.q)
        teach.cap_view.value = "Force polytope"  # both legs' force polytopes instead
        ms_force, _ = run()
        teach.cap_view.value = "None"
        teach.show_serial.value = False
        # Lesson animation: frames per second through the session's animator, then the cost of one frame.
        from app.scene.teach.steps import STEPS

        lesson = teach.lesson
        lesson.go(next(i for i, st in enumerate(STEPS, start=1) if st.clip == "twin_swing"))
        t0 = time.perf_counter()
        time.sleep(args.anim_s)
        frames = lesson.timeline.frames
        fps = frames / (time.perf_counter() - t0)
        lesson.timeline.toggle()  # pause, then scrub through every sample
        clip = lesson.timeline.clip
        frame_ms = []
        for k in range(len(clip.t_s)):
            t1 = time.perf_counter()
            lesson.timeline.seek(float(clip.t_s[k]) if k else float(clip.t_s[-1]))
            frame_ms.append((time.perf_counter() - t1) * 1e3)
        session.stop_animation()
        # Baseline, same session and poses: the leg posed the way viser's stock ViserUrdf.update_cfg does it.
        session.leg.set_joints = session.leg.set_joints_general  # type: ignore[method-assign]
        ms_stock, _ = run()
        session.close()
        state.jobs.shutdown()
        fast = fast_path(args.fast_n)
    finally:
        server.stop()
    out = {
        "benchmark": "ui_latency",
        "what": "pose slider callback -> scene update queued (IK + rods + leg + overlays + GUI), server side",
        "n": len(ms),
        "settle_s": round(settle_s, 2),
        "settled": settled,
        "p50_ms": round(float(np.percentile(ms, 50)), 3),
        "p95_ms": round(float(np.percentile(ms, 95)), 3),
        "max_ms": round(float(ms.max()), 3),
        "stock_update_cfg_p50_ms": round(float(np.percentile(ms_stock, 50)), 3),
        "stock_update_cfg_p95_ms": round(float(np.percentile(ms_stock, 95)), 3),
        "speedup_p95_vs_stock": round(float(np.percentile(ms_stock, 95) / np.percentile(ms, 95)), 2),
        "unreachable_samples": int(unreachable),
        **fast,
        "capability_p50_ms": round(float(np.percentile(ms_cap, 50)), 3),
        "capability_p95_ms": round(float(np.percentile(ms_cap, 95)), 3),
        "capability_legs": caps_drawn,
        "capability_force_p50_ms": round(float(np.percentile(ms_force, 50)), 3),
        "capability_force_p95_ms": round(float(np.percentile(ms_force, 95)), 3),
        "animation_fps": round(float(fps), 1),
        "animation_frames": int(frames),
        "animation_frame_p95_ms": round(float(np.percentile(frame_ms, 95)), 3),
        "python": platform.python_version(),
        "viser": viser.__version__,
    }
    print(f"pose slider -> scene update: p50 {out['p50_ms']:.2f} ms, p95 {out['p95_ms']:.2f} ms over {out['n']} updates"
          " (rods, labels, gears, 4-bar, axis on)"
          + (f"; timed after the tab settled ({out['settle_s']:.1f} s)" if settled
             else f"; WARNING: the tab's FAST workers did not settle within {out['settle_s']:.0f} s"))
    print(f"  + capability views (both legs' velocity ellipsoids, DecARt-S by IK): "
          f"p50 {out['capability_p50_ms']:.2f} ms, p95 {out['capability_p95_ms']:.2f} ms")
    print(f"  + capability views (both legs' force polytopes, DecARt-S by IK): "
          f"p50 {out['capability_force_p50_ms']:.2f} ms, p95 {out['capability_force_p95_ms']:.2f} ms")
    print(f"lesson animation (twin swing): {out['animation_fps']:.1f} frames/s drawn over {args.anim_s:g} s; one frame "
          f"(both legs, every overlay, one batch) p95 {out['animation_frame_p95_ms']:.2f} ms")
    print(f"baseline, leg posed as ViserUrdf.update_cfg does: p50 {out['stock_update_cfg_p50_ms']:.2f} ms, "
          f"p95 {out['stock_update_cfg_p95_ms']:.2f} ms; ratio at p95 {out['speedup_p95_vs_stock']:.2f}x")
    print(f"design change -> both legs' FAST shown, server side: warm p50 {fast['fast_warm_p50_s']:.3f} s, "
          f"p95 {fast['fast_warm_p95_s']:.3f} s (debounce {fast['fast_debounce_s']:.2f} s included); "
          f"cold search p50 {fast['fast_cold_p50_s']:.3f} s (ratio {fast['fast_speedup_p50_cold_over_warm']:.2f}x); "
          f"old path (a new process per job) p50 {fast['fast_old_path_p50_s']:.3f} s "
          f"(ratio {fast['fast_speedup_p50_old_path_over_warm']:.2f}x); identical FAST warm = cold = old: "
          f"{fast['fast_identical']}/{fast['fast_compared']}")
    print("  warm path, parts (p50 ms): " + ", ".join(f"{k} {v}" for k, v in fast["fast_parts_p50_ms"].items()))
    print(json.dumps(out))
    return 0


def fast_path(n: int) -> dict:
    """From a Design-tab change to both legs' FAST results shown (the FastFinished event), three ways.

    Three tabs (each on its own viser server) take the same designs in turn (thigh_mass stepped by 20 g):
    ``warm`` warm-starts each leg from its previous FAST on the pool of pre-started workers (the live path),
    ``cold`` searches cold on the same pool, and ``old`` warm-starts on the previous path, a new worker
    process per job (its own job manager). Each change is timed from the Design panel's apply (the slider
    callback) to the run's FastFinished event, after every panel drew it, the live debounce included. The
    warm path is split into its parts (medians): the design change's own redraw, the debounce, the run's
    submission, then per leg the dispatch (queued to running in a worker), the compute in the worker and
    the delivery of the result, and the drawing after the last leg's result. All three must give the same
    FAST for every design and leg.
    """
    import threading

    import viser

    from app.jobs import JobLimits, JobManager
    from app.scene.events import LEGS, FastFinished
    from app.scene.fast.runs import DEBOUNCE_S
    from app.scene.panels import build_panels
    from app.scene.session import Session
    from app.state import ExplorerState

    pool = ExplorerState()
    old = ExplorerState(jobs=JobManager(limits=JobLimits(reuse_workers=False)))
    tabs = {}
    servers = []
    for mode, state in (("warm", pool), ("cold", pool), ("old", old)):
        with contextlib.redirect_stdout(io.StringIO()):
            servers.append(viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False))
        session = Session(servers[-1], state)
        panels = build_panels(session)
        panels.fast.runs.warm = mode != "cold"
        done = threading.Event()
        shown: list[float] = []
        session.events.subscribe(FastFinished, lambda _e, d=done, t=shown: (t.append(time.monotonic()), d.set()))
        tabs[mode] = (session, panels, done, shown)
    times: dict[str, list[float]] = {mode: [] for mode in tabs}
    parts: dict[str, list[float]] = {}
    same = compared = 0
    deadline = time.monotonic() + 120  # the pool's workers start with the tabs (prestart), as for a browser tab
    while len(pool.jobs.worker_pids()) < pool.jobs.limits.workers and time.monotonic() < deadline:
        time.sleep(0.05)
    try:
        for k in range(n + 1):  # the first change primes the warm tabs' hints and is not counted
            value = round(0.5 + 0.02 * (k + 1), 3)
            got = {}
            for mode, (_session, panels, done, shown) in tabs.items():
                done.clear()
                t0 = time.monotonic()
                panels.design.apply("thigh_mass", value)
                t_applied = time.monotonic()
                if not done.wait(120):
                    raise RuntimeError(f"no FAST result within 120 s ({mode})")
                runs = panels.fast.runs
                got[mode] = {leg: runs.results[leg].fast_s for leg in LEGS}
                if not k:
                    continue
                times[mode].append(shown[-1] - t0)
                if mode == "warm":
                    st, lt = runs.stamps, runs.leg_timing
                    received = max(st[f"{leg}.final"] for leg in LEGS)
                    for name, v in (("redraw", t_applied - t0), ("to_schedule", st["changed"] - t0),
                                    ("debounce", st["run"] - st["changed"]),
                                    ("submit", st["submitted"] - st["run"]), ("draw", shown[-1] - received)):
                        parts.setdefault(name, []).append(v)
                    for leg in LEGS:
                        for name, v in lt[leg].items():
                            parts.setdefault(f"{leg}.{name}", []).append(v)
            for leg in LEGS:
                compared += 1
                same += got["warm"][leg] == got["cold"][leg] == got["old"][leg]
    finally:
        for session, _panels, _done, _shown in tabs.values():
            session.close()
        pool.jobs.shutdown()
        old.jobs.shutdown()
        for srv in servers:
            srv.stop()
    p50 = {mode: float(np.percentile(v, 50)) for mode, v in times.items()}
    return {
        "fast_changes": len(times["warm"]),
        "fast_warm_p50_s": round(p50["warm"], 3),
        "fast_warm_p95_s": round(float(np.percentile(times["warm"], 95)), 3),
        "fast_cold_p50_s": round(p50["cold"], 3),
        "fast_cold_p95_s": round(float(np.percentile(times["cold"], 95)), 3),
        "fast_old_path_p50_s": round(p50["old"], 3),
        "fast_old_path_p95_s": round(float(np.percentile(times["old"], 95)), 3),
        "fast_speedup_p50_cold_over_warm": round(p50["cold"] / p50["warm"], 2),
        "fast_speedup_p50_old_path_over_warm": round(p50["old"] / p50["warm"], 2),
        "fast_parts_p50_ms": {name: round(1e3 * float(np.percentile(v, 50)), 1) for name, v in parts.items()},
        "fast_debounce_s": DEBOUNCE_S,
        "fast_identical": same,
        "fast_compared": compared,
    }


if __name__ == "__main__":
    raise SystemExit(main())
