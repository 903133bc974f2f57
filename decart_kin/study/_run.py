"""The study coordinator: split the missing points into batches, run them, store every batch as it finishes.

Resuming is by point id (a hash of the base design, the FAST parameters and the point's changes): a
re-run with the same arguments finds the stored rows and computes only the missing points.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..design import Design, default_design, dumps
from ..errors import DecartError, InvalidInput
from ._execute import Backend, LocalPool
from ._space import Space
from .evaluate import LEGS, PointTask, evaluate_batch
from .schedule import LaneScheduler
from .store import ResultStore, schema


class StudyInterrupted(DecartError):
    """Ctrl-C stopped a study; the finished rows are stored. ``summary`` describes them."""

    def __init__(self, summary: StudySummary):
        """Wrap the partial summary."""
        self.summary = summary
        super().__init__(f"interrupted: {summary.stored} of {summary.points} points stored in {summary.results}; "
                         "re-run the same command to compute the rest")


@dataclass(frozen=True)
class StudySummary:
    """What a study did (the ``--json`` object of ``decart study``)."""

    points: int
    computed: int
    reused: int
    invalid: int
    elapsed_s: float
    best: dict[str, Any] | None
    results: str
    stored: int
    backend: str
    workers: int
    trials_per_point: float | None
    extra: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe summary: points, computed, reused, invalid, elapsed_s, best, and the rest."""
        out = {k: getattr(self, k) for k in ("points", "computed", "reused", "invalid", "elapsed_s", "best",
                                             "results", "stored", "backend", "workers", "trials_per_point")}
        out.update(self.extra)
        return _finite(out)


def _finite(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def point_id(base_digest: str, params: Any, changes: Mapping[str, float | str]) -> str:
    """Stable id of a point: base design digest, FAST parameters and the changes (order-free)."""
    payload = json.dumps({"base": base_digest, "params": params.to_dict(), "point": sorted(changes.items())},
                         sort_keys=True, default=str)
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


def best_row(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> dict[str, Any] | None:
    """The valid row with the largest DecARt-S/DecARt ratio (ties: faster DecARt), reduced to its key facts."""
    valid = [r for r in rows if r.get("valid") and r.get("ratio") is not None]
    if not valid:
        return None
    r = max(valid, key=lambda r: (r["ratio"], -r["fast_decart_s"]))
    keys = ("index", "fast_decart_s", "fast_serial_s", "ratio", "leg_mass_kg", "limiting_decart_joint",
            "limiting_serial_kind", "limiting_serial_joint")
    return {"by": "ratio", **{c: r.get(c) for c in columns}, **{k: r.get(k) for k in keys}}


def run_study(space: Space, out_dir: str | Path, base: Design | None = None, params: Any = None,
              backend: Backend | None = None, warm: bool = True, batch_size: int | None = None,
              progress: bool = True, overwrite: bool = False, cancel: Callable[[], bool] | None = None,
              on_rows: Callable[[list[dict[str, Any]], int, int], None] | None = None) -> StudySummary:
    """Run (or resume) a study into ``out_dir``; returns its summary. Ctrl-C raises :class:`StudyInterrupted`.

    Args:
        space: the points.
        out_dir: results directory (``results.parquet`` and transient ``parts/``).
        base: the base design (default: the shipped one).
        params: FastParams (default: the defaults), the same for every point and both legs.
        backend: where to run (default: a local process pool, closed at the end).
        warm: warm-start each FAST search from neighbouring results (same FAST, fewer trials).
        batch_size: points per task (default: about six batches per worker, at most 16 points).
        progress: show a tqdm progress bar (rate, ETA) on stderr.
        overwrite: drop stored rows of other studies in ``out_dir`` instead of refusing.
        cancel: polled between batches (and every 0.2 s while waiting); True stops the study like
            Ctrl-C (:class:`StudyInterrupted`, finished rows stored).
        on_rows: called with (the rows of a finished batch, points stored, points) as they arrive.
    """
    from ..fast import FastParams

    t0 = time.perf_counter()
    base = base if base is not None else default_design()
    params = params if params is not None else FastParams()
    points = space.points()
    ids = [point_id(base.digest(), params, p) for p in points]
    if len(set(ids)) != len(ids):
        raise InvalidInput("the study repeats a point (two grid values are equal after rounding?)")
    meta = {"decart_study": json.dumps({"columns": list(space.columns), "base_digest": base.digest(),
                                        "params": params.to_dict(), "points": len(points)})}
    store = ResultStore(out_dir, schema(metadata=meta))
    stored = store.read_rows(foreign_ok=overwrite)
    for i, p in enumerate(ids):  # a reused row must be the row of its point
        r = stored.get(p)
        if r is not None and (r.get("index") != i or any(r.get(k) != v for k, v in points[i].items())):
            raise InvalidInput(f"{store.results_path}: the stored row of point {i} has index {r.get('index')!r} or "
                               "values that are not the point's; the file was not changed: remove it or use "
                               "another -o directory")
    wanted = set(ids)
    foreign = [p for p in stored if p not in wanted]
    if foreign and not overwrite:
        raise InvalidInput(f"-o {str(out_dir)!r} holds {len(foreign)} result row(s) of another study (other points, "
                           "base design or FAST parameters); use another directory or --overwrite")
    missing = [i for i, p in enumerate(ids) if p not in stored]
    reused = len(points) - len(missing)
    own = backend is None
    backend = backend if backend is not None else LocalPool()
    size = batch_size or max(1, min(16, math.ceil(len(missing) / (6 * backend.workers)) if missing else 1))
    # One contiguous lane of neighbouring points per worker (every second one walked backwards), one
    # batch of a lane in flight: a batch starts with the rows before it finished, so its warm starts
    # stay local (see schedule.py).
    lanes = LaneScheduler(missing, backend.workers, size, row=space.row_length)
    base_toml = dumps(base)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(points), initial=reused, unit="pt", desc="study", dynamic_ncols=True, leave=True)
    computed = 0
    pending: dict[Any, int] = {}  # future -> its lane

    refs = space.neighbours

    def known_for(tasks: list[PointTask]) -> dict[int, dict[str, float | None]]:
        out = {}
        for t in tasks:
            for j in t.refs:
                if j >= 0 and ids[j] in stored:
                    out[j] = {p: stored[ids[j]].get(f"fast_{p}_s") for p, _ in LEGS}
        return out

    def submit() -> None:
        for lane, idx in lanes.take():
            back = lanes.reverse(lane)
            tasks = [PointTask(i, ids[i], points[i], refs(i, back)) for i in idx]
            fut = backend.submit(evaluate_batch, base_toml, params, tasks, warm, known_for(tasks) if warm else None)
            pending[fut] = lane

    try:
        submit()
        while pending:
            if cancel is not None:
                done: set[Any] = set()
                while not done:
                    if cancel():
                        raise KeyboardInterrupt
                    done, _ = backend.wait_first(pending, timeout_s=0.2)
            else:
                done, _ = backend.wait_first(pending)
            finished = []
            for fut in done:
                lanes.done(pending.pop(fut))
                rows = fut.result()
                for r in rows:
                    stored[r["point_id"]] = r
                finished.append(rows)
            submit()  # the next batches go out first: a worker never waits for the coordinator's disk
            for rows in finished:
                store.write_part(rows)
                computed += len(rows)
                if bar is not None:
                    bar.update(len(rows))
                if on_rows is not None:
                    on_rows(rows, reused + computed, len(points))
    except KeyboardInterrupt:
        for fut in pending:
            fut.cancel()
        summary = _summary(space, ids, stored, store, store.compact(ids, stored), computed, reused, t0, backend)
        if own:
            backend.close()
        if bar is not None:
            bar.close()
        raise StudyInterrupted(summary) from None
    finally:
        if bar is not None:
            bar.close()
    if own:
        backend.close()
    n = store.compact(ids, stored)
    return _summary(space, ids, stored, store, n, computed, reused, t0, backend)


def _summary(space: Space, ids: Sequence[str], stored: Mapping[str, Mapping[str, Any]], store: ResultStore,
             n_stored: int, computed: int, reused: int, t0: float, backend: Backend) -> StudySummary:
    rows = [stored[p] for p in ids if p in stored]
    trials = [r.get("trials_decart", 0) + r.get("trials_serial", 0) for r in rows if r.get("valid")]
    return StudySummary(
        points=len(ids), computed=computed, reused=reused, invalid=sum(1 for r in rows if not r.get("valid")),
        elapsed_s=round(time.perf_counter() - t0, 3), best=best_row(rows, space.columns),
        results=str(store.results_path), stored=n_stored, backend=backend.kind, workers=backend.workers,
        trials_per_point=(sum(trials) / len(trials)) if trials else None,
    )
