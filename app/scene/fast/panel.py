"""FAST tab: run the swing metric for DecARt and DecARt-S on this tab's design, live after design changes.

The runs are :class:`~app.scene.fast.runs.FastRuns`, the replay on the leg is
:class:`~app.scene.fast.replay.FastReplay`, the text and chart data come from
:mod:`app.scene.fast_text`; this module is the GUI that draws their events. The folder "Why FAST stops here"
shows, for the chosen leg, the fastest passing and the first failing trial: each
joint's torque and speed against its limits and the foot velocity error against its
bound (:mod:`app.scene.fast.chart`). The folder "Add a robot" (:mod:`app.scene.fast.robot`) measures
uploaded URDF/MJCF legs and adds each as a column of the table and a choice of the chart (removable).
"""

from __future__ import annotations

import viser

from decart_kin.fast import FastResult
from decart_kin.fast.plot import limit_chart

from ..events import LEGS, AnimationStopped, FastFinished, FastUpdated, FastWanted, LegName
from ..fast_text import bound_note, limiting_text, results_table, trial_lines
from ..session import Session
from .chart import charts
from .replay import REPLAY_SPEEDS, FastReplay
from .robot import RobotRow
from .runs import FastRuns


class FastPanel:
    """The Run button, the Live switch, progress, the results table, the chart and the replay controls."""

    def __init__(self, s: Session):
        """Add the panel's controls to the current GUI container of ``s``; start the runs' and replay's models."""
        self.s = s
        g = s.gui
        self.runs = FastRuns(s)
        self.replay = FastReplay(s)
        self._sync = False
        self._restarting = False
        g.add_markdown(
            "**FAST**: the fastest swing (30° behind to 30° ahead) the leg's motors can track, "
            "simulated with its full dynamics. Same motors and masses in both legs: only the coupling differs."
        )
        self.b_run = g.add_button("Run FAST")
        self.live = g.add_checkbox("Live: re-run after a design change", True)
        self.progress = g.add_progress_bar(0.0, animated=False)
        self.message = g.add_markdown("Press **Run FAST**.")
        #: Every trial of the run as it goes: the duration tried and its verdict, per leg.
        self.trial_log = g.add_markdown("")
        self.table = g.add_markdown(results_table(self.runs.results, {}))
        with g.add_folder("The FAST swing on the leg"):
            self.play = g.add_checkbox("Play the FAST swing on the leg (loops)", False,
                                       hint="replays the fastest passing trial's joint motion, DecARt-S too if shown")
            self.speed = g.add_dropdown("Replay speed", tuple(REPLAY_SPEEDS), initial_value="0.25x",
                                        hint="1x is real time")
            self.replay_note = g.add_markdown("Run FAST, then play its swing on the leg.")
        with g.add_folder("Why FAST stops here") as self._chart_folder:
            self.chart_leg = g.add_dropdown("Chart of", LEGS, initial_value="DecARt",
                                            hint="the fastest passing trial (solid) and the first failing one (dashed)")
            self.chart_note = g.add_markdown("Run FAST to see what limits the swing.")
        self.charts: list[viser.GuiUplotHandle] = []
        self._chart_results: dict[LegName, FastResult | None] = {}
        self._results: dict[str, FastResult | None] = {str(k): v for k, v in self.runs.results.items()}
        self._status: dict[str, str] = {}
        self.robot = RobotRow(s, self._on_robot)
        self.b_run.on_click(lambda _: self._run())
        self.live.on_update(lambda _: setattr(self.runs, "live", bool(self.live.value)))
        self.play.on_update(lambda _: self._on_play())
        self.speed.on_update(lambda _: self._on_play())
        self.chart_leg.on_update(lambda _: self._draw_charts())
        s.events.subscribe(FastUpdated, self._on_fast)
        s.events.subscribe(FastFinished, self._on_finished)
        s.events.subscribe(FastWanted, self._on_wanted)
        s.events.subscribe(AnimationStopped, self._on_animation_stopped)

    def _run(self) -> None:
        self.runs.run()

    def _on_wanted(self, e: FastWanted) -> None:
        """Another panel (the lesson's FAST step) needs this design's FAST: run unless it is running or done."""
        if e.design_digest != self.s.design.digest() or (e.after_design_change and self.runs.live):
            return  # stale, or the live re-run after the change is coming by itself
        runs = self.runs
        have = runs.design_digest == e.design_digest and (
            not runs.finished or all(runs.results.get(leg) is not None for leg in LEGS))
        if not have:
            runs.run()

    # drawing the runs (under the session lock) ------------------------------
    def _on_fast(self, e: FastUpdated) -> None:
        if e.status and all(v == "queued" for v in e.status.values()):
            self.replay.stop()  # a new run: the replay showed the previous one
        self.progress.value = 100.0 * e.progress  # type: ignore[misc]  # viser's setter
        self.message.content = e.message
        self.trial_log.content = trial_lines(e.trials, e.results)
        self._results = {str(k): v for k, v in e.results.items()}
        self._status = {str(k): v for k, v in e.status.items()}
        self._draw_table()

    def _draw_table(self) -> None:
        """The results table: DecARt, DecARt-S and, once added, the uploaded robot's column."""
        results, status = dict(self._results), dict(self._status)
        for name, r in self.robot.robots.items():
            results[name], status[name] = r.result, r.status
        self.table.content = results_table(results, status)

    def _on_robot(self) -> None:
        """An uploaded robot's run changed, or one was removed: the columns, and the chart's leg choices."""
        with self.s.lock:
            self._draw_table()
            robots = self.robot.robots
            options = (*LEGS, *robots)
            shown = str(self.chart_leg.value)
            if tuple(self.chart_leg.options) != options:
                self.chart_leg.options = options  # type: ignore[assignment]  # the robots' names beside the legs
                if shown not in options:
                    self.chart_leg.value = LEGS[0]  # type: ignore[misc]  # viser's setter
                    self._draw_charts()
            if shown in robots and robots[shown].result is not None:
                self._draw_charts()

    def _on_finished(self, e: FastFinished) -> None:
        self._chart_results = dict(e.results)
        self._draw_charts()
        if not self.play.value:  # the note said to run FAST first: it has run
            main = e.results.get("DecARt")
            self.replay_note.content = (
                f"FAST done (run {e.run}): DecARt's {main.fast_s:.3f} s swing is ready; tick the play box above "
                "to replay it." if main is not None and main.fast_s is not None
                else f"FAST run {e.run} found no passing swing of DecARt to play.")

    def _draw_charts(self) -> None:
        """The three plots that explain the chosen leg's limit (torque, speed, foot velocity error)."""
        with self.s.lock:
            for c in self.charts:
                c.remove()
            self.charts = []
            leg = str(self.chart_leg.value)
            robot = self.robot.robots.get(leg)
            result = robot.result if robot is not None else self._chart_results.get(leg)  # type: ignore[call-overload]
            if result is None:
                self.chart_note.content = f"No FAST result for {leg} yet."
                return
            lim = result.limiting
            span = f" from t = {lim.first_s:.3f} to {lim.last_s:.3f} s" if lim.first_s is not None else ""
            fast = "–" if result.fast_s is None else f"{result.fast_s:.3f} s"
            self.chart_note.content = (
                f"**{result.leg}**: FAST {fast}; limit: {limiting_text(result)}{span}. "
                "Solid: the fastest passing trial, dashed: the first failing one, thick: saturated; 1 = the limit."
                + bound_note(result))
            with self._chart_folder:
                for u in charts(limit_chart(result)):
                    self.charts.append(self.s.gui.add_uplot(
                        data=u.data, series=u.series, title=u.title, aspect=1.6,  # type: ignore[arg-type]
                        scales={"x": {"time": False, "auto": True}, "y": {"auto": True}}))

    # the swing on the leg ---------------------------------------------------
    def _set_play(self, value: bool) -> None:
        self._sync = True
        try:
            self.play.value = value  # type: ignore[misc]  # viser's setter
        finally:
            self._sync = False

    def _on_play(self) -> None:
        if self._sync:
            return
        if not self.play.value:
            self.replay.stop()
            return
        self._restarting = True  # a speed change replaces the running replay: keep the box ticked
        try:
            note = self.replay.start(REPLAY_SPEEDS.get(str(self.speed.value), 1.0))
        finally:
            self._restarting = False
        if note is None:
            self.replay_note.content = "No FAST swing to play yet: press **Run FAST** first (and wait for DecARt)."
            self._set_play(False)
        else:
            self.replay_note.content = note + f" at {self.speed.value}, looping."

    def _on_animation_stopped(self, e: AnimationStopped) -> None:
        if e.owner == "fast_replay" and self.play.value and not self._restarting:
            self._set_play(False)
