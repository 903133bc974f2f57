"""Real-time factor of the walking simulation (MuJoCo plant + ALIP planner + whole-body QP) against MuJoCo alone.

Run: ``python -m bench.walk_bench [--speed 0.5] [--duration 10]``.

1. ``simulate`` walks the DecARt biped (default design) at ``--speed`` for ``--duration`` seconds, recording
   the plant's control vector at every control step.
2. Baseline, in the same process right after: the same plant, stepped by MuJoCo alone at the same timestep,
   replaying those controls open-loop (the same number of ``mj_step`` calls, the controller's cost removed).

Printed: both real-time factors (simulated seconds per wall-clock second) and their ratio, the same two in
CPU time of this process (less sensitive to other processes on a shared machine), the load average, and
the walk's outcome. No figure is asserted: the numbers are the result.
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np

from decart_kin.biped import decart_robot
from decart_kin.design import default_design
from decart_kin.walk._simulate import CONTROL_HZ, build_plant, simulate
from decart_kin.walk.config import WalkConfig


def baseline(robot, config: WalkConfig, ctrl: np.ndarray) -> tuple[float, float, float]:
    """Replay ``ctrl`` (one row per control step) open-loop on a fresh plant: (simulated s, wall s, CPU s)."""
    model, data, _ = build_plant(robot, config)
    ts = model.opt.timestep
    n_sub = max(1, round((1.0 / CONTROL_HZ) / ts))
    w0, c0 = time.perf_counter(), time.process_time()
    for u in ctrl:
        data.ctrl[:] = u
        for _ in range(n_sub):
            mujoco.mj_step(model, data)
    return len(ctrl) * n_sub * ts, time.perf_counter() - w0, time.process_time() - c0


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=0.5, help="walking speed [m/s]")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    args = ap.parse_args(argv)
    robot = decart_robot(default_design())
    cfg = WalkConfig(speed_mps=args.speed, duration_s=args.duration)
    load0 = os.getloadavg()
    res = simulate(robot, cfg, record=True)
    sim_s = float(res.extra["simulated_s"])
    wall_ctl, cpu_ctl = float(res.extra["wall_s"]), sim_s / float(res.extra["cpu_real_time_factor"])
    base_s, wall_mj, cpu_mj = baseline(robot, cfg, res.extra["record"]["ctrl"])
    load1 = os.getloadavg()
    rtf_ctl, rtf_mj = sim_s / wall_ctl, base_s / wall_mj
    print(f"robot {res.robot}: {args.speed:g} m/s for {args.duration:g} s: walked={res.walked} "
          f"distance={res.distance_m:.2f} m steps={res.steps} ({res.limited_by})")
    print(f"plant timestep {res.timestep_s * 1e3:g} ms, controller {res.control_hz:g} Hz, cores {os.cpu_count()}")
    print(f"load average (1 min) before/after: {load0[0]:.2f} / {load1[0]:.2f}")
    print(f"real-time factor, sim + controller: {rtf_ctl:.3f}   (CPU time: {sim_s / cpu_ctl:.3f})")
    print(f"real-time factor, MuJoCo alone:     {rtf_mj:.3f}   (CPU time: {base_s / cpu_mj:.3f})")
    print(f"ratio (sim + controller) / MuJoCo alone: {rtf_ctl / rtf_mj:.3f}   (CPU time: "
          f"{(sim_s / cpu_ctl) / (base_s / cpu_mj):.3f})")
    print(f"controller share of the CPU time per control step: "
          f"{(cpu_ctl / sim_s - cpu_mj / base_s) * 1e3 * 1e3 / res.control_hz:.0f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
