"""Worker side of a study: turn a point into a design, compute FAST of DecARt and DecARt-S, return one row.

Runs in the worker processes (local pool or Dask). Each worker parses the base design once per study
(:func:`_base`) and reuses the FAST models, which :mod:`decart_kin.fast` caches per design digest.
Warm starts: each leg's FAST search is still handed a prediction made from the point's grid neighbours'
FAST (:func:`predict`; rows of the same batch or results the coordinator passes), else the worker's
previous result; since FAST has no start point (docs/fast.md "Definition") the hint changes neither
FAST nor the trials, so warm and cold studies give identical rows.
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..actuators import load_catalogue
from ..conventions import MOTORS
from ..design import FIELDS, Design, from_dict, loads, to_dict
from ..errors import DecartError

#: The two legs of every point: (column prefix, serial flag).
LEGS = (("decart", False), ("serial", True))
#: Per worker process: the last FAST per leg (warm start across batches).
_LAST: dict[str, float] = {}


@dataclass(frozen=True)
class PointTask:
    """One point to compute.

    Attributes:
        index: position in the study. point_id: its id. changes: its changes to the base design.
        refs: indices of its warm-start neighbours (``left``, ``up``, ``diag``, ``left2``, ``up2``, ``diag2``;
            -1 for none; see :meth:`decart_kin.study.Space.neighbours`).
    """

    index: int
    point_id: str
    changes: Mapping[str, float | str]
    refs: tuple[int, ...] = (-1, -1, -1, -1, -1, -1)


@functools.cache
def single_threaded_blas() -> tuple[tuple[str, int], ...]:
    """Limit this worker process's BLAS and OpenMP thread pools to one thread (once per process).

    numpy and scipy each bring an OpenBLAS with one thread per core; a study runs one worker per
    core, so those extra threads only compete with the other workers for the same cores (the FAST
    QPs are far too small to gain from threaded BLAS). Returns (library, threads) of every pool after.
    """
    from threadpoolctl import threadpool_info, threadpool_limits

    threadpool_limits(limits=1)
    return tuple((str(i["internal_api"]), int(i["num_threads"])) for i in threadpool_info())


@functools.lru_cache(maxsize=4)
def _base(text: str) -> Design:
    return loads(text, source="study base design")


def apply_changes(base: Design, changes: Mapping[str, float | str]) -> Design:
    """The design with ``changes`` applied: flat keys to numbers, motors to catalogue actuator names.

    A motor named by an actuator becomes ``actuator = NAME`` in the design: torque, speed and mass from
    the catalogue (the mass is added to the link the motor sits on). When the catalogue has no public
    mass for it, the base design's motor mass is kept (0 for the shipped design: its link masses
    already include G1-class motors). Raises InvalidDesign/InvalidInput.
    """
    numbers = {k: float(v) for k, v in changes.items() if k not in MOTORS}
    design = base.with_values(numbers) if numbers else base
    actuators = {k: str(v) for k, v in changes.items() if k in MOTORS}
    if not actuators:
        return design
    cat = load_catalogue()
    data = to_dict(design)
    for motor, name in actuators.items():
        table: dict[str, Any] = {"actuator": name}
        if cat[name].mass_kg is None:
            table["mass"] = design.motors[motor].mass
        data["motors"][motor] = table
    return from_dict(data, source="changes")


def leg_mass_kg(design: Design) -> float:
    """Total mass of the leg [kg]: links and the motors' own masses (:attr:`Design.leg_mass_kg`)."""
    return design.leg_mass_kg


def predict(left: float | None, up: float | None, diag: float | None, left2: float | None) -> float | None:
    """Warm-start guess of a point's FAST [s] from its neighbours' (None when none is known).

    ``left`` is the previous point along the fastest grid axis, ``up`` the one a step back along the
    next axis, ``diag`` the one back along both, ``left2`` two steps back along the fastest axis. The
    plane through left, up and diag is the first choice; then a line through left2 and left; then
    any single neighbour.
    """
    guess: float | None
    if left is not None and up is not None and diag is not None:
        guess = left + up - diag
    elif left is not None and left2 is not None:
        guess = 2 * left - left2
    else:
        guess = left if left is not None else up
    if guess is None:
        return None
    fallback = left if left is not None else up
    return guess if guess > 0 else fallback


def evaluate_point(base: Design, task: PointTask, params: Any, hints: Mapping[str, float | None]) -> dict[str, Any]:
    """One study row for ``task`` (invalid designs and FAST errors are rows with ``valid`` False and a reason)."""
    from ..fast import fast_for_design

    t0, c0 = time.perf_counter(), time.process_time()
    row: dict[str, Any] = {"index": task.index, "point_id": task.point_id, "valid": False, "reason": ""}
    row.update({k: v for k, v in task.changes.items()})
    try:
        design = apply_changes(base, task.changes)
    except DecartError as exc:
        row["reason"] = f"design: {exc}"
        row["elapsed_s"], row["cpu_s"] = time.perf_counter() - t0, time.process_time() - c0
        return row
    row.update({f.key: design.get(f.key) for f in FIELDS if design.rods is not None or not f.key.startswith("rods.")})
    row["leg_mass_kg"] = leg_mass_kg(design)
    try:
        for prefix, serial in LEGS:
            res = fast_for_design(design, serial=serial, params=params, hint_s=hints.get(prefix))
            row[f"fast_{prefix}_s"] = res.fast_s
            row[f"status_{prefix}"] = res.status
            row[f"limiting_{prefix}_kind"] = res.limiting.kind
            row[f"limiting_{prefix}_joint"] = res.limiting.joint
            row[f"trials_{prefix}"] = len(res.trials)
            row[f"walking_velocity_{prefix}_mps"] = res.walking_velocity_mps
            row["swing_length_m"] = res.swing_length_m
    except DecartError as exc:
        row["reason"] = f"FAST: {exc}"
        row["elapsed_s"], row["cpu_s"] = time.perf_counter() - t0, time.process_time() - c0
        return row
    fd, fs = row["fast_decart_s"], row["fast_serial_s"]
    row["ratio"] = fs / fd if fd and fs else None
    row["valid"] = True
    row["elapsed_s"], row["cpu_s"] = time.perf_counter() - t0, time.process_time() - c0
    return row


def evaluate_batch(base_toml: str, params: Any, tasks: Sequence[PointTask], warm: bool,
                   known: Mapping[int, Mapping[str, float | None]] | None = None) -> list[dict[str, Any]]:
    """Rows of consecutive points, computed in order on one worker.

    With ``warm`` each FAST search starts from :func:`predict` of the point's neighbours (rows of this
    batch, else ``known``: index -> {leg prefix: FAST}) or, lacking any, from this worker's last result.
    """
    single_threaded_blas()
    base = _base(base_toml)
    done: dict[int, dict[str, float | None]] = {}
    rows = []
    for task in tasks:
        hints: dict[str, float | None] = {}
        if warm:
            for prefix, _ in LEGS:
                def at(i: int, prefix: str = prefix) -> float | None:
                    src = done.get(i) if i in done else (known or {}).get(i)
                    return None if src is None or i < 0 else src.get(prefix)

                left, up, diag, left2, up2, diag2 = (at(i) for i in task.refs)
                if up is None:  # the row above may still be running on another worker: two rows back
                    up, diag = up2, diag2
                h = predict(left, up, diag, left2)
                hints[prefix] = h if h is not None else _LAST.get(prefix)
        row = evaluate_point(base, task, params, hints)
        row["worker"] = f"{os.uname().nodename}:{os.getpid()}"
        done[task.index] = {p: row.get(f"fast_{p}_s") for p, _ in LEGS}
        for prefix, _ in LEGS:
            f = row.get(f"fast_{prefix}_s")
            if f is not None:
                _LAST[prefix] = f
        rows.append(row)
    return rows


def worker_peak_rss_mb() -> float:
    """Peak resident memory of this worker process [MB] (ru_maxrss)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
