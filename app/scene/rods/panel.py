"""The ankle rods drawn on the leg: front rods blue, rear rods red when active, grey when not; margins listed.

Every number comes from :func:`decart_kin.rods.solve_rods` (a :class:`~decart_kin.rods.RodState`);
the end points are in the ``hip_link`` frame; each rod is a rigid segment in its own frame under that link's
scene node, posed on every pose (:class:`RodLines`), so it moves with the leg in the same browser frame.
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

from ..events import DesignChanged, LessonFocus, PoseChanged
from ..named_poses import NamedPosesBox
from ..session import Session
from ..target import PoseUpdate
from ..theme import FRONT_BLUE, INACTIVE_GREY, REAR_RED
from ..views.rod_marks import DRAW_OUTSET_M, drawn_points, stage_labels

_LENGTH, _ROLL, _PITCH = (ACTUATED_JOINTS.index(j) for j in ("leg_length", "ankle_roll", "ankle_pitch"))
ROD_THICKNESS_M = 0.014  #: thick enough to see at the default camera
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


def _x_to(d: np.ndarray) -> tuple[float, float, float, float]:
    """The quaternion (wxyz) of the shortest rotation taking +x onto the unit vector ``d``."""
    c = float(d[0])
    if c < -1.0 + 1e-12:  # opposite: half a turn about z
        return (0.0, 0.0, 0.0, 1.0)
    w, v = 1.0 + c, np.cross((1.0, 0.0, 0.0), d)
    n = math.sqrt(w * w + float(v @ v))
    return (w / n, float(v[0]) / n, float(v[1]) / n, float(v[2]) / n)


class RodLines:
    """The rods as rigid segments, one scene frame per rod under the hip link, posed on every pose.

    A rod is rigid, so its segment is fixed in its own frame (from the origin along +x) and a pose moves
    only that frame (position and orientation): viser applies frame poses in the same browser frame as the
    leg's joints, while new segment points wait for a later frame (the rods hung at the previous pose's
    shape on the moving thigh). ``points`` (N, 2, 3) are the drawn end points in the hip-link frame.
    """

    def __init__(self, scene: viser.SceneApi, parent: str, pts: np.ndarray, colors: np.ndarray,
                 thickness: float, visible: bool):
        """Add the rods' group frame under ``parent`` (the hip link's node) and one frame and segment per rod."""
        self.scene = scene
        self.group = scene.add_frame(f"{parent}/rods", show_axes=False, visible=visible)
        self.frames: list[viser.FrameHandle] = []
        self.lines: list[viser.LineSegmentsHandle] = []
        self.lengths: list[float] = []
        self.points = np.array(pts, np.float32)
        for k, (a, b) in enumerate(self.points):
            length = float(np.linalg.norm(b - a))
            frame = scene.add_frame(f"{parent}/rods/rod_{k}", show_axes=False,
                                    position=(float(a[0]), float(a[1]), float(a[2])),
                                    wxyz=_x_to((b - a) / max(length, 1e-12)))
            self.frames.append(frame)
            self.lengths.append(length)
            self.lines.append(scene.add_line_segments(
                f"{parent}/rods/rod_{k}/line", np.array([[(0.0, 0.0, 0.0), (length, 0.0, 0.0)]], np.float32),
                colors[k:k + 1], thickness=thickness))

    @property
    def visible(self) -> bool:
        """Whether the rods are shown."""
        return bool(self.group.visible)

    @visible.setter
    def visible(self, value: bool) -> None:
        self.group.visible = value

    @property
    def thickness(self) -> float:
        """The rods' line width [m]."""
        return float(self.lines[0].thickness) if self.lines else 0.0

    @thickness.setter
    def thickness(self, value: float) -> None:
        for line in self.lines:
            line.thickness = value

    def set_colors(self, colors: np.ndarray) -> None:
        """(N, 2, 3) uint8 colours (:func:`rod_colors`)."""
        for k, line in enumerate(self.lines):
            line.colors = colors[k:k + 1]

    def set_points(self, pts: np.ndarray) -> None:
        """Pose every rod frame onto its end points (N, 2, 3) [m] in the hip-link frame."""
        self.points = np.array(pts, np.float32)
        for k, (a, b) in enumerate(self.points):
            length = float(np.linalg.norm(b - a))
            if abs(length - self.lengths[k]) > 1e-6:  # a rod is rigid; a solver that says otherwise is drawn
                self.lengths[k] = length
                self.lines[k].points = np.array([[(0.0, 0.0, 0.0), (length, 0.0, 0.0)]], np.float32)
            self.frames[k].position = (float(a[0]), float(a[1]), float(a[2]))
            self.frames[k].wxyz = _x_to((b - a) / max(length, 1e-12))

    def remove(self) -> None:
        """Remove the rods (their group frame and everything below it)."""
        self.group.remove()


class RodsOverlay:
    """Draws the rods for every pose; with ``gui`` a panel shows the active set and every rod's margins."""

    def __init__(self, s: Session, gui: bool = True):
        """Subscribe to the session's poses; with ``gui`` add the panel's text to the current GUI container."""
        self.s = s
        self.segments: RodLines | None = None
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
            if self.segments is not None:  # not left standing at an earlier pose, off the leg
                self.segments.visible = False
            for h in self.labels.values():
                h.visible = False
            self.state = None
            return
        pts = drawn_points(solved.endpoints)
        active = tuple(bool(x) for x in np.asarray(solved.active).reshape(-1))
        if self.segments is None or self.segments.points.shape != pts.shape:
            if self.segments is not None:
                self.segments.remove()
            self.segments = RodLines(
                self.s.scene, self.s.leg.node("hip_link"), pts, rod_colors(active),
                thickness=0.5 * ROD_THICKNESS_M if self.quiet else ROD_THICKNESS_M,
                visible=True if self.show is None else bool(self.show.value),
            )
        else:
            self.segments.set_points(pts)
            shown = True if self.show is None else bool(self.show.value)
            if self.segments.visible != shown:
                self.segments.visible = shown
            if active != self._active:
                self.segments.set_colors(rod_colors(active))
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
        T = self.s.leg.link_poses()["hip_link"]  # the labels hang under the leg's still root (see PartLabels)
        for key, text, mid_hip, own in stage_labels(solved, pts):
            mid = T[:3, :3] @ np.asarray(mid_hip, float) + T[:3, 3]
            visible = shown and own
            h = self.labels.get(key)
            if h is not None and not visible:  # a hidden label is not moved; it catches up when it shows again
                if h.visible:
                    h.visible = False
                continue
            if h is None:
                self.labels[key] = self.s.scene.add_label(
                    f"{self.s.leg.root}/rods_label_{key}", text,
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
