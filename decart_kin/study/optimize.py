"""``decart optimize``: Optuna over design keys and catalogue actuators, trials evaluated in parallel (ask-and-tell).

Objectives (:data:`Objective`):

* ``pareto`` (default): minimise FAST of DecARt and the leg mass together (multi-objective TPE).
* ``fast``: minimise FAST of DecARt alone, optionally under budgets: ``max_mass_kg`` (leg mass) and
  ``max_torque_nm`` (leg-pitch + leg-length motor peak torque, the two motors of the swing). Budgets are
  Optuna constraints (``constraints_func``), so infeasible trials are kept but never best.

Every evaluated point is a study row (Parquet, ``DIR/results.parquet``), and the Optuna study lives in
``DIR/optuna.db`` (SQLite). Re-running the same command continues: trials a killed run left RUNNING
are told from their stored row when it exists, otherwise failed and their parameters re-enqueued.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from ..actuators import load_catalogue
from ..conventions import MOTORS
from ..design import Design, default_design, dumps
from ..errors import InvalidInput
from ._execute import Backend, LocalPool
from ._run import point_id
from ._space import MAX_SEED, parse_sample
from .evaluate import PointTask, evaluate_batch
from .store import ResultStore, schema

Objective = Literal["pareto", "fast"]
STUDY_NAME = "decart_optimize"
STORAGE = "optuna.db"
#: Most trials of one optimisation.
MAX_TRIALS = 10_000


@dataclass(frozen=True)
class SearchSpace:
    """Float keys ``KEY=LO:HI`` and categorical motors ``MOTOR=a,b,c`` (catalogue actuators)."""

    floats: Mapping[str, tuple[float, float]]
    motors: Mapping[str, tuple[str, ...]]

    def distributions(self) -> dict[str, Any]:
        """Optuna distributions by parameter name."""
        import optuna

        out: dict[str, Any] = {k: optuna.distributions.FloatDistribution(lo, hi) for k, (lo, hi) in self.floats.items()}
        out.update({m: optuna.distributions.CategoricalDistribution(list(v)) for m, v in self.motors.items()})
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON form (stored with the Optuna study to check a resume uses the same space)."""
        return {"floats": {k: list(v) for k, v in self.floats.items()}, "motors": {k: list(v) for k, v in
                                                                                   self.motors.items()}}


def parse_space(items: Sequence[str]) -> SearchSpace:
    """``--space`` strings: ``KEY=LO:HI`` (a design key) or ``MOTOR=a,b,...`` (catalogue actuators)."""
    floats: dict[str, tuple[float, float]] = {}
    motors: dict[str, tuple[str, ...]] = {}
    if not items:
        raise InvalidInput("--space: give at least one KEY=LO:HI or MOTOR=NAME,NAME,...")
    cat = load_catalogue()
    for text in items:
        key, sep, rest = text.partition("=")
        key = key.strip()
        if key in MOTORS and sep:
            names = tuple(n.strip() for n in rest.split(",") if n.strip())
            if not names:
                raise InvalidInput(f"--space {key}: no actuator names; valid names: {', '.join(cat)}")
            for n in names:
                cat[n]
            motors[key] = names
            continue
        r = parse_sample(text.replace("--sample", "--space"))
        if r.lo == r.hi:
            raise InvalidInput(f"--space {key}: LO = HI = {r.lo:g}; a search range needs LO < HI")
        floats[r.key] = (r.lo, r.hi)
    for k in floats:
        if k.split(".", 1)[0] in motors:
            raise InvalidInput(f"--space {k} and --space {k.split('.', 1)[0]}=...: choose one")
    if len(floats) + len(motors) != len(items):
        raise InvalidInput("--space names a key twice")
    return SearchSpace(floats, motors)


@dataclass(frozen=True)
class OptimizeSummary:
    """What an optimisation did (the ``--json`` object of ``decart optimize``)."""

    trials: int
    complete: int
    failed: int
    computed: int
    reused: int
    elapsed_s: float
    objective: str
    best: list[dict[str, Any]]
    results: str
    storage: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe summary."""
        out = dict(self.__dict__)
        return json.loads(json.dumps(out, default=str).replace("NaN", "null"))


def _values(row: Mapping[str, Any], objective: Objective) -> list[float] | None:
    if not row.get("valid") or row.get("fast_decart_s") is None:
        return None
    return [row["fast_decart_s"], row["leg_mass_kg"]] if objective == "pareto" else [row["fast_decart_s"]]


def _constraints(row: Mapping[str, Any], max_mass: float | None, max_torque: float | None) -> list[float]:
    c = []
    if max_mass is not None:
        c.append(float(row.get("leg_mass_kg") or math.inf) - max_mass)
    if max_torque is not None:
        t = (row.get("leg_pitch_motor.effort") or math.inf) + (row.get("leg_length_motor.effort") or math.inf)
        c.append(float(t) - max_torque)
    return c


def _constraint_values(trial: Any) -> list[float]:
    """The constraint values Optuna stored for a trial (``Trial.set_constraint``; empty without budgets)."""
    return [float(v) for v in trial.constraints.values()]


_SQLITE_MAGIC = b"SQLite format 3\x00"


def check_storage(path: Path) -> Path:
    """The absolute path of ``DIR/optuna.db`` when it is absent, empty or an SQLite database; InvalidInput otherwise."""
    if path.is_symlink() or (path.exists() and not path.is_file()):
        raise InvalidInput(f"{path}: not a regular file; remove it or use another -o directory")
    if path.exists():
        try:
            with open(path, "rb") as fh:
                head = fh.read(len(_SQLITE_MAGIC))
        except OSError as exc:
            raise InvalidInput(f"{path}: cannot read ({exc.strerror or exc}); use another -o directory") from None
        if head and head != _SQLITE_MAGIC:
            raise InvalidInput(f"{path}: not an SQLite database (an Optuna study written by `decart optimize`); "
                               "the file was not changed: remove it or use another -o directory")
    return path.resolve()


def run_optimize(space: SearchSpace, trials: int, out_dir: str | Path, objective: Objective = "pareto",
                 max_mass_kg: float | None = None, max_torque_nm: float | None = None, base: Design | None = None,
                 params: Any = None, backend: Backend | None = None, seed: int = 0,
                 progress: bool = True) -> OptimizeSummary:
    """Run (or continue) an optimisation until ``trials`` trials are finished; see the module docstring."""
    import optuna
    from optuna.trial import TrialState

    from ..fast import FastParams

    if isinstance(trials, bool) or not isinstance(trials, int) or not 1 <= trials <= MAX_TRIALS:
        raise InvalidInput(f"--trials {trials!r}: out of range; valid range [1, {MAX_TRIALS}]")
    if objective not in ("pareto", "fast"):
        raise InvalidInput(f"--objective {objective!r}: choices pareto, fast")
    if objective == "pareto" and (max_mass_kg is not None or max_torque_nm is not None):
        raise InvalidInput("--max-mass / --max-torque are budgets of --objective fast")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED - MAX_TRIALS:
        raise InvalidInput(f"--seed {seed!r}: out of range; valid range [0, {MAX_SEED - MAX_TRIALS}]")
    for flag, v in (("--max-mass", max_mass_kg), ("--max-torque", max_torque_nm)):
        if v is not None and not (math.isfinite(v) and 0 < v <= 1e5):
            raise InvalidInput(f"{flag} {v!r}: out of range; valid range (0, 1e5]")
    t0 = time.perf_counter()
    base = base if base is not None else default_design()
    params = params if params is not None else FastParams()
    out = Path(out_dir)
    spec = {"space": space.to_dict(), "objective": objective, "max_mass_kg": max_mass_kg,
            "max_torque_nm": max_torque_nm, "base_digest": base.digest(), "params": params.to_dict()}
    store = ResultStore(out, schema(metadata={"decart_optimize": json.dumps(spec)}))
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rows = store.read_rows()  # checked before anything is written (stored_rows.py)
    storage = f"sqlite:///{check_storage(out / STORAGE)}"
    budgets = objective == "fast" and (max_mass_kg is not None or max_torque_nm is not None)

    directions: list[Literal["minimize", "maximize"]] = ["minimize"] * (2 if objective == "pareto" else 1)
    try:
        study = optuna.create_study(storage=storage, study_name=STUDY_NAME, directions=directions,
                                    load_if_exists=True)
        # A resumed run must not replay the first run's random start-up points: offset the seed by the trials so far.
        sampler = optuna.samplers.TPESampler(seed=seed + len(study.trials))
        study = optuna.load_study(storage=storage, study_name=STUDY_NAME, sampler=sampler)
        stored_spec = study.user_attrs.get("spec")
    except Exception as exc:  # noqa: BLE001 - SQLAlchemy and Optuna raise many kinds on a damaged database
        raise InvalidInput(f"{out / STORAGE}: not a usable Optuna study ({type(exc).__name__}: {str(exc)[:160]}); "
                           "the file was not changed: remove it or use another -o directory") from None
    if study.directions != [optuna.study.StudyDirection.MINIMIZE] * len(directions):
        raise InvalidInput(f"{out / STORAGE}: its study {STUDY_NAME!r} has other objectives; use another -o directory")
    if stored_spec is None:
        study.set_user_attr("spec", spec)
    elif stored_spec != json.loads(json.dumps(spec)):
        raise InvalidInput(f"-o {str(out)!r} holds an optimisation with other arguments (space, objective, "
                           "budgets, base design or FAST parameters); use another directory")
    dists = space.distributions()
    computed = reused = 0

    def tell(trial: Any, row: Mapping[str, Any]) -> None:
        vals = _values(row, objective)
        if budgets:
            for name, c in zip(("mass", "torque"), _constraints(row, max_mass_kg, max_torque_nm), strict=False):
                trial.set_constraint(name, min(c, 1e12))
        if vals is None:
            study.tell(trial, state=TrialState.FAIL)
        else:
            study.tell(trial, vals)

    # Trials a killed run left RUNNING: fail them (not counted) and ask their parameters again; a point
    # whose row was stored before the kill is then reused, not recomputed.
    stale = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    for t in stale:
        study.tell(t.number, state=TrialState.FAIL)
        study.enqueue_trial(dict(t.params))
    if stale:
        study.set_user_attr("stale_failed", int(study.user_attrs.get("stale_failed", 0)) + len(stale))

    def finished() -> int:
        n = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.FAIL)))
        return n - int(study.user_attrs.get("stale_failed", 0))

    own = backend is None
    backend = backend if backend is not None else LocalPool()
    base_toml = dumps(base)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=trials, initial=min(finished(), trials), unit="trial", desc="optimize", dynamic_ncols=True)
    in_flight: dict[Any, tuple[Any, str]] = {}
    try:
        while finished() < trials or in_flight:
            while len(in_flight) < backend.workers and finished() + len(in_flight) < trials:
                trial = study.ask(dists)
                changes = {k: trial.params[k] for k in dists}
                pid = point_id(base.digest(), params, changes)
                if pid in rows:  # a repeated (or re-enqueued) point: no need to compute it again
                    row = dict(rows[pid])
                    tell(trial, row)
                    reused += 1
                    if bar is not None:
                        bar.update(1)
                    continue
                fut = backend.submit(evaluate_batch, base_toml, params, [PointTask(trial.number, pid, changes)],
                                     True, None)
                in_flight[fut] = (trial, pid)
            if not in_flight:
                continue
            done, _ = backend.wait_first(in_flight)
            for fut in done:
                trial, pid = in_flight.pop(fut)
                row = fut.result()[0]
                store.write_part([row])
                rows[pid] = row
                tell(trial, row)
                computed += 1
                if bar is not None:
                    bar.update(1)
    except KeyboardInterrupt:
        for fut in in_flight:
            fut.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()
        if own:
            backend.close()
        ordered = sorted(rows.values(), key=lambda r: r.get("index") or 0)
        store.compact([r["point_id"] for r in ordered], rows)
    done_trials = study.get_trials(deepcopy=False)
    complete = [t for t in done_trials if t.state == TrialState.COMPLETE]
    feasible = [t for t in complete if all(c <= 0 for c in _constraint_values(t))]
    if objective == "pareto":
        best_trials = study.best_trials
    else:
        best_trials = sorted(feasible, key=lambda t: t.values[0])[:1]
    def serial_of(t: Any) -> float | None:
        return rows.get(point_id(base.digest(), params, {k: t.params[k] for k in dists}), {}).get("fast_serial_s")

    best = [{"trial": t.number, "params": dict(t.params), "fast_decart_s": t.values[0],
             **({"leg_mass_kg": t.values[1]} if objective == "pareto" else {}), "fast_serial_s": serial_of(t)}
            for t in sorted(best_trials, key=lambda t: t.values[0])]
    return OptimizeSummary(
        trials=finished(), complete=len(complete),
        failed=sum(1 for t in done_trials if t.state == TrialState.FAIL) - int(study.user_attrs.get("stale_failed", 0)),
        computed=computed,
        reused=reused, elapsed_s=round(time.perf_counter() - t0, 3), objective=objective, best=best,
        results=str(store.results_path), storage=str(out / STORAGE))
