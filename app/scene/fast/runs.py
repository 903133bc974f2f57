"""FAST runs of one tab: both legs as background jobs, re-run (debounced) after a design change when live.

A new run cancels the previous one; both legs run at once (two jobs), each warm-started
from its FAST in the tab's previous run. Every change of a run is published on the
session's bus as :class:`~app.scene.events.FastUpdated`, its end once as
:class:`~app.scene.events.FastFinished`; results are typed
:class:`~decart_kin.fast.FastResult` objects.
"""

from __future__ import annotations

import functools
import threading
import time
from typing import Any

from decart_kin.errors import DecartError
from decart_kin.fast import FastResult

from ...jobs import FastJobResult, client_key, fast_job
from ..events import LEGS, DesignChanged, FastFinished, FastUpdated, LegName, SessionClosed
from ..session import Session

DEBOUNCE_S = 0.1  #: live mode runs this long after the start of the last design change (unless another comes) [s]
_FINAL = ("done", "failed", "cancelled")


class FastRuns:
    """Starts, tracks and cancels the FAST jobs of one tab; ``live`` re-runs after design changes."""

    def __init__(self, s: Session, live: bool = True, debounce_s: float = DEBOUNCE_S, warm: bool = True):
        """Subscribe to the session's design changes (for live runs) and its closing.

        With ``warm``, each leg's search starts from that leg's FAST of the tab's previous run
        (``hint_s``; neighbouring designs have neighbouring FAST; the result equals a cold search's).
        """
        self.s = s
        self.live = live
        self.warm = warm
        self.hints: dict[LegName, float] = {}  #: each leg's last FAST [s] in this tab (the warm starts)
        self.debounce_s = debounce_s
        self.run_count = 0
        self.results: dict[LegName, FastResult | None] = {leg: None for leg in LEGS}
        self.status: dict[LegName, str] = {}
        self.message = ""
        self.design_digest = ""
        self._jobs: dict[LegName, str] = {}
        self._progress: dict[LegName, float] = {}
        self.trials: dict[LegName, list[str]] = {leg: [] for leg in LEGS}  #: trial lines of the latest run
        self._timer: threading.Timer | None = None
        self._changed: float | None = None
        #: guards the run's state; taken after ``s.lock`` where both are held (never the other way round)
        self._lock = threading.RLock()
        #: ``time.monotonic()`` stamps of the latest run: ``changed`` (the last design change scheduling it),
        #: ``run`` (the debounce over), ``submitted`` (both jobs queued), ``<leg>.final`` (that leg's outcome
        #: reached the tab), ``finished`` (FastFinished published)
        self.stamps: dict[str, float] = {}
        #: each leg's job timing of the latest run (:meth:`app.jobs.Job.timing`: dispatch, compute, delivery)
        self.leg_timing: dict[LegName, dict[str, float]] = {}
        s.events.subscribe(DesignChanged, lambda _: self.schedule())
        s.events.subscribe(SessionClosed, lambda _: self.close())
        s.state.jobs.prestart()  # the pool's workers start now, not when this tab's first run needs them

    @property
    def finished(self) -> bool:
        """Whether the latest run has ended for every leg (True before the first run too)."""
        return all(self.status.get(leg) in _FINAL for leg in self._jobs)

    def schedule(self) -> None:
        """With ``live``, run ``debounce_s`` after the design change (unless a further one comes first).

        The wait counts from the start of the change (:attr:`Session.design_set_s`), so it overlaps the
        scene's redraw of the new design instead of starting after it.
        """
        if not self.live:
            return
        if self._timer is not None:
            self._timer.cancel()
        now = time.monotonic()
        self._changed = min(now, self.s.design_set_s) if self.s.design_set_s > 0 else now
        self._timer = threading.Timer(max(0.0, self.debounce_s - (now - self._changed)), self.run)
        self._timer.daemon = True
        self._timer.start()

    def run(self) -> int:
        """Start a run of both legs on the tab's design (cancelling the previous run); returns its number.

        The jobs are submitted without the session's lock (a design change's redraw may still hold it,
        and the workers need not wait for it); the run's first update is drawn under the lock afterwards.
        """
        s = self.s
        with self._lock:
            if s.closed:
                return self.run_count
            jobs = s.state.jobs
            t_run = time.monotonic()
            self.run_count += 1  # first: the previous run's jobs, cancelled below, no longer reach the tab
            run_no = self.run_count
            for job_id in self._jobs.values():
                jobs.cancel(job_id)
            design = s.design
            self.results = {leg: None for leg in LEGS}
            self.status = {leg: "queued" for leg in LEGS}
            self._progress = {}
            self.trials = {leg: [] for leg in LEGS}
            self.design_digest = design.digest()
            self.message = f"Running FAST (run {run_no}) on design {self.design_digest[:8]}…"
            self._jobs = {}
            self.leg_timing = {}
            self.stamps = {"changed": t_run if self._changed is None else self._changed, "run": t_run}
            for leg in LEGS:
                try:  # any refusal stays in this tab: its message, never the timer thread's death
                    fn = fast_job(design, serial=(leg == "DecARt-S"), hint_s=self.hints.get(leg) if self.warm else None)
                    self._jobs[leg] = jobs.submit(
                        "fast", leg, fn, on_change=functools.partial(self._on_job, leg, run_no),
                        client=client_key("tab", getattr(s.target, "client_id", "server")),
                    )
                except DecartError as exc:  # JobRefused (this tab's cap, a full queue) or a design FAST refuses
                    self.status[leg] = "failed"
                    self.message = f"Warning: {leg}: {exc}"
            self.stamps["submitted"] = time.monotonic()
        with s.lock, self._lock:
            if run_no == self.run_count and not s.closed and not self.finished:  # else its results were drawn
                self._publish(FastUpdated)
        return run_no

    def _on_job(self, leg: LegName, run_no: int, snap: dict[str, Any]) -> None:
        if run_no != self.run_count:  # an earlier run's job (cancelled by the run that replaced it)
            return
        with self.s.lock, self._lock:
            if run_no != self.run_count or self.s.closed:
                return
            was_finished = self.finished
            status = snap["status"]
            self._progress[leg] = float(snap["progress"])
            self.status[leg] = f"{100 * snap['progress']:.0f} %" if status == "running" else status
            line = str(snap.get("message") or "")
            if status == "running" and line.startswith("T = "):  # one line per trial tried (fast's progress text)
                if not self.trials[leg] or self.trials[leg][-1] != line:
                    self.trials[leg].append(line)
                self.message = f"{leg}: {line}"
            if status == "failed":
                self.message = f"Warning: {leg}: {snap['error']}"
            if status in _FINAL:
                self.leg_timing[leg] = dict(snap.get("timing") or {})
                self.stamps[f"{leg}.final"] = time.monotonic()
            if status == "done":
                job: FastJobResult = snap["result"]
                self.results[leg] = job.result
                if job.result.fast_s is not None:
                    self.hints[leg] = job.result.fast_s
            if self.finished and not was_finished:
                if not self.message.startswith("Warning"):
                    self.message = f"FAST done (run {run_no})."
                self._publish(FastFinished)
                self.stamps["finished"] = time.monotonic()  # after every panel drew the results
            else:
                self._publish(FastUpdated)

    def _publish(self, kind: type[FastUpdated]) -> None:
        progress = 1.0 if kind is FastFinished else sum(self._progress.values()) / max(1, len(self._jobs))
        self.s.events.publish(kind(run=self.run_count, design_digest=self.design_digest,
                                   results=dict(self.results), status=dict(self.status), progress=progress,
                                   message=self.message,
                                   trials={leg: tuple(v) for leg, v in self.trials.items()}))

    def close(self) -> None:
        """Cancel the pending live run and the running jobs."""
        if self._timer is not None:
            self._timer.cancel()
        with self._lock:
            job_ids = list(self._jobs.values())
        for job_id in job_ids:
            self.s.state.jobs.cancel(job_id)
