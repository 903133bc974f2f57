"""Soak: 8 concurrent clients against a real server on loopback for a bounded time; no 5xx, flat memory.

Starts the explorer's API (uvicorn, one worker, no 3D scene) on 127.0.0.1 and a free port, measures an
idle baseline (one client, IK requests), then runs ``--clients`` threads for ``--seconds`` mixing IK,
rods, design PUT/GET, FAST jobs (start, poll, cancel). Reports requests served, latency percentiles
(and p95 under load over the idle baseline's p95, the same requests in the same run), responses by
class, the cancel latency under load and on the idle server (a running job each time; on the idle
server also until the job's worker process is gone), and the server's RSS at the start and the end
(after a warm-up); the RSS may grow by at most ``--rss-bound-mb``. A probe (a process of its own, so
the clients' threads do not delay its readings) cancels running jobs, idle and during the soak,
alternately over HTTP and on a job manager of its own, timing the DELETE's answer,
``JobManager.cancel`` and the end of the job's worker (which a client of the server cannot see); the
load averages are reported with it. The last line is one JSON object. Only ever talks to 127.0.0.1.

    python bench/soak.py [--seconds 30] [--clients 8] [--rss-bound-mb 60]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import psutil
from _net import free_port  # bench/_net.py (this script's directory is on sys.path)

REPO = Path(__file__).resolve().parents[1]
HOST = "127.0.0.1"
SERVER = """
import sys, uvicorn
from app.main import create_app
uvicorn.run(create_app(scene=False), host="127.0.0.1", port=int(sys.argv[1]), log_level="warning", workers=1)
"""
#: a FAST job long enough to be cancelled while it runs (~seconds), well inside the work bound
SLOW_FAST = {"params": {"dt_s": 5e-4, "resolution_s": 5e-4, "early_stop": False}}
QUICK_FAST = {"params": {"resolution_s": 0.005}}



def _start_server(port: int) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", SERVER, str(port)], cwd=REPO)
    deadline = time.time() + 120
    while time.time() < deadline:
        try:
            if httpx.get(f"http://{HOST}:{port}/api/health", timeout=2).status_code == 200:
                return proc
        except httpx.HTTPError:
            time.sleep(0.2)
    proc.kill()
    raise SystemExit("soak: the server did not start within 120 s")


def _rss_mb(proc: subprocess.Popen) -> float:
    return psutil.Process(proc.pid).memory_info().rss / 2**20


class Client(threading.Thread):
    """One client: a random mix of requests until the deadline; records (kind, status, seconds)."""

    def __init__(self, base: str, deadline: float, seed: int):
        super().__init__(daemon=True)
        self.base, self.deadline, self.rng = base, deadline, random.Random(seed)
        self.records: list[tuple[str, int, float]] = []

    def call(self, http: httpx.Client, kind: str, method: str, path: str, **kw) -> httpx.Response | None:
        """One request, recorded; None (recorded as 599) when the server did not answer."""
        t0 = time.perf_counter()
        try:
            r = http.request(method, self.base + path, timeout=60, **kw)
        except httpx.HTTPError:
            self.records.append((kind, 599, time.perf_counter() - t0))  # no answer counts as a server error
            return None
        self.records.append((kind, r.status_code, time.perf_counter() - t0))
        return r

    def run(self) -> None:
        """Send requests until the deadline."""
        rng = self.rng
        with httpx.Client(headers={"origin": self.base}) as http:
            while time.time() < self.deadline:
                pick = rng.random()
                if pick < 0.35:
                    self.call(http, "ik", "POST", "/api/ik", json={
                        "x": rng.uniform(-0.1, 0.1), "y": rng.uniform(-0.05, 0.05), "height": rng.uniform(0.5, 0.62)})
                elif pick < 0.6:
                    self.call(http, "rods", "POST", "/api/rods", json={
                        "leg_length": rng.uniform(-1.0, -0.3), "ankle_roll": rng.uniform(-0.1, 0.1),
                        "ankle_pitch": rng.uniform(-0.3, 0.3)})
                elif pick < 0.72:
                    self.call(http, "design_put", "PUT", "/api/design",
                              json={"values": {"thigh_length": round(rng.uniform(0.27, 0.31), 4)}})
                elif pick < 0.85:
                    self.call(http, "design_get", "GET", "/api/design")
                elif pick < 0.93:
                    r = self.call(http, "fast_start", "POST", "/api/fast", json=QUICK_FAST)
                    if r is not None and r.status_code == 202:
                        job = r.json()["id"]
                        for _ in range(200):
                            s = self.call(http, "fast_poll", "GET", f"/api/fast/{job}")
                            if s is None or s.json().get("status") in ("done", "failed", "cancelled"):
                                break
                            time.sleep(0.05)
                else:
                    r = self.call(http, "fast_start", "POST", "/api/fast", json=SLOW_FAST)
                    if r is not None and r.status_code == 202:
                        job = r.json()["id"]
                        time.sleep(rng.uniform(0.1, 0.5))
                        self.call(http, "fast_cancel", "DELETE", f"/api/fast/{job}")


def _baseline(base: str, n: int) -> list[float]:
    times = []
    with httpx.Client() as http:
        for _ in range(n):
            t0 = time.perf_counter()
            http.post(base + "/api/ik", json={"x": 0.05, "y": 0.0, "height": 0.58}, timeout=30)
            times.append(time.perf_counter() - t0)
    return times


def _worker_pids(server: psutil.Process) -> set[int]:
    """The live job workers of the server (children of its fork server, itself a child of the server)."""
    out = set()
    for fork_server in server.children():
        for w in fork_server.children():
            try:
                if w.status() != psutil.STATUS_ZOMBIE:
                    out.add(w.pid)
            except psutil.NoSuchProcess:
                pass
    return out


def _idle_cancels(base: str, n: int, server: psutil.Process) -> tuple[list[float], list[float]]:
    """DELETE of a running FAST job on the otherwise idle server: (answer [s], answer to its worker gone [s]).

    The server is idle, so the one worker that ends after the DELETE is the job's.
    """
    answers, gone = [], []
    with httpx.Client(headers={"origin": base}) as http:
        for _ in range(n):
            job = http.post(base + "/api/fast", json=SLOW_FAST, timeout=30).json()["id"]
            deadline = time.time() + 30
            while http.get(f"{base}/api/fast/{job}", timeout=30).json()["status"] != "running":
                if time.time() > deadline:
                    raise SystemExit("soak: a FAST job never started")
                time.sleep(0.02)
            before = _worker_pids(server)
            t0 = time.perf_counter()
            status = http.delete(f"{base}/api/fast/{job}", timeout=30).json()["status"]
            answers.append(time.perf_counter() - t0)
            if status != "cancelled":
                raise SystemExit(f"soak: a cancelled job reads {status!r}")
            while before <= _worker_pids(server) and time.perf_counter() - t0 < 30:
                time.sleep(0.001)
            gone.append(time.perf_counter() - t0)
            time.sleep(0.3)  # the pool starts the replacement
    return answers, gone


def _http_cancel(http: httpx.Client, base: str) -> float | None:
    """Start a slow FAST job on the server, wait until it runs, DELETE it: the DELETE's answer [s] (None: 429)."""
    r = http.post(base + "/api/fast", json=SLOW_FAST, timeout=60)
    if r.status_code == 429:  # the caps are shared with the soak's clients (one loopback address)
        return None
    job = r.json()["id"]
    deadline = time.time() + 60
    while http.get(f"{base}/api/fast/{job}", timeout=60).json()["status"] == "queued" and time.time() < deadline:
        time.sleep(0.01)
    time.sleep(0.1)  # well into the job
    t0 = time.perf_counter()
    status = http.delete(f"{base}/api/fast/{job}", timeout=60).json()["status"]
    answer = time.perf_counter() - t0
    if status != "cancelled":
        raise SystemExit(f"soak: a cancelled job reads {status!r}")
    return answer


def cancel_probe(seconds: float, base: str, out: Any) -> None:
    """Cancel running FAST jobs for ``seconds``: alternately over HTTP on the server and on a manager of its own.

    Puts ``(http, answers, gone)`` [s] on ``out``: the server's answer to ``DELETE /api/fast/{id}``; how
    long ``JobManager.cancel`` took (the job reads ``cancelled`` when it returns); how long until that
    job's worker process had ended (its memory is the system's again), which a client of the server
    cannot see. Runs in a process of its own, so the soak's client threads do not delay its readings.
    """
    from app.jobs import JobLimits, JobManager, fast_job
    from decart_kin.design import default_design

    deadline = time.time() + seconds
    http_answers: list[float] = []
    answers: list[float] = []
    gone: list[float] = []
    jm = JobManager(limits=JobLimits(workers=1))
    fn = fast_job(default_design(), False, SLOW_FAST["params"])
    try:
        with httpx.Client(headers={"origin": base}) as http:
            while time.time() < deadline:
                answer = _http_cancel(http, base)
                if answer is not None:
                    http_answers.append(answer)
                job = jm.submit("fast", "probe", fn)
                while jm.get(job)["status"] != "running" or not jm.worker_pids():
                    time.sleep(0.005)
                time.sleep(0.1)  # well into the job
                pid = jm.worker_pids()[0]
                t0 = time.perf_counter()
                snap = jm.cancel(job)
                answers.append(time.perf_counter() - t0)
                if snap is None or snap["status"] != "cancelled":
                    raise SystemExit(f"soak: a cancelled probe job reads {snap and snap['status']!r}")
                try:
                    while psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                        time.sleep(0.001)
                except psutil.NoSuchProcess:
                    pass
                gone.append(time.perf_counter() - t0)
                time.sleep(0.3)
    finally:
        jm.shutdown()
        out.put((http_answers, answers, gone))


class CancelProbe:
    """:func:`cancel_probe` in a spawned process; :meth:`result` waits for its figures."""

    def __init__(self, seconds: float, base: str):
        import multiprocessing

        ctx = multiprocessing.get_context("spawn")
        self._out = ctx.Queue()
        self._proc = ctx.Process(target=cancel_probe, args=(seconds, base, self._out))
        self._proc.start()

    def result(self, timeout_s: float) -> tuple[list[float], list[float], list[float]]:
        """``(http, answers, gone)`` [s] once the probe has ended."""
        figures = self._out.get(timeout=timeout_s)
        self._proc.join(10)
        return figures


def _ms(values: list[float], q: float) -> float | None:
    return round(float(np.percentile(values, q)) * 1000, 2) if values else None


def main(argv: list[str] | None = None) -> int:
    """Run the soak; exit status 0 when no 5xx was served, the RSS stayed flat and the server lived."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=30.0, help="soak duration [s] (default 30)")
    ap.add_argument("--clients", type=int, default=8, help="concurrent clients (default 8)")
    ap.add_argument("--rss-bound-mb", type=float, default=60.0,
                    help="largest RSS growth of the server accepted as flat [MiB] (default 60)")
    ap.add_argument("--baseline", type=int, default=50, help="idle IK requests for the baseline (default 50)")
    args = ap.parse_args(argv)
    if not (0 < args.seconds <= 3600 and 1 <= args.clients <= 64):
        print("soak: --seconds in (0, 3600], --clients in [1, 64]", file=sys.stderr)
        return 2
    port = free_port(HOST)
    base = f"http://{HOST}:{port}"
    proc = _start_server(port)
    try:
        warm = Client(base, time.time() + min(5.0, args.seconds), seed=0)  # imports, caches, the fork server
        warm.run()
        base_t = _baseline(base, args.baseline)
        server = psutil.Process(proc.pid)
        idle_answer, idle_gone = _idle_cancels(base, max(1, min(5, args.baseline)), server)
        probe_idle = CancelProbe(4.0, base).result(120)
        load_idle = os.getloadavg()
        rss_start = _rss_mb(proc)
        deadline = time.time() + args.seconds
        clients = [Client(base, deadline, seed=k + 1) for k in range(args.clients)]
        probe = CancelProbe(args.seconds, base)
        t0 = time.time()
        for c in clients:
            c.start()
        time.sleep(min(args.seconds, 15.0))
        load_soak = os.getloadavg()
        for c in clients:
            c.join(args.seconds + 120)
        probe_load = probe.result(120)
        wall = time.time() - t0
        time.sleep(1.0)  # let the last job processes end
        rss_end = _rss_mb(proc)
        alive = proc.poll() is None
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
    records = [r for c in clients for r in c.records]
    lat = np.array([t for _, _, t in records]) * 1000
    statuses = Counter(s for _, s, _ in records)
    kinds = Counter(k for k, _, _ in records)
    cancels = np.array([t for k, s, t in records if k == "fast_cancel" and s == 200]) * 1000
    base_p95 = float(np.percentile(base_t, 95) * 1000)
    ik_p95 = float(np.percentile([t for k, _, t in records if k == "ik"], 95) * 1000) if kinds["ik"] else None
    out = {
        "seconds": round(wall, 1),
        "clients": args.clients,
        "requests": len(records),
        "requests_per_s": round(len(records) / wall, 1),
        "by_kind": dict(kinds),
        "by_status": {str(k): v for k, v in sorted(statuses.items())},
        "errors_5xx": sum(v for k, v in statuses.items() if k >= 500),
        "p50_ms": round(float(np.percentile(lat, 50)), 2),
        "p95_ms": round(float(np.percentile(lat, 95)), 2),
        "ik_p95_ms": None if ik_p95 is None else round(ik_p95, 2),
        "idle_ik_p95_ms": round(base_p95, 2),
        "ratio_ik_p95_loaded_over_idle": None if ik_p95 is None else round(ik_p95 / base_p95, 2),
        "cancels": int(len(cancels)),
        "cancel_p95_ms": round(float(np.percentile(cancels, 95)), 2) if len(cancels) else None,
        "idle_cancel_max_ms": _ms(idle_answer, 100),
        "idle_cancel_p50_ms": _ms(idle_answer, 50),
        "idle_cancel_gone_max_ms": _ms(idle_gone, 100),
        "probe_idle_http_cancel_p95_ms": _ms(probe_idle[0], 95),
        "probe_idle_cancel_p95_ms": _ms(probe_idle[1], 95),
        "probe_idle_gone_p95_ms": _ms(probe_idle[2], 95),
        "probe_load_http_cancel_p95_ms": _ms(probe_load[0], 95),
        "probe_load_http_cancels": len(probe_load[0]),
        "probe_load_cancel_p95_ms": _ms(probe_load[1], 95),
        "probe_load_gone_p95_ms": _ms(probe_load[2], 95),
        "probe_load_cancels": len(probe_load[1]),
        "loadavg_idle_phase": [round(x, 2) for x in load_idle],
        "loadavg_soak": [round(x, 2) for x in load_soak],
        "rss_start_mb": round(rss_start, 1),
        "rss_end_mb": round(rss_end, 1),
        "rss_growth_mb": round(rss_end - rss_start, 1),
        "rss_bound_mb": args.rss_bound_mb,
        "rss_flat": rss_end - rss_start <= args.rss_bound_mb,
        "server_alive": alive,
    }
    print(f"soak: {out['requests']} requests in {out['seconds']} s from {args.clients} clients "
          f"({out['requests_per_s']}/s); statuses {out['by_status']}; p95 {out['p95_ms']} ms "
          f"(IK {out['ik_p95_ms']} ms loaded vs {out['idle_ik_p95_ms']} ms idle); cancel p95 "
          f"{out['cancel_p95_ms']} ms over {out['cancels']} cancels (idle: at most {out['idle_cancel_max_ms']} ms, "
          f"worker gone at most {out['idle_cancel_gone_max_ms']} ms after the DELETE); "
          f"RSS {out['rss_start_mb']} -> "
          f"{out['rss_end_mb']} MiB (bound +{args.rss_bound_mb} MiB)")
    print(f"cancel probe (own process): DELETE answered p95 {out['probe_idle_http_cancel_p95_ms']} ms idle, "
          f"{out['probe_load_http_cancel_p95_ms']} ms under the soak's load ({out['probe_load_http_cancels']} cancels)")
    print(f"cancel in-process (JobManager.cancel answered / its worker gone), p95: idle "
          f"{out['probe_idle_cancel_p95_ms']} / {out['probe_idle_gone_p95_ms']} ms; under the soak's load "
          f"{out['probe_load_cancel_p95_ms']} / {out['probe_load_gone_p95_ms']} ms over {out['probe_load_cancels']} "
          f"cancels (load average {out['loadavg_idle_phase'][0]} idle phase, {out['loadavg_soak'][0]} in the soak)")
    print(json.dumps(out))
    return 0 if out["errors_5xx"] == 0 and out["rss_flat"] and alive else 1


if __name__ == "__main__":
    sys.exit(main())
