"""The ankle rods drawn on the leg: front rods blue, rear rods red when active, grey when not; margins listed.

Every number comes from :func:`decart_kin.rods.solve_rods` (a :class:`~decart_kin.rods.RodState`);
the end points are in the ``hip_link`` frame, so the segments hang under that link's scene node.
Rods are drawn thick and ``DRAW_OUTSET_M`` outside their channel planes (y = ±lateral offset), so
the hip housing and the thigh do not hide them; each thigh and knee stage has a label naming
its loaded set and its margin to the dead centre. The panel has its own knee (leg-length) slider
and the named poses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import viser

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.errors import DecartError
from decart_kin.rods import MOTOR_NAMES, ROD_NAMES, ROD_SETS, RodState, solve_rods

from .events import DesignChanged, LessonFocus, PoseChanged
from .named_poses_box import NamedPosesBox
from .session import Session
from .target import PoseUpdate
from .theme import FRONT_BLUE, INACTIVE_GREY, REAR_RED

_LENGTH, _ROLL, _PITCH = (ACTUATED_JOINTS.index(j) for j in ("leg_length", "ankle_roll", "ankle_pitch"))
ROD_THICKNESS_M = 0.014  #: thick enough to see at the default camera
DRAW_OUTSET_M = 0.035  #: rods are drawn this far outside their channel plane (away from the links)
#: (label key, stage, channel, index of the front rod of the pair in ROD_NAMES)
STAGE_LABELS = (("thigh_a", "thigh", "a", 0), ("knee_a", "knee", "a", 2), ("thigh_b", "thigh", "b", 5),
                ("knee_b", "knee", "b", 7))


def drawn_points(endpoints: np.ndarray) -> np.ndarray:
    """(N, 2, 3) rod end points [m] as drawn: moved ``DRAW_OUTSET_M`` outward along y (channel a +y, b -y)."""
    pts = np.array(endpoints, dtype=np.float32).reshape(-1, 2, 3)
    side = np.sign(pts[:, :, 1:2])
    pts[:, :, 1:2] += DRAW_OUTSET_M * side
    return pts


def stage_text(state: RodState, front: int, stage: str, channel: str) -> str:
    """The label of one front/rear pair: which rod carries the load and its margin to the dead centre."""
    active = np.asarray(state.active).reshape(-1)
    margin = np.asarray(state.dead_centre_margin, float).reshape(-1)
    k = front if active[front] else front + 1
    which = "front" if k == front else "rear"
    return f"{stage} {channel.upper()}: {which} loaded, {math.degrees(margin[k]):.0f}° from dead centre"


def stage_labels(state: RodState, pts: np.ndarray) -> list[tuple[str, str, np.ndarray, bool]]:
    """(key, text, position [m] in ``hip_link``, shown) of each rod stage label at one pose.

    One label per thigh/knee pair at its loaded rod's middle, 3 cm outward (``pts`` (N, 2, 3): the drawn
    rods). When both channels read the same (no ankle roll) one label per stage says so ("A/B", on
    channel B, the side nearer the default side view) and channel A's is not shown.
    """
    active = np.asarray(state.active).reshape(-1)
    texts = {key: stage_text(state, front, stage, channel) for key, stage, channel, front in STAGE_LABELS}
    out: list[tuple[str, str, np.ndarray, bool]] = []
    for key, stage, channel, front in STAGE_LABELS:
        other = texts[f"{stage}_{'b' if channel == 'a' else 'a'}"]
        same = texts[key].split(":", 1)[1] == other.split(":", 1)[1]
        text = f"{stage} A/B:{texts[key].split(':', 1)[1]}" if same else texts[key]
        k = front if active[front] else front + 1
        mid = pts[k].mean(0) + np.array([0.0, 0.03 * np.sign(pts[k, 0, 1]), 0.0], np.float32)
        out.append((key, text, mid, not (same and channel == "a")))
    return out


def rod_colors(active: Sequence[bool], sets: Sequence[str] = ROD_SETS) -> np.ndarray:
    """(N, 2, 3) uint8 colours: active front blue, active rear red, inactive grey."""
    out = np.empty((len(active), 2, 3), dtype=np.uint8)
    for i, (a, s) in enumerate(zip(active, sets, strict=True)):
        out[i, :, :] = INACTIVE_GREY if not a else (FRONT_BLUE if s == "front" else REAR_RED)
    return out


def active_set(state: RodState) -> str:
    """The sets carrying the load at one pose ("front", "rear", "front and rear" or "none")."""
    active = np.asarray(state.active).reshape(-1)
    sets = sorted({s for s, a in zip(ROD_SETS, active, strict=True) if a})
    return " and ".join(sets) if sets else "none"


def rods_table(state: RodState) -> str:
    """A markdown table of every rod at one pose: load share (bold: carries the load), transmission, margin.

    Four short columns, so the table fits the control panel without wrapping or scrolling.
    """

    def deg(v: float) -> str:
        return "–" if not math.isfinite(v) else f"{math.degrees(v):.1f}°"

    active = np.asarray(state.active).reshape(-1)
    share = np.asarray(state.load_share, float).reshape(-1)
    trans = np.asarray(state.transmission_angle, float).reshape(-1)
    margin = np.asarray(state.dead_centre_margin, float).reshape(-1)
    lines = ["| rod | load | transm. | margin |", "|---|---|---|---|"]
    for k, name in enumerate(ROD_NAMES):
        load = "–" if not math.isfinite(share[k]) else f"{100 * share[k]:.0f}%"
        if active[k]:
            load = f"**{load}**"
        lines.append(f"| {name} | {load} | {deg(trans[k])} | {deg(margin[k])} |")
    motors = np.asarray(state.motor_angles, float).reshape(-1)
    lines.append("")
    lines.append("**Bold**: carries the load. *transm.*: rod-to-crank angle; *margin*: to a dead centre.  ")
    lines.append("Ankle motors [rad]: " + ", ".join(f"{m.rsplit('_', 1)[-1].upper()} {v:+.3f}"
                                                      for m, v in zip(MOTOR_NAMES, motors, strict=True)))
    return "\n".join(lines)


class RodsOverlay:
    """Draws the rods for every pose; with ``gui`` a panel shows the active set and every rod's margins."""

    def __init__(self, s: Session, gui: bool = True):
        """Subscribe to the session's poses; with ``gui`` add the panel's text to the current GUI container."""
        self.s = s
        self.segments: viser.LineSegmentsHandle | None = None
        self.show: viser.GuiCheckboxHandle | None = None
        self.summary: viser.GuiMarkdownHandle | None = None
        self.table: viser.GuiMarkdownHandle | None = None
        self.state: RodState | None = None  #: the linkage at the pose drawn last
        self._active: tuple[bool, ...] | None = None
        self.knee: viser.GuiSliderHandle | None = None
        self.labels: dict[str, viser.LabelHandle] = {}
        self._label_text: dict[str, str] = {}
        self._sync = False
        self.quiet = False  #: a lesson step about other parts: rods thin, stage labels hidden
        if gui:
            g = s.gui
            # Short texts: at 1280x720 the whole tab, table included, fits the panel without scrolling.
            g.add_markdown(
                "Rods carry the ankle motors' torque across the knee: **blue** front and **red** rear rods carry "
                "the load, **grey** ones idle. Bend the knee and watch the load change sets."
            )
            self.show = g.add_checkbox("Show rods", True, hint=(
                f"drawn {100 * DRAW_OUTSET_M:.1f} cm outside their planes so the links do not hide them; the "
                "labels give each stage's loaded rod and its margin to the dead centre"))
            self.show.on_update(lambda _: self._visibility())
            r = s.design.joints["leg_length"]
            self.knee = g.add_slider("Knee (leg length) [rad]", r.lower, r.upper, 0.001,
                                     min(max(s.q[_LENGTH], r.lower), r.upper),
                                     hint="bend the knee; the foot keeps its orientation")
            self.knee.on_update(lambda _: self._on_knee())
            self.poses = NamedPosesBox(s, "rods")
            self.summary = g.add_markdown("")
            self.table = g.add_markdown("")
        s.events.subscribe(PoseChanged, lambda e: self.on_pose(e.update))
        s.events.subscribe(DesignChanged, lambda _: self._forget_segments())
        s.events.subscribe(LessonFocus, self._on_focus)

    def _on_focus(self, e: LessonFocus) -> None:
        self.quiet = bool(e.parts) and "rods" not in e.parts
        if self.segments is not None:
            self.segments.thickness = 0.5 * ROD_THICKNESS_M if self.quiet else ROD_THICKNESS_M
        if self.state is not None and self.segments is not None:
            self._stage_labels(self.state, np.asarray(self.segments.points))

    def _visibility(self) -> None:
        with self.s.lock:
            if self.segments is not None and self.show is not None:
                self.segments.visible = bool(self.show.value)
                for h in self.labels.values():
                    h.visible = bool(self.show.value)
                if self.state is not None and self.segments is not None:
                    self._stage_labels(self.state, np.asarray(self.segments.points))

    def _forget_segments(self) -> None:
        self.segments = None  # its parent node went with the old leg
        self.labels, self._label_text = {}, {}
        if self.knee is not None:
            r = self.s.design.joints["leg_length"]
            self._sync = True
            try:
                self.knee.min, self.knee.max = r.lower, r.upper
            finally:
                self._sync = False

    def _on_knee(self) -> None:
        """The knee slider: change the leg-length joint, the ankle pitch following so the foot keeps its orientation."""
        if self._sync or self.knee is None:
            return
        with self.s.lock:
            q = list(self.s.q)
            v = float(self.knee.value)
            p = self.s.design.joints["ankle_pitch"]
            q[_PITCH] = min(max(q[_PITCH] + (v - q[_LENGTH]), p.lower), p.upper)  # the shin tilts by -leg_length
            q[_LENGTH] = v
        self.s.set_joints(q, source="joints")

    def on_pose(self, u: PoseUpdate) -> None:
        """Draw the rods at once (end points, colours when the activity changes); knee slider and table follow."""
        try:
            solved = solve_rods(self.s.design, u.q[_LENGTH], u.q[_ROLL], u.q[_PITCH])
        except DecartError as exc:
            if self.summary is not None:
                self.summary.content = f"Rod solver: {exc}"
            return
        pts = drawn_points(solved.endpoints)
        active = tuple(bool(x) for x in np.asarray(solved.active).reshape(-1))
        if self.segments is None or self.segments.points.shape != pts.shape:
            if self.segments is not None:
                self.segments.remove()
            self.segments = self.s.scene.add_line_segments(
                self.s.leg.node("hip_link") + "/rods",
                pts,
                rod_colors(active),
                thickness=0.5 * ROD_THICKNESS_M if self.quiet else ROD_THICKNESS_M,
                visible=True if self.show is None else bool(self.show.value),
            )
        else:
            self.segments.points = pts
            if active != self._active:
                self.segments.colors = rod_colors(active)
        self._active = active
        self.state = solved
        self._stage_labels(solved, pts)
        self.s.defer("rods", lambda: self._show(solved, u))

    def _stage_labels(self, solved: RodState, pts: np.ndarray) -> None:
        """Per thigh/knee pair a label at its loaded rod's middle: the set and its dead-centre margin.

        When both channels read the same (no ankle roll) one label per stage says so, on channel B (the side
        nearer the default side view); otherwise each channel has its own.
        """
        shown = (True if self.show is None else bool(self.show.value)) and not self.quiet
        for key, text, mid, own in stage_labels(solved, pts):
            visible = shown and own
            h = self.labels.get(key)
            if h is not None and not visible:  # a hidden label is not moved; it catches up when it shows again
                if h.visible:
                    h.visible = False
                continue
            if h is None:
                self.labels[key] = self.s.scene.add_label(
                    f"{self.s.leg.node('hip_link')}/rods_label_{key}", text,
                    position=(float(mid[0]), float(mid[1]), float(mid[2])),
                    visible=visible, font_screen_scale=0.75, anchor="center-left")
                self._label_text[key] = text
            else:
                h.position = (float(mid[0]), float(mid[1]), float(mid[2]))
                if self._label_text.get(key) != text:
                    h.text = text
                    self._label_text[key] = text
                if not h.visible:
                    h.visible = True

    def _show(self, solved: RodState, u: PoseUpdate) -> None:
        """The knee slider's read-out, the active set and the table of every rod (text thread).

        The slider reads the session's latest pose, not ``u``: a knee drag between the pose this was
        queued for and the flush must not be overwritten by the older value.
        """
        u = self.s.last or u
        if self.knee is not None and u.source != "joints":
            self._sync = True
            try:
                self.knee.value = min(max(u.q[_LENGTH], self.knee.min), self.knee.max)  # type: ignore[misc]  # viser's setter
            finally:
                self._sync = False
        if self.summary is not None:
            self.summary.content = (f"**Active set: {active_set(solved)}** "
                                    f"(residual {float(np.max(solved.residual)):.1e} m)")
        if self.table is not None:
            self.table.content = rods_table(solved)
