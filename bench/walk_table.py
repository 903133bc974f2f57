"""The walking table: max flat speed, max speed on +-5 cm rough ground, sagittal and lateral push thresholds.

For DecARt, DecARt-S (the default design and its serial twin) and the Unitree G1 (../shared/peers/g1), all
under the same controller (decart_kin.walk), each figure found by ``decart walk --find``'s search
(decart_kin.walk.search: bisection at the stated resolution, fresh seeded trials, success = no fall and
the commanded speed tracked within the stated tolerance), beside the FAST theoretical walking velocity
L/FAST (decart_kin.fast, default FastParams) and the design authors' figures for DecARt (2.2 m/s flat,
0.8 m/s over 5 cm rough terrain, 95 N sagittal and 50 N lateral for 200 ms).

Writes ``docs/walk_table.json`` (every search with its bracket and trials; no wall-clock figures, so the
file regenerates byte-identically where the simulation does), the table between the ``walk-table``
markers of ``docs/walk.md`` and of ``README.md``, and prints each search's wall time (the issue asks
for a max-speed search in <= 5 min on 2 workers) against the baseline of one trial's wall time.
Re-running with ``--robots``/``--searches`` replaces only those rows' searches in the JSON. To run on a
committed state while others edit the tree: ``git archive HEAD | tar -x -C SNAP`` and run SNAP's copy with
``PYTHONPATH=SNAP WALK_TABLE_COMMIT=$(git rev-parse --short HEAD)``.

Usage: python bench/walk_table.py [--robots decart,decart_s,g1] [--searches flat,rough,sagittal,lateral]
                                  [--workers 2] [--seed 0] [--out docs] [--readme README.md] [--trial-s S]
                                  [--merge OTHER/walk_table.json ...]

``--searches ''`` runs nothing (the tables are written from the JSON, with any ``--merge`` files).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path
from typing import Any

from decart_kin.walk.config import RobotRef, Terrain
from decart_kin.walk.search import SearchSpec, find, stop_now

REPO = Path(__file__).resolve().parents[1]
ROBOTS = ("decart", "decart_s", "g1")
LABELS = {"decart": "DecARt", "decart_s": "DecARt-S", "g1": "G1"}
#: name -> (column title, the search's spec without seed)
SEARCHES: dict[str, tuple[str, dict[str, Any]]] = {
    "flat": ("max speed, flat [m/s]", {"kind": "max-speed"}),
    "rough": ("max speed, +-5 cm rough [m/s]", {"kind": "max-speed", "terrain": Terrain("rough", 0.05)}),
    "sagittal": ("sagittal push, 200 ms at 0.5 m/s [N]", {"kind": "max-push", "direction": "sagittal"}),
    "lateral": ("lateral push, 200 ms at 0.5 m/s [N]", {"kind": "max-push", "direction": "lateral"}),
}
#: The design authors' figures for DecARt (the walking issue): speeds [m/s] and pushes for 200 ms [N].
AUTHORS = {"flat": 2.2, "rough": 0.8, "sagittal": 95.0, "lateral": 50.0}
#: Wall-clock figures left out of the committed JSON (they differ run to run).
WALL_KEYS = ("wall_s", "cpu_s", "real_time_factor", "elapsed_s")
BEGIN, END = "<!-- walk-table:begin -->", "<!-- walk-table:end -->"


def l_over_fast() -> dict[str, dict[str, Any]]:
    """FAST's theoretical walking velocity L/FAST [m/s] of each robot's leg (default FastParams), as docs/fast.md."""
    from decart_kin.design import default_design
    from decart_kin.fast import FastParams, fast_for_design, fast_for_leg
    from decart_kin.fast.leg import leg_from_urdf
    from decart_kin.fast.peers import PEERS, peer_path

    out: dict[str, dict[str, Any]] = {}
    d = default_design()
    for name, serial in (("decart", False), ("decart_s", True)):
        r = fast_for_design(d, serial=serial)
        out[name] = {"fast_s": r.fast_s, "swing_length_m": round(r.swing_length_m, 4),
                     "l_over_fast_mps": None if r.walking_velocity_mps is None else round(r.walking_velocity_mps, 3)}
    s, p = PEERS["G1"], peer_path("G1")
    if p is not None:
        r = fast_for_leg(leg_from_urdf(p, s.foot_frame, s.hip_pitch_joint, s.leg_joints, s.knee_joint), FastParams())
        out["g1"] = {"fast_s": r.fast_s, "swing_length_m": round(r.swing_length_m, 4),
                     "l_over_fast_mps": None if r.walking_velocity_mps is None else round(r.walking_velocity_mps, 3)}
    return out


def code_state() -> dict[str, Any]:
    """Which controller and models ran: a digest of decart_kin/walk and decart_kin/biped as on disk, and git's view."""
    import hashlib
    import subprocess

    h = hashlib.sha256()
    files = sorted([*(REPO / "decart_kin" / "walk").glob("*.py"), *(REPO / "decart_kin" / "biped").glob("*.py")])
    for f in files:
        h.update(f.relative_to(REPO).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "decart_kin/walk", "decart_kin/biped"], cwd=REPO,
                               capture_output=True, text=True, check=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):  # an exported tree (git archive): its commit from the environment
        head, dirty = os.environ.get("WALK_TABLE_COMMIT", ""), []
    return {"sources_sha256": h.hexdigest()[:16], "git_head": head,
            "uncommitted": sorted(line[3:] for line in dirty if line.strip())}


def _strip(obj: Any) -> Any:
    """``obj`` without wall-clock figures, floats at 6 significant digits (the same on every platform)."""
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k not in WALL_KEYS}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    if isinstance(obj, float):
        return float(f"{obj:.6g}") if math.isfinite(obj) else None
    return obj


def _cell(search: dict[str, Any] | None, decimals: int) -> str:
    if search is None:
        return "not run"
    key = "max_speed_mps" if search["find"] == "max-speed" else "max_push_n"
    v = search[key]
    lo = search["search_range"][0]
    if v is None:
        return f"none (fails at {lo:.{decimals}f})"
    text = f"{v:.{decimals}f}"
    if search["bracket"][1] is None:
        return f">= {text} (range top)"
    return text


def table_markdown(data: dict[str, Any]) -> str:
    """The table (markdown) of ``data`` (the JSON this bench writes)."""
    heads = [SEARCHES[k][0] for k in SEARCHES]
    lines = ["| robot | " + " | ".join(heads) + " | L/FAST [m/s] |", "|---" * (len(heads) + 2) + "|"]
    for name in ROBOTS:
        row = data["robots"].get(name)
        if row is None:
            continue
        cells = [_cell(row["searches"].get(k), 2 if k in ("flat", "rough") else 0) for k in SEARCHES]
        lf = data.get("l_over_fast", {}).get(name, {}).get("l_over_fast_mps")
        lines.append(f"| {LABELS[name]} | " + " | ".join(cells) + f" | {'-' if lf is None else f'{lf:.2f}'} |")
    lines.append("| DecARt, the authors | " + " | ".join(
        f"{AUTHORS[k]:.1f}" if k in ("flat", "rough") else f"{AUTHORS[k]:.0f}" for k in SEARCHES) + " | - |")
    spec = data.get("spec", {})
    lines += ["", f"Searches: bisection over {spec.get('speed_grid', '')} and {spec.get('push_grid', '')}; "
              f"{spec.get('criterion', '')}; seed {data.get('seed', 0)} (the rough field and every trial). "
              "Generated by `python bench/walk_table.py` (docs/walk_table.json holds every trial)"
              + (f" with the controller and models of commit {code['git_head']}"
                 + (f" plus uncommitted changes to {', '.join(code['uncommitted'])}" if code.get("uncommitted") else "")
                 + f" (sources sha256 {code['sources_sha256']})" if (code := data.get("code")) else "") + ".", ""]
    lines += ["| robot | search | found | bracket (pass, fail) | trials | limited by | peak motor at the found value |",
              "|---|---|---|---|---|---|---|"]
    for name in ROBOTS:
        row = data["robots"].get(name)
        if row is None:
            continue
        for k in SEARCHES:
            s = row["searches"].get(k)
            if s is None:
                continue
            key = "max_speed_mps" if s["find"] == "max-speed" else "max_push_n"
            found = s[key]
            at = next((t for t in s["trials"] if found is not None and t["value"] == found), None)
            peak = "-" if at is None or at["peak_motor"] is None else \
                f"{at['peak_motor']} {at['peak_torque_ratio']:.2f} of its limit"
            lo, hi = ("-" if b is None else f"{b:g}" for b in s["bracket"])
            shown = "none" if found is None else f"{found:g} {s['unit']}"
            lines.append(f"| {LABELS[name]} | {k} | {shown} | "
                         f"{lo}, {hi} | {len(s['trials'])} | {s['limited_by']} | {peak} |")
    return "\n".join(lines) + "\n"


def splice(path: Path, block: str) -> bool:
    """Put ``block`` between the markers of ``path`` (False when the file has no markers)."""
    if not path.is_file():
        return False
    text = path.read_text(encoding="utf-8")
    if BEGIN not in text or END not in text:
        return False
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(f"{head}{BEGIN}\n{block}{END}{tail}", encoding="utf-8")
    return True


def main(argv: list[str] | None = None) -> int:
    """Run the searches, write the JSON and the tables, print the timings."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--searches", default=",".join(SEARCHES))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(REPO / "docs"))
    ap.add_argument("--readme", default=str(REPO / "README.md"))
    ap.add_argument("--merge", metavar="JSON", action="append", default=[],
                    help="merge the searches of another run's walk_table.json (e.g. one run per column on the same "
                         "code) into this one's before writing the tables")
    ap.add_argument("--trial-s", type=float, default=None,
                    help="every trial's length [s] (smoke runs; the table's figures use the searches' defaults)")
    args = ap.parse_args(argv)
    robots = [r for r in args.robots.split(",") if r]
    searches = [s for s in args.searches.split(",") if s]
    for r in robots:
        if r not in ROBOTS:
            ap.error(f"--robots: {r!r}; expected some of {', '.join(ROBOTS)}")
    for s in searches:
        if s not in SEARCHES:
            ap.error(f"--searches: {s!r}; expected some of {', '.join(SEARCHES)}")
    out = Path(args.out)
    json_path = out / "walk_table.json"
    data: dict[str, Any] = json.loads(json_path.read_text()) if json_path.is_file() else {"robots": {}}
    if data.get("seed", args.seed) != args.seed:
        data = {"robots": {}}
    data["seed"] = args.seed
    speed_spec = SearchSpec(kind="max-speed", trial_s=args.trial_s)
    push_spec = SearchSpec(kind="max-push", trial_s=args.trial_s)
    data["spec"] = {
        "speed_grid": f"{speed_spec.grid()[0]:g} to {speed_spec.grid()[-1]:g} m/s in steps of "
                      f"{speed_spec.defaults.resolution:g} m/s",
        "push_grid": f"{push_spec.grid()[0]:g} to {push_spec.grid()[-1]:g} N in steps of "
                     f"{push_spec.defaults.resolution:g} N (push at {push_spec.push_at_s:g} s for "
                     f"{push_spec.push_s * 1000:g} ms, walking at {push_spec.speed_mps:g} m/s)",
        "criterion": speed_spec.criterion()}
    if searches:
        code = code_state()
        if data.get("code") not in (None, code):
            print(f"{json_path}: its searches ran on other code ({data['code']}); starting afresh")
            data = {"robots": {}, "seed": args.seed, "spec": data["spec"]}
        data["code"] = code
        print(f"code: {json.dumps(code)}")
    if searches or "l_over_fast" not in data:
        t0 = time.perf_counter()
        data["l_over_fast"] = l_over_fast()
        print(f"L/FAST: {json.dumps(data['l_over_fast'])} ({time.perf_counter() - t0:.1f} s)")

    from decart_kin.study.execute import LocalPool

    timings: list[tuple[str, str, float, int, float]] = []
    backend = LocalPool(args.workers) if searches else None
    try:
        for key in searches:  # one search for every robot before the next search: the table fills by columns
            for name in robots:
                ref = RobotRef(name=name)
                row = data["robots"].setdefault(name, {"searches": {}})
                spec = SearchSpec(seed=args.seed, trial_s=args.trial_s, **SEARCHES[key][1])
                res = find(ref, spec, backend=backend, bar=True)
                js = res.to_json()
                row["searches"][key] = _strip(js)
                trial_wall = max((t["wall_s"] for t in js["trials"]), default=0.0)
                cpu = sum(t.get("cpu_s", 0.0) for t in js["trials"])
                timings.append((name, key, res.elapsed_s, len(res.trials), trial_wall))
                found = js.get("max_speed_mps", js.get("max_push_n"))
                print(f"{LABELS[name]:8s} {key:8s} found {found} {res.unit} in {res.elapsed_s:.1f} s wall "
                      f"({len(res.trials)} trials on {args.workers} workers, {cpu:.0f} s CPU in all; longest trial "
                      f"{trial_wall:.1f} s; "
                      f"limited by: {res.limited_by})", flush=True)
                out.mkdir(parents=True, exist_ok=True)
                json_path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    except KeyboardInterrupt:
        if backend is not None:
            stop_now(backend)  # the running trials end now; the searches finished so far are in the JSON
        raise
    finally:
        if backend is not None:
            backend.close()
    for other_path in args.merge:
        other = json.loads(Path(other_path).read_text())
        if other.get("code") != data.get("code") or other.get("seed") != data.get("seed"):
            raise SystemExit(f"--merge {other_path}: another code state or seed ({other.get('code')}, "
                             f"seed {other.get('seed')}); the table compares one controller")
        for name, row in other.get("robots", {}).items():
            data["robots"].setdefault(name, {"searches": {}})["searches"].update(row["searches"])
        json_path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    block = table_markdown(data)
    for p in (out / "walk.md", Path(args.readme)):
        print(f"{p}: {'table written' if splice(p, block) else 'no walk-table markers, left alone'}")
    print(block)
    summary = [{"robot": n, "search": k, "wall_s": round(w, 1), "trials": c, "longest_trial_wall_s": round(t, 1),
                "ratio_to_longest_trial": round(w / t, 2) if t > 0 else None} for n, k, w, c, t in timings]
    print(json.dumps({"workers": args.workers, "searches": summary}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
