"""Play/pause, a time scrubber and a speed for the session's one animation, and the caption that describes it.

A :class:`Timeline` plays a :class:`~app.scene.teach.clips.ClipData` through the
session's animator (:meth:`app.scene.session.Session.animate`): each tick advances the
playhead by the elapsed time times the speed (not at all while paused) and, when the
sample to show changed, calls the ``draw(k)`` it was given, inside the session's
atomic batch, so the leg and every overlay change in one scene update. Dragging the
scrubber draws the sample at that time at once (also in one batch). When the
animation ends (its repeats done, Stop, another animation, a design change) the
caption is cleared and ``on_end`` runs.
"""

from __future__ import annotations

from collections.abc import Callable

from ..events import AnimationOwner, AnimationStopped
from ..session import Session
from .clips import ClipData

SPEEDS: dict[str, float] = {"0.25×": 0.25, "0.5×": 0.5, "1×": 1.0, "2×": 2.0}
FPS = 30.0
_FOREVER_S = 24 * 3600.0  #: the animator's duration: the timeline ends the animation itself


class Timeline:
    """The controls and the playhead of one panel's animations."""

    def __init__(self, s: Session, owner: AnimationOwner):
        """Add the controls to the current GUI container of ``s``."""
        self.s = s
        self.owner: AnimationOwner = owner
        g = s.gui
        self.play = g.add_button("Play / pause", hint="pause and resume the animation")
        self.scrub = g.add_slider("Time [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0,
                                  hint="drag to any moment of the animation")
        self.speed = g.add_dropdown("Speed", tuple(SPEEDS), initial_value="1×")
        self.caption = g.add_markdown("")
        self.clip: ClipData | None = None
        self.t = 0.0  #: the playhead [s]
        self.playing = False
        self.index = -1  #: the sample drawn last
        self.frames = 0  #: frames drawn since :meth:`load` (ticks that drew something, scrubs included)
        self.repeats = 2
        self._loops = 0
        self._draw: Callable[[int], object] | None = None
        self._on_end: Callable[[bool], object] | None = None
        self._ran_out = False
        self._sync = False
        self._last_wall: float | None = None
        self.play.on_click(lambda _: self.toggle())
        self.scrub.on_update(lambda _: self._on_scrub())
        s.events.subscribe(AnimationStopped, self._on_stopped)

    # -- loading and playing ---------------------------------------------------
    def load(self, clip: ClipData, draw: Callable[[int], object], caption: str = "", *, repeats: int = 2,
             autoplay: bool = True, on_end: Callable[[bool], object] | None = None,
             owner: AnimationOwner | None = None) -> None:
        """Show ``clip`` at t = 0 (drawn at once) and, with ``autoplay``, play it ``repeats`` times.

        ``owner`` names the animation for the session (default: the timeline's own). ``on_end(finished)`` runs
        when the animation ends: ``finished`` is True when it played its repeats, False when it was stopped.
        """
        with self.s.lock:
            self.s.stop_animation()
            self.owner = owner or self.owner
            self.clip, self._draw, self._on_end = clip, draw, on_end
            self.repeats, self._loops = max(1, repeats), 0
            self.t, self.index, self.frames, self._ran_out = 0.0, -1, 0, False
            self._set_scrub(0.0, clip.duration_s)
            self.caption.content = caption
            self._show(0.0)
            if autoplay:
                self._start()

    def _start(self) -> None:
        self.playing = True
        self._last_wall = None
        self.s.animate(self.owner, self._tick, duration_s=_FOREVER_S, fps=FPS)

    def toggle(self) -> None:
        """Pause a playing clip, or play a paused or ended one (from the start when it was at its end)."""
        with self.s.lock:
            if self.clip is None:
                return
            if self.playing and self.s.animation_owner == self.owner:
                self.playing = False
                # The playhead rests on the time the scrubber shows (rounded to its step), so a paused leg is
                # always the sample of the scrubber's value: typing that value again (which viser does not even
                # report, the value being unchanged) or any time in the same sample leaves it as it is, correctly.
                self.t = min(max(float(self.scrub.value), 0.0), self.clip.duration_s)
                with self.s.target.atomic():
                    self._show(self.t)
                return
            if self.t >= self.clip.duration_s:
                self.t, self._loops = 0.0, 0
            self._ran_out = False
            if self.s.animation_owner != self.owner:
                self._start()
            else:
                self.playing, self._last_wall = True, None

    def stop(self) -> None:
        """End the animation (the caption is cleared by the end event)."""
        with self.s.lock:
            if self.s.animation_owner == self.owner:
                self.s.stop_animation()
            else:
                self.playing = False

    def seek(self, t_s: float) -> int:
        """Draw the sample at ``t_s`` [s] now, in one scene batch; returns its index (the playhead moves there)."""
        with self.s.lock:
            if self.clip is None:
                return -1
            self.t = min(max(float(t_s), 0.0), self.clip.duration_s)
            self._set_scrub(self.t)
            with self.s.target.atomic():
                self._show(self.t)
            return self.index

    # -- the animator's tick (under the session lock, inside target.atomic()) ------
    def _tick(self, wall_t: float) -> bool:
        clip = self.clip
        if clip is None:
            return False
        if self.playing:
            speed = SPEEDS.get(str(self.speed.value), 1.0)
            dt = 0.0 if self._last_wall is None else wall_t - self._last_wall
            self.t += speed * dt
            if self.t > clip.duration_s:
                self._loops += 1
                if self._loops >= self.repeats:
                    self.t = clip.duration_s
                    self._show(self.t)
                    self._set_scrub(self.t)
                    self.playing = False
                    self._ran_out = True
                    return False  # ends the animation: the caption goes with it
                self.t -= clip.duration_s
            self._set_scrub(self.t)
        self._last_wall = wall_t
        self._show(self.t)
        return True

    def _show(self, t: float) -> None:
        clip, draw = self.clip, self._draw
        if clip is None or draw is None:
            return
        k = clip.index_at(t)
        if k != self.index:
            self.index = k
            self.frames += 1
            draw(k)

    def _set_scrub(self, t: float, maximum: float | None = None) -> None:
        self._sync = True
        try:
            if maximum is not None:
                self.scrub.max = max(maximum, 0.01)
            self.scrub.value = round(min(t, self.scrub.max), 2)  # type: ignore[misc]  # viser's setter
        finally:
            self._sync = False

    def _on_scrub(self) -> None:
        if self._sync:
            return
        self.seek(float(self.scrub.value))

    def _on_stopped(self, e: AnimationStopped) -> None:
        if e.owner != self.owner:
            return
        self.playing = False
        self.caption.content = ""  # the text that described the animation goes with it
        finished, self._ran_out = self._ran_out, False
        if self._on_end is not None:
            self._on_end(finished)

    def close(self) -> None:
        """Forget the clip (the session's close stops the animation)."""
        self.clip = None
