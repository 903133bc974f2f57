"""FAST: run the swing metric for DecARt and DecARt-S on this tab's design, live after design changes.

A run is two background jobs (:mod:`app.jobs`); a new run cancels the old one. The
chart shows the foot speed of the trials against their reference, over the swing
phase t/T (trials have different durations T), resampled for drawing only.

"Play the FAST swing" replays the FAST trial's joint trajectory (the library's
``FastResult.trajectory``: the passing trial with the shortest duration) on the
3D leg, and on DecARt-S beside it when the Teach tab shows it, in real time or
slowed down, looping until it is switched off.
"""

from __future__ import annotations

import threading

import numpy as np

from decart_kin.conventions import ACTUATED_JOINTS

from .. import lib
from ..jobs import fast_job
from .animate import Animator
from .session import Session

DEBOUNCE_S = 0.15  #: live mode waits this long after the last design change before re-running
_PHASE = np.linspace(0.0, 1.0, 101)
_TRIAL_COLORS = ("#1e64e6", "#8a5cf6", "#0ea5a4", "#d97706", "#64748b", "#db2777")
_MAX_TRIALS_DRAWN = 5
#: replay speeds: label -> swing seconds per wall-clock second
REPLAY_SPEEDS = {"1x": 1.0, "0.25x": 0.25, "0.1x": 0.1}
REPLAY_HOLD_S = 0.5  #: wall-clock pause at the end of each replayed swing [s]
REPLAY_FPS = 60.0


def trial_curves(trials: list[dict], limit: int = _MAX_TRIALS_DRAWN) -> tuple[list[dict], list[np.ndarray], np.ndarray]:
    """(trials drawn, foot speed of each on the phase grid, reference of the fastest passing one)."""
    usable = [t for t in trials if len(t.get("t_s") or ()) >= 2]
    passing = sorted((t for t in usable if t.get("passed")), key=lambda t: t["duration_s"])
    failing = sorted((t for t in usable if not t.get("passed")), key=lambda t: -t["duration_s"])
    chosen = (passing[:1] + failing[: limit - 1] + passing[1:])[:limit]
    curves = []
    for t in chosen:
        ts = np.asarray(t["t_s"], float)
        T = float(t.get("duration_s") or ts[-1]) or 1.0
        curves.append(np.interp(_PHASE, ts / T, np.asarray(t["v_mps"], float), right=np.nan))
    ref_src = chosen[0] if chosen else None
    if ref_src is None:
        ref = np.zeros_like(_PHASE)
    else:
        ts = np.asarray(ref_src["t_s"], float)
        ref = np.interp(
            _PHASE, ts / float(ref_src.get("duration_s") or ts[-1]), np.asarray(ref_src["v_ref_mps"], float)
        )
    return chosen, curves, ref


def _fmt(v, spec: str) -> str:
    return "–" if v is None else format(float(v), spec)


def results_table(results: dict[str, dict | None], status: dict[str, str]) -> str:
    cols = list(results)
    rows = [
        ("FAST [s]", "fast_s", ".3f"),
        ("swing length L [m]", "swing_length_m", ".3f"),
        ("apex [m]", "apex_m", ".3f"),
        ("walking velocity L/FAST [m/s]", "walking_velocity_mps", ".2f"),
    ]
    lines = ["| | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for label, key, spec in rows:
        lines.append(f"| {label} | " + " | ".join(_fmt((results[c] or {}).get(key), spec) for c in cols) + " |")
    lines.append("| limiting | " + " | ".join(_limiting((results[c] or {}).get("limiting")) for c in cols) + " |")
    lines.append("| status | " + " | ".join(status.get(c, "") for c in cols) + " |")
    return "\n".join(lines)


def _limiting(v) -> str:
    if v is None:
        return "–"
    if isinstance(v, dict):
        kind, joint = v.get("kind"), v.get("joint")
        if kind in (None, "none"):
            return "tracking (no limit saturated)"
        return f"{kind} of {joint}" if joint else str(kind)
    if isinstance(v, (list, tuple)):
        return ", ".join(str(x) for x in v)[:80] or "–"
    return str(v)[:80]


class FastPanel:
    LEGS = ("DecARt", "DecARt-S")

    def __init__(self, s: Session):
        self.s = s
        g = s.gui
        self.available = lib.available("fast")
        self.serial = lib.available("serial")
        self._timer: threading.Timer | None = None
        self._jobs: dict[str, str] = {}
        self._progress: dict[str, float] = {}
        self.results: dict[str, dict | None] = {leg: None for leg in self.LEGS}
        self.status_of: dict[str, str] = {}
        self.run_count = 0
        if not self.available:
            g.add_markdown("**FAST: not available yet** — the swing metric (`decart_kin.fast`) is not in this build.")
            self.table = None
            return
        g.add_markdown(
            "**FAST**: the fastest swing (30° behind to 30° ahead) the leg's motors can track, "
            "simulated with its full dynamics. Same motors and masses in both legs: only the coupling differs."
        )
        self.b_run = g.add_button("Run FAST")
        self.live = g.add_checkbox("Live: re-run after a design change", True)
        self.progress = g.add_progress_bar(0.0, animated=False)
        self.message = g.add_markdown("Press **Run FAST**.")
        self.table = g.add_markdown(results_table(self.results, {}))
        self.anim = Animator()
        self.replay_frames = 0  #: frames drawn by the replay (for tests)
        self.replaying = False
        self._replay_sync = False
        with g.add_folder("The FAST swing on the leg"):
            self.play = g.add_checkbox("Play the FAST swing on the leg (loops)", False,
                                       hint="replays the fastest passing trial's joint motion, DecARt-S too if shown")
            self.speed = g.add_dropdown("Replay speed", tuple(REPLAY_SPEEDS), initial_value="0.25x",
                                        hint="1x is real time")
            self.replay_note = g.add_markdown("Run FAST, then play its swing on the leg.")
        self.chart = None
        self._chart_folder = g.add_folder("Foot speed of the trials (DecARt)")
        self.b_run.on_click(lambda _: self.run())
        self.play.on_update(lambda _: self._on_play())
        self.speed.on_update(lambda _: self._on_play())
        s.on_design(self.on_design)

    # runs ------------------------------------------------------------------
    def on_design(self, _design) -> None:
        if self.available:
            self.stop_replay(wait=False)  # the trajectory belongs to the old design (called under the lock)
        if not self.available or not self.live.value:
            return
        if self._timer is not None:
            self._timer.cancel()
        self._timer = threading.Timer(DEBOUNCE_S, self.run)
        self._timer.daemon = True
        self._timer.start()

    def run(self) -> None:
        if not self.available or self.s.closed:
            return
        self.stop_replay()
        jobs = self.s.state.jobs
        with self.s.lock:
            for job_id in self._jobs.values():
                jobs.cancel(job_id)
            design = self.s.design
            self.run_count += 1
            run_no = self.run_count
            self._jobs = {}
            self._progress = {}
            self.results = {leg: None for leg in self.LEGS}
            self.status_of = {}
            self.progress.value = 0.0
            self.message.content = f"Running FAST (run {run_no}) on design {design.digest()[:8]}…"
            legs = self.LEGS if self.serial else self.LEGS[:1]
            for leg in legs:
                self.status_of[leg] = "queued"
                fn = fast_job(design, serial=(leg == "DecARt-S"))
                self._jobs[leg] = jobs.submit(
                    "fast", leg, fn, on_change=lambda snap, leg=leg, n=run_no: self._on_job(leg, n, snap)
                )
            if not self.serial:
                self.status_of["DecARt-S"] = "not available yet"
            self.table.content = results_table(self.results, self.status_of)
            self._summary_line(run_no)

    def _on_job(self, leg: str, run_no: int, snap: dict) -> None:
        with self.s.lock:
            if run_no != self.run_count or self.s.closed:
                return
            self._progress[leg] = snap["progress"]
            self.status_of[leg] = snap["status"] if snap["status"] != "running" else f"{100 * snap['progress']:.0f} %"
            if snap["status"] == "failed":
                self.status_of[leg] = "failed"
                self.message.content = f"Warning: {leg}: {snap['error']}"
            if snap["status"] == "done":
                self.results[leg] = snap["result"]
                self.status_of[leg] = "done"
                if leg == "DecARt":
                    self._draw_chart(snap["result"])
            self.progress.value = 100.0 * sum(self._progress.values()) / max(1, len(self._jobs))
            self.table.content = results_table(self.results, self.status_of)
            self._summary_line(run_no)
            if all(self.status_of.get(k) in ("done", "failed", "cancelled") for k in self._jobs):
                self.progress.value = 100.0
                if not self.message.content.startswith("Warning"):
                    self.message.content = f"FAST done (run {run_no})."

    def _summary_line(self, run_no: int) -> None:
        """The Design panel's one-line FAST summary (so a design change shows its FAST where the slider is)."""
        from .design_panel import DesignPanel

        panel = next((p for p in self.s.panels if isinstance(p, DesignPanel)), None)
        if panel is None:
            return
        parts = []
        for leg in self._jobs:
            r = self.results.get(leg)
            fast = (r or {}).get("fast_s")
            parts.append(f"{leg} {fast:.3f} s" if fast is not None else f"{leg} {self.status_of.get(leg, '')}")
        a, b = ((self.results.get(k) or {}).get("fast_s") for k in ("DecARt", "DecARt-S"))
        ratio = f" (DecARt-S / DecARt = {b / a:.2f})" if a and b else ""
        panel.fast_line.content = f"**FAST (run {run_no})**: " + " · ".join(parts) + ratio

    def _draw_chart(self, result: dict) -> None:
        chosen, curves, ref = trial_curves(result.get("trials") or [])
        if not chosen:
            return
        data = (_PHASE, ref, *curves)
        series = (
            {"label": "t/T"},
            {"label": "reference", "stroke": "#111111", "width": 2, "dash": (6, 4)},
            *(
                {
                    "label": f"T={t['duration_s']:.3f}s {'pass' if t.get('passed') else 'fail'}",
                    "stroke": _TRIAL_COLORS[i % len(_TRIAL_COLORS)],
                    "width": 1.5,
                }
                for i, t in enumerate(chosen)
            ),
        )
        if self.chart is not None:
            self.chart.remove()
        with self._chart_folder:
            self.chart = self.s.gui.add_uplot(
                data=data,
                series=series,
                title="foot speed [m/s] vs swing phase t/T",
                scales={"x": {"time": False, "auto": True}, "y": {"auto": True}},
                aspect=1.4,
            )

    # the swing on the leg -------------------------------------------------
    def _teach(self):
        from .teach import TeachPanel

        return next((p for p in self.s.panels if isinstance(p, TeachPanel)), None)

    def _on_play(self) -> None:
        if self._replay_sync:
            return
        if self.play.value:
            self.start_replay()
        else:
            self.stop_replay()

    def stop_replay(self, wait: bool = True) -> None:
        """Stop the replay and untick its checkbox."""
        if not self.available:
            return
        self.anim.stop(wait=wait)
        self.replaying = False
        self._replay_sync = True
        try:
            self.play.value = False
        finally:
            self._replay_sync = False

    def start_replay(self) -> bool:
        """Loop the FAST trial's joint trajectory on the leg(s); False (and a note) without a FAST result."""
        s = self.s
        with s.lock:
            trajs = {leg: (self.results.get(leg) or {}).get("trajectory") for leg in self.LEGS}
        main = trajs.get("DecARt")
        if not main:
            self.replay_note.content = "No FAST swing to play yet: press **Run FAST** first (and wait for DecARt)."
            self._replay_sync = True
            try:
                self.play.value = False
            finally:
                self._replay_sync = False
            return False
        teach = self._teach()
        if teach is not None:
            teach.anim.stop()
        factor = REPLAY_SPEEDS.get(self.speed.value, 1.0)
        legs = []  # (times [s], joint names, q rows [rad], pose function)
        order = {n: i for i, n in enumerate(main["joints"])}
        q_main = [[row[order[j]] for j in ACTUATED_JOINTS] for row in main["q_rad"]]
        legs.append((np.asarray(main["t_s"], float), q_main,
                     lambda q: s.set_joints(q, source="fast_replay")))
        serial = trajs.get("DecARt-S")
        shown = teach is not None and teach.serial_leg is not None
        if serial and shown:
            legs.append((np.asarray(serial["t_s"], float), serial["q_rad"],
                         lambda q, names=tuple(serial["joints"]): teach.set_serial_joints(names, q)))
        T = max(float(t[-1]) for t, _, _ in legs)
        period = T / factor + REPLAY_HOLD_S  # wall-clock seconds per loop
        note = f"Playing the FAST swing of DecARt (T = {float(main['duration_s']):.3f} s)"
        if len(legs) > 1:
            note += f" and DecARt-S (T = {float(serial['duration_s']):.3f} s)"
        elif serial:
            note += " (tick *Show DecARt-S beside* in the Teach tab to see DecARt-S too)"
        self.replay_note.content = note + f" at {self.speed.value}, looping."
        self.replay_frames = 0

        def frame(t_wall: float) -> bool:
            if s.closed:
                return False
            t_swing = min((t_wall % period) * factor, T)  # the hold at the end shows the last pose
            with s.lock:
                for times, qs, pose in legs:
                    k = min(int(np.searchsorted(times, t_swing)), len(times) - 1)
                    pose(qs[k])
                self.replay_frames += 1
            return True

        self.replaying = True
        self.anim.start(frame, duration_s=float("inf"), fps=REPLAY_FPS)
        return True

    def close(self) -> None:
        self.anim.stop()
        if self._timer is not None:
            self._timer.cancel()
        for job_id in self._jobs.values():
            self.s.state.jobs.cancel(job_id)
