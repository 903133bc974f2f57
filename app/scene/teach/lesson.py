"""The guided lesson in the Teach tab: numbered steps with Back/Next (content in :mod:`app.scene.teach.steps`).

Each step sets the camera preset, shows DecARt and/or DecARt-S, highlights its parts,
draws its small chart and plays its clip through the tab's :class:`~app.scene.teach.timeline.Timeline`
(play/pause, scrubber, speed). A clip frame poses DecARt through the session (so every
overlay that listens to poses redraws in the same batch) and DecARt-S through an
:class:`~app.scene.events.AnimationFrame` event.
"""

from __future__ import annotations

import math

import numpy as np
import viser

from decart_kin.conventions import SERIAL_ACTUATED_JOINTS
from decart_kin.errors import DecartError

from ..chart_cursor import CURSOR_SERIES, with_cursor
from ..events import LEGS, AnimationFrame, DesignChanged, FastFinished, FastUpdated, FastWanted
from ..session import Session
from ..theme import LESSON_STROKES, ROD_STROKES
from .clips import ClipData, build_clip
from .scene import TeachScene
from .steps import STEPS, Step
from .timeline import Timeline

START_TEXT = (
    "**Lesson: why the DecARt leg is telescopic** — seven short steps. Press **Start** to begin; each step "
    "moves the camera, highlights the parts it is about and plays an animation you can pause and scrub."
)


class LessonPanel:
    """Back/Next through :data:`~app.scene.teach.steps.STEPS`; ``step`` is 0 before the first."""

    def __init__(self, s: Session, scene: TeachScene):
        """Add the lesson's controls to the current GUI container of ``s``."""
        self.s = s
        self.scene = scene
        g = s.gui
        self.header = g.add_markdown(START_TEXT)
        self.back = g.add_button("Back", disabled=True, icon=viser.Icon.ARROW_LEFT)
        self.next = g.add_button("Start", icon=viser.Icon.ARROW_RIGHT)
        self.body = g.add_markdown("")
        self.fast_text = g.add_markdown("")  #: step 7: FAST of both legs for the tab's design (progress, then numbers)
        self.timeline = Timeline(s, "lesson")
        self.chart_folder = g.add_folder("Chart", expand_by_default=True, visible=False)  # shown with a chart
        self.chart: viser.GuiUplotHandle | None = None
        self._chart_data: tuple[np.ndarray, ...] | None = None  #: the chart's columns without the time cursor
        self._chart_range = (0.0, 1.0)  #: its y range: the cursor's ends
        self.step = 0
        self.clip: ClipData | None = None
        self.fast_s: dict[str, float] = {}  #: FAST [s] per leg of the tab's design ({} until its run is done)
        self.fast_run: FastUpdated | None = None  #: the tab's latest FAST update (any design)
        self.back.on_click(lambda _: self.go(self.step - 1))
        self.next.on_click(lambda _: self.go(self.step + 1))
        s.events.subscribe(FastUpdated, self._on_fast)  # FastFinished too (a subclass)
        s.events.subscribe(DesignChanged, lambda _: self._on_design())

    @property
    def current(self) -> Step | None:
        """The step shown (None before the first)."""
        return STEPS[self.step - 1] if 1 <= self.step <= len(STEPS) else None

    def go(self, n: int) -> None:
        """Show step ``n`` (1-based; 0 leaves the lesson); out-of-range numbers are clamped."""
        n = min(max(int(n), 0), len(STEPS))
        s = self.s
        with s.lock:
            s.stop_animation()
            self.step = n
            self.back.disabled = n <= 0
            self.next.disabled = n >= len(STEPS)
            self.next.label = "Next" if n else "Start"
            step = self.current
            if step is None:
                self._leave()
                return
            self.header.content = f"**Step {n} of {len(STEPS)}: {step.title}**"
            self.body.content = step.text
            self._want_fast(after_design_change=False)
            self.scene.set_display(serial=step.serial)
            s.leg.frame.visible = step.decart
            s.gizmo.visible = False  # the lesson drives the leg; the gizmo comes back when it is left
            self.scene.set_camera(step.view)
            try:
                clip = build_clip(s.design, step.clip, self._fast_duration())
            except DecartError as exc:  # a design whose legs cannot follow this step's motion: say so
                self.body.content = f"{step.text}\n\n**This design cannot show this step's motion:** {exc}"
                self.clip = None
                self.scene.highlight(step.parts)
                return
            self.clip = clip
            self._chart(clip if step.plot is not None else None)
            self.chart_folder.visible = self.chart is not None  # no empty "Chart" folder
            if step.clip == "fast_both":
                self.timeline.speed.value = "0.25×"  # type: ignore[misc]  # viser's setter
            self.timeline.load(clip, self._draw, caption=self._caption(step), repeats=3)
            self.scene.highlight(step.parts)  # after the first frame: the swing arc is drawn about its pose

    def _leave(self) -> None:
        self.header.content = START_TEXT
        self.body.content = ""
        self.fast_text.content = ""
        self.s.leg.frame.visible = True
        self.s.gizmo.visible = True
        self.scene.highlight(())
        self.scene.release_serial()
        if self.chart is not None:
            self.chart.remove()
            self.chart = None
        self.chart_folder.visible = False

    def _draw(self, k: int) -> None:
        """One clip sample: DecARt-S by an AnimationFrame event, then DecARt through the session's pose path."""
        clip = self.clip
        if clip is None:
            return
        if clip.q_serial is not None:
            joints = dict(zip(SERIAL_ACTUATED_JOINTS, (float(v) for v in clip.q_serial[k]), strict=True))
            self.s.events.publish(AnimationFrame(owner="lesson", frame=self.timeline.frames, serial_joints=joints))
        if clip.q_decart is not None:
            self.s.set_joints(clip.q_decart[k], source="animation")
        if self.chart is not None and self._chart_data is not None:  # the time cursor follows play and scrub
            self.chart.data = with_cursor(self._chart_data, k, *self._chart_range)

    def _caption(self, step: Step) -> str:
        text = f"*Watch:* {step.watch}"
        if step.clip == "fast_both" and not self.fast_s:
            text += "  \nUntil this design's FAST is in, the swing is replayed at 1.5 s."
        return text

    def _fast_duration(self) -> float | None:
        return self.fast_s.get("DecARt")

    # -- step 7: FAST of both legs for the tab's design ---------------------------------
    def _fast_step(self) -> bool:
        step = self.current
        return step is not None and step.clip == "fast_both"

    def _want_fast(self, after_design_change: bool) -> None:
        """At the FAST step: show this design's FAST, asking the FAST panel to run it when the tab has none."""
        if not self._fast_step():
            self.fast_text.content = ""
            return
        digest = self.s.design.digest()
        r = self.fast_run
        if r is None or r.design_digest != digest or (isinstance(r, FastFinished) and not self.fast_s):
            self.s.events.publish(FastWanted(design_digest=digest, after_design_change=after_design_change))
        self._show_fast()

    def _show_fast(self) -> None:
        """The FAST line of step 7, for the tab's current design only (never another design's numbers)."""
        if not self._fast_step():
            self.fast_text.content = ""
            return
        r, digest = self.fast_run, self.s.design.digest()
        if self.fast_s:
            parts = [f"{leg} **{self.fast_s[leg]:.3f} s**" for leg in LEGS if leg in self.fast_s]
            text = f"**FAST of this design** (this tab's run): {', '.join(parts)}."
            a, b = self.fast_s.get("DecARt"), self.fast_s.get("DecARt-S")
            if a and b:
                text += f" DecARt-S needs **{b / a:.2f}×** DecARt's time."
        elif r is not None and r.design_digest == digest and not isinstance(r, FastFinished):
            status = ", ".join(f"{leg} {r.status.get(leg, 'queued')}" for leg in LEGS)
            text = f"**FAST of this design: running** ({100 * r.progress:.0f} %): {status}."
        elif r is not None and r.design_digest == digest:
            text = f"**FAST of this design could not be computed:** {r.message or 'a leg failed'}."
        else:
            text = "**FAST of this design:** starting…"
        self.fast_text.content = text

    def _on_fast(self, e: FastUpdated) -> None:
        self.fast_run = e
        if e.design_digest != self.s.design.digest():
            return  # another design's run (the design changed since): never shown
        if isinstance(e, FastFinished):
            self.fast_s = {leg: float(r.fast_s) for leg, r in e.results.items() if r is not None and r.fast_s}
            if self._fast_step() and self.fast_s:
                self.go(self.step)  # replay the swing at this design's FAST duration, with the numbers
                return
        self._show_fast()

    def _on_design(self) -> None:
        self.fast_s = {}  # they were the old design's
        self._want_fast(after_design_change=True)

    def _chart(self, clip: ClipData | None) -> None:
        if self.chart is not None:
            self.chart.remove()
            self.chart = None
        self._chart_data = None
        if clip is None or not clip.series:
            return
        data = (np.asarray(clip.t_s, float), *(np.asarray(sr.values, float) for sr in clip.series))
        strokes = ROD_STROKES if clip.name == "rods_sweep" else LESSON_STROKES
        series = (
            {"label": "t [s]"},
            *({"label": sr.label + _style_note(clip, sr.label), "stroke": strokes[i % len(strokes)], "width": 2,
               **({"dash": [6, 4]} if sr.label.startswith("DecARt-S") else {})}
              for i, sr in enumerate(clip.series)),
            CURSOR_SERIES,
        )
        lo = min(float(np.min(v)) for v in data[1:])
        hi = max(float(np.max(v)) for v in data[1:])
        pad = 0.1 * max(hi - lo, 1e-3 if math.isfinite(hi) else 1.0)
        self._chart_data, self._chart_range = data, (lo - pad, hi + pad)
        k = max(self.timeline.index, 0) if self.timeline.clip is clip else 0
        with self.chart_folder:
            self.chart = self.s.gui.add_uplot(
                data=with_cursor(data, k, *self._chart_range), series=series,  # type: ignore[arg-type]
                title=clip.chart_title,  # uPlot series as dicts
                scales={"x": {"time": False, "auto": True}, "y": {"auto": False, "range": (lo - pad, hi + pad)}},
                aspect=1.6,
            )


def _style_note(clip: ClipData, label: str) -> str:
    """The line style in a legend label where a chart mixes them (DecARt-S dashed): uPlot's swatch cannot show it."""
    if not any(sr.label.startswith("DecARt-S") for sr in clip.series):
        return ""
    return " ╌╌ dashed" if label.startswith("DecARt-S") else " ── solid"
