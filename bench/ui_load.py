"""Time to a visible leg: from navigation to the first frame with the leg drawn, in headless chromium.

Starts ``decart serve`` on free loopback ports, then loads the explorer ``--runs``
times (default 5), each in a fresh browser profile (no cache), at 1280×720. After
``page.goto`` it screenshots the page every ~0.05 s; the leg counts as drawn when
at least ``--dark-pixels`` pixels of the scene area (left of the control panel,
below the notices) are dark (every channel < 70: the leg's motor housings and
links; background and grid are light). The figure is the median of the runs, from
just before navigation to the end of the first screenshot that shows the leg (a
screenshot waits for a frame, 0.05–0.5 s here: that is the resolution).

Baseline, in the same run, loads interleaved with the others: with
``--baseline-rev REV`` the explorer of that git revision (checked out into a temp
worktree, served beside this one; its page is the bare viser port, as it was),
else this server's bare viser port (viser's stock client, same scene; browsers refuse that port, so the
baseline's chromium is started with ``--explicitly-allowed-ports`` for it). Last line: one JSON object.

    python bench/ui_load.py [--runs 5] [--baseline-rev 7f73af9]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from _net import free_port  # bench/_net.py (this script's directory is on sys.path)

REPO = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1280, "height": 720}
SCENE_AREA = (slice(160, None), slice(0, 860))  #: rows, columns of the screenshot left of the control panel



def dark_pixels(png: bytes) -> int:
    """Dark pixels (every channel < 70) in the scene area of a screenshot."""
    from PIL import Image

    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))[SCENE_AREA]
    return int(np.count_nonzero(np.all(a < 70, axis=-1)))


@contextlib.contextmanager
def serve(root: Path, old: bool = False) -> Iterator[dict]:
    """``decart serve`` of the checkout at ``root`` on a free port; yields its health (with ``base``).

    This tree picks viser's port itself (one browsers refuse); an ``old`` tree gets a free ordinary one.
    """
    port = free_port()
    env = dict(os.environ, PYTHONPATH=str(root))
    viser = ["--viser-port", str(free_port())] if old else []
    proc = subprocess.Popen([sys.executable, "-m", "decart_kin.cli", "serve", "--host", "127.0.0.1", "--port",
                             str(port), *viser], cwd=root, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + 90
        while True:
            try:
                with urllib.request.urlopen(base + "/api/health", timeout=5) as r:
                    health = json.loads(r.read())
                break
            except OSError:
                if proc.poll() is not None or time.time() > deadline:
                    raise RuntimeError(f"decart serve ({root}) did not start") from None
                time.sleep(0.2)
        yield health | {"base": base}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


@contextlib.contextmanager
def checkout(rev: str) -> Iterator[Path]:
    """A temporary detached worktree of ``rev`` (removed afterwards)."""
    tmp = Path(tempfile.mkdtemp(prefix="decart-baseline-")) / "repo"
    subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tmp), rev], cwd=REPO, check=True)
    try:
        yield tmp
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(tmp)], cwd=REPO, check=False)


def time_to_leg(p, url: str, dark: int, timeout_s: float, allow_port: int | None = None) -> float:
    """Seconds from navigation to the first screenshot with ``dark`` dark scene pixels (a fresh profile).

    ``allow_port``: a browser-refused port this chromium may open (the bare viser port of this tree).
    """
    args = ARGS + ([f"--explicitly-allowed-ports={allow_port}"] if allow_port else [])
    with tempfile.TemporaryDirectory() as prof:
        ctx = p.chromium.launch_persistent_context(prof, executable_path=CHROMIUM, headless=True, args=args,
                                                   viewport=VIEWPORT)
        try:
            page = ctx.new_page()
            t0 = time.perf_counter()
            page.goto(url, wait_until="commit")
            while True:
                try:
                    png = page.screenshot()
                except Exception:  # "unable to capture" while the page is still busy loading: try again
                    png = None
                if png is not None and dark_pixels(png) >= dark:
                    return time.perf_counter() - t0
                if time.perf_counter() - t0 > timeout_s:
                    raise RuntimeError(f"no leg drawn within {timeout_s} s at {url}")
                time.sleep(0.05)
        finally:
            ctx.close()


def main() -> int:
    """Run the benchmark; print the figures and one JSON line."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="fresh loads per page (default 5)")
    ap.add_argument("--baseline-rev", default=None, help="git revision whose explorer is the baseline")
    ap.add_argument("--dark-pixels", type=int, default=1500, help="dark scene pixels that mean 'the leg is drawn'")
    ap.add_argument("--timeout", type=float, default=180.0, help="give up on a load after this many seconds")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    with contextlib.ExitStack() as stack:
        now = stack.enter_context(serve(REPO))
        pages = {"explorer": now["base"] + "/viser/"}
        allow: int | None = None
        if args.baseline_rev:
            old = stack.enter_context(serve(stack.enter_context(checkout(args.baseline_rev)), old=True))
            pages["baseline"] = f"http://127.0.0.1:{old['viser_port']}/"
        else:
            allow = now["viser_port"]
            pages["baseline"] = f"http://127.0.0.1:{allow}/"
        times: dict[str, list[float]] = {k: [] for k in pages}
        with sync_playwright() as p:
            for _ in range(args.runs):  # interleaved, so a busy moment hits both pages alike
                for k, url in pages.items():
                    times[k].append(time_to_leg(p, url, args.dark_pixels, args.timeout,
                                                allow if k == "baseline" else None))
    med = {k: statistics.median(v) for k, v in times.items()}
    what = f"explorer of {args.baseline_rev}" if args.baseline_rev else "this server's bare viser port"
    out = {
        "benchmark": "ui_load",
        "what": "navigation -> first frame with the leg drawn, headless chromium (SwiftShader), fresh profile",
        "runs": args.runs,
        "median_s": round(med["explorer"], 3),
        "all_s": [round(t, 3) for t in times["explorer"]],
        "baseline": what,
        "baseline_median_s": round(med["baseline"], 3),
        "baseline_all_s": [round(t, 3) for t in times["baseline"]],
        "ratio_baseline_over_explorer": round(med["baseline"] / med["explorer"], 2),
    }
    print(f"/viser/ (the app page): median {med['explorer']:.2f} s over {args.runs} fresh loads "
          f"({', '.join(f'{t:.2f}' for t in times['explorer'])})")
    print(f"baseline ({what}): median {med['baseline']:.2f} s "
          f"({', '.join(f'{t:.2f}' for t in times['baseline'])}); ratio {out['ratio_baseline_over_explorer']:.2f}x")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
