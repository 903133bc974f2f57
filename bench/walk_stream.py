"""The Walk tab's live stream: frames per second reaching the browser and the walk's real-time factor.

Usage: ``python bench/walk_stream.py [--duration S] [--speed V]``. Starts ``decart serve`` on a free
loopback port, opens the explorer in headless chromium (Debian's), starts a walk on the Walk tab and
counts, while it runs, the frames the page applies (each frame's atomic batch sets the tab's status
line "t = 1.234 s · torso x = ...", DOM text: every new time the page shows is one frame it applied),
beside the server's own figures (``GET /api/scene``: poses sent per second, the real-time factor
measured on the worker's clocks). Baseline in the same run: the same ``simulate()`` alone in a spawned
process with no frames drawn; the ratio of the two real-time factors is what the streaming costs.
Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def _baseline(speed: float, duration: float, out: Any) -> None:
    from decart_kin.walk import simulate
    from decart_kin.walk.config import RobotRef, WalkConfig

    robot = RobotRef().build()
    r = simulate(robot, WalkConfig(speed_mps=speed, duration_s=duration))
    out.put(r.real_time_factor)


def baseline_rtf(speed: float, duration: float) -> float:
    """The real-time factor of ``simulate()`` alone in a spawned process (no frames)."""
    ctx = multiprocessing.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_baseline, args=(speed, duration, q))
    p.start()
    try:
        return float(q.get(timeout=1200))
    finally:
        p.join(timeout=10)
        if p.is_alive():
            p.kill()


def stream(speed: float, duration: float) -> dict[str, Any]:
    """Walk on the Walk tab in chromium; the browser's and the server's figures."""
    from playwright.sync_api import sync_playwright

    from tests.e2e.helpers import ARGS, CHROMIUM, close_notices, free_port, get_json, number_box, type_into

    port = free_port()
    base = f"http://127.0.0.1:{port}"
    log = open("/tmp/walk_stream_serve.log", "w")  # noqa: SIM115 - closed below
    server = subprocess.Popen([sys.executable, "-m", "app", "serve", "--host", "127.0.0.1", "--port", str(port)],
                              cwd=REPO, stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.time() + 180
        while True:
            try:
                get_json(base + "/api/health")
                break
            except OSError:
                if time.time() > deadline or server.poll() is not None:
                    raise RuntimeError("decart serve did not start") from None
                time.sleep(0.3)
        with sync_playwright() as p:
            ctx = p.chromium.launch_persistent_context("/tmp/walk_stream_chromium", executable_path=CHROMIUM,
                                                       headless=True, args=ARGS,
                                                       viewport={"width": 1280, "height": 720})
            pg = ctx.new_page()
            pg.goto(base + "/viser/")
            pg.wait_for_selector("canvas", timeout=120_000)
            pg.get_by_text("Drive by").wait_for(timeout=120_000)
            close_notices(pg)
            pg.get_by_role("tab", name="Walk").click()
            box = number_box(pg, "Walk length")
            type_into(box, f"{duration:g}")
            box.press("Enter")
            box = number_box(pg, "Walk speed")
            type_into(box, f"{speed:g}")
            box.press("Enter")
            # every frame's batch sets the status line "walking · t = 1.234 s · torso x = ..." (DOM text, in
            # the same atomic batch as the pose): each new simulated time the page shows is one frame applied
            pg.evaluate("""() => { window.__walkTexts = new Map();
                new MutationObserver(ms => { for (const m of ms) {
                  const hit = /t = ([0-9]+[.][0-9]{3}) s · torso x/.exec(m.target.textContent || "");
                  if (hit && !window.__walkTexts.has(hit[1])) window.__walkTexts.set(hit[1], performance.now()); } })
                .observe(document.body, {subtree: true, childList: true, characterData: true}); }""")
            pg.get_by_role("button", name="Start walk").click()

            def walk() -> dict[str, Any]:
                return get_json(base + "/api/scene")["sessions"][-1]["walk"]

            while (walk()["t_s"] or 0.0) < 1.0:
                time.sleep(0.2)
            w0, t0 = time.monotonic(), walk()["t_s"]
            b0 = pg.evaluate("() => window.__walkTexts.size")
            samples = []
            while walk()["running"]:
                w = walk()
                if w["real_time_factor"] is not None:
                    samples.append((w["real_time_factor"], w["frames_drawn_per_s"]))
                time.sleep(1.0)
            w1, last = time.monotonic(), walk()
            b1 = pg.evaluate("() => window.__walkTexts.size")
            ctx.close()
    finally:
        server.terminate()
        server.wait(timeout=20)
        log.close()
    span = w1 - w0
    return {
        "browser_frames_per_s": (b1 - b0) / span,
        "server_poses_per_s_median": sorted(s[1] for s in samples)[len(samples) // 2] if samples else None,
        "live_rtf_median": sorted(s[0] for s in samples)[len(samples) // 2] if samples else None,
        "live_rtf_overall": (last["t_s"] - t0) / span,
        "result_rtf": (last["result"] or {}).get("real_time_factor"),
        "wall_s": span,
    }


def main() -> None:
    """Run both and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=6.0, help="simulated seconds of each walk [s]")
    ap.add_argument("--speed", type=float, default=0.5, help="commanded speed [m/s]")
    args = ap.parse_args()
    live = stream(args.speed, args.duration)
    base = baseline_rtf(args.speed, args.duration)
    live["baseline_rtf_simulate_alone"] = base
    live["live_over_baseline_rtf"] = (live["result_rtf"] or 0.0) / base if base else None
    live["duration_s"], live["speed_mps"] = args.duration, args.speed
    print(json.dumps(live, indent=2))


if __name__ == "__main__":
    main()
