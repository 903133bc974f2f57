"""The FAST swing replayed on the leg: the trial's joint trajectory, looping, as the session's animation.

It replays the latest finished run's ``FastResult.trajectory`` (the passing trial with
the shortest duration) of DecARt on the leg, and publishes DecARt-S's joints in each
:class:`~app.scene.events.AnimationFrame` for whichever view shows DecARt-S.
"""

from __future__ import annotations

import numpy as np

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.fast import FastResult

from ..events import AnimationFrame, FastFinished, LegName
from ..fast_text import Swing, swing_of
from ..session import Session

#: replay speeds: label -> swing seconds per wall-clock second
REPLAY_SPEEDS = {"1x": 1.0, "0.25x": 0.25, "0.1x": 0.1}
REPLAY_HOLD_S = 0.5  #: wall-clock pause at the end of each replayed swing [s]
REPLAY_FPS = 60.0


class FastReplay:
    """Loops the FAST swing of the latest finished run on the leg(s) until stopped (or another animation starts)."""

    def __init__(self, s: Session):
        """Keep the latest finished run's results (from the session's FAST events)."""
        self.s = s
        self.results: dict[LegName, FastResult | None] = {}
        self.frames = 0  #: frames drawn by the current replay
        s.events.subscribe(FastFinished, self._on_finished)

    def _on_finished(self, e: FastFinished) -> None:
        self.results = dict(e.results)

    @property
    def playing(self) -> bool:
        """Whether the session's animation is this replay."""
        return self.s.animation_owner == "fast_replay"

    def start(self, factor: float = 1.0) -> str | None:
        """Start looping at ``factor`` × real time; returns a note about what plays, None without a swing."""
        s = self.s
        with s.lock:
            main = swing_of(self.results.get("DecARt"))
            serial = swing_of(self.results.get("DecARt-S"))
        if main is None:
            return None
        order = [main.joints.index(j) for j in ACTUATED_JOINTS]
        q_main = main.q_rad[:, order]
        T = max(float(main.t_s[-1]), 0.0 if serial is None else float(serial.t_s[-1]))
        period = T / factor + REPLAY_HOLD_S  # wall-clock seconds per loop
        self.frames = 0

        def pose_at(sw: Swing, t: float) -> int:
            return min(int(np.searchsorted(sw.t_s, t)), len(sw.t_s) - 1)

        def frame(t_wall: float) -> bool:
            t_swing = min((t_wall % period) * factor, T)  # the hold at the end shows the last pose
            s.set_joints(q_main[pose_at(main, t_swing)], source="fast_replay")
            self.frames += 1
            joints = None
            if serial is not None:
                row = serial.q_rad[pose_at(serial, t_swing)]
                joints = {n: float(v) for n, v in zip(serial.joints, row, strict=True)}
            s.events.publish(AnimationFrame(owner="fast_replay", frame=self.frames, serial_joints=joints))
            return True

        s.animate("fast_replay", frame, duration_s=float("inf"), fps=REPLAY_FPS)
        note = f"Playing the FAST swing of DecARt (T = {main.duration_s:.3f} s)"
        if serial is not None:
            note += f" and of DecARt-S (T = {serial.duration_s:.3f} s) when it is shown (Teach tab)"
        return note

    def stop(self) -> None:
        """Stop the replay (only if it is what plays)."""
        with self.s.lock:
            if self.playing:
                self.s.stop_animation()
