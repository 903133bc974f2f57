"""3D labels naming the leg's parts: motors, joints, leg axis, ankle path, geared knee and 4-bar (toggle "labels").

Each label is a child of the link it names, placed in that link's frame, so it moves
with the leg in the same scene update and costs nothing per frame. The leg axis and
the ankle path both lie on the hip link's -z axis (the ankle stays on the leg axis), so
their labels are children of the hip link too.

Each label names a point of its part, taken from the design (segment lengths, the
motors' places of :func:`app.scene.views.parts.motor_spots`, the rods' motor axes); where
its text stands is searched per design (:func:`app.scene.views.label_layout.place_labels`) so
no two texts meet in the side, front and three-quarter presets, with DecARt-S beside or
not, nor in the Study tab's side view. A label standing off its part has a thin leader
line back to it.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import viser

from decart_kin.conventions import ACTUATED_JOINTS, SERIAL_ACTUATED_JOINTS
from decart_kin.design import Design
from decart_kin.errors import DecartError
from decart_kin.models import design_urdf, serial_urdf
from decart_kin.poses import named_poses
from decart_kin.rods import solve_rods
from decart_kin.serial import serial_ik

from ..camera import PRESETS, frame_box, leg_box, preset_view
from ..target import Target, default_target
from .label_layout import FONT_SCALE, Anchor, FixedText, LayoutView, link_frames, place_labels
from .leg import LegView
from .map_place import SIDE, placement
from .parts import motor_spots
from .rod_marks import drawn_points, stage_labels

Vec = tuple[float, float, float]
LEADER_RGB = (90, 90, 90)
LEADER_WIDTH_M = 0.002
#: A label whose anchor is nearer its part than this [m] has no leader line.
LEADER_MIN_M = 0.03
#: The named poses (:func:`decart_kin.poses.named_poses`) DecARt's labels are also laid out in, after the
#: standing and the kept pose (which must read; these as well as they can): the knee's sweep the lesson's
#: length-only step plays.
SWEEP_POSES = ("stretched", "half_sitting", "crouched")
#: The Study tab's pictures [px] the layout allows for: the ratio map and the FAST lines
#: (:func:`decart_kin.study.picture.render_picture`: 6.4 x 4.8 and 7.6 x 4.4 in at 120 dpi).
STUDY_PICTURES_PX = ((768, 576), (912, 528))


@dataclass(frozen=True)
class LabelSpot:
    """A label: its key, text, the link it hangs on, the point it names [m] in that link's frame.

    ``position`` (same frame) and ``anchor`` are where its text stands (:func:`decart_labels`); a leader
    line joins ``part`` and ``position`` when they are apart.
    """

    key: str
    text: str
    link: str
    part: Vec
    position: Vec | None = None
    anchor: Anchor = "center-left"

    @property
    def leader(self) -> bool:
        """Whether the label stands off its part far enough to need a leader line."""
        return self.position is not None and float(np.linalg.norm(np.subtract(self.position, self.part))) > LEADER_MIN_M


def _motor(design: Design, name: str, serial: bool = False) -> Vec:
    return next(m.centre for m in motor_spots(design, serial) if m.name == name)


def decart_parts(design: Design) -> tuple[LabelSpot, ...]:
    """The labels of the DecARt leg and the points they name (not yet laid out), most crowded parts first."""
    l1, l2, l3 = design.l1, design.l2, design.l3
    lo, hi = design.ankle_reach_m
    spots = [
        LabelSpot("hip", "hip: yaw, roll and pitch axes meet", "hip_roll_link", (0.0, 0.0, 0.0)),
        LabelSpot("motor_pitch", "leg-pitch motor (swing)", "hip_roll_link", _motor(design, "leg_pitch_motor")),
        LabelSpot("motor_length", "leg-length motor", "hip_link", _motor(design, "leg_length_motor")),
        LabelSpot("joint_length", "leg-length joint", "hip_link", (0.0, 0.0, -l1)),
    ]
    if design.rods is not None:
        for ch in ("a", "b"):
            spots.append(LabelSpot(f"motor_ankle_{ch}", f"ankle motor {ch.upper()}", "hip_link",
                                   _motor(design, f"ankle_motor_{ch}")))
    spots += [
        LabelSpot("knee", "geared knee (two meshing gears)", "knee_link", (0.0, 0.0, -0.5 * l3)),
        LabelSpot("four_bar", "4-bar: parallel link", "parallel_bar", (0.0, 0.0, 0.5 * l2)),
        LabelSpot("leg_axis", "leg axis (hip-pitch axis to ankle)", "hip_link", (0.0, 0.0, -0.5 * lo)),
        LabelSpot("ankle_path", "ankle path (length motor only)", "hip_link", (0.0, 0.0, -0.5 * (lo + hi))),
        LabelSpot("ankle", "ankle: roll then pitch", "ankle_link", (0.0, 0.0, 0.0)),
    ]
    return tuple(spots)


def serial_parts(design: Design) -> tuple[LabelSpot, ...]:
    """The labels of DecARt-S (its merged ``thigh`` carries the motors; ``shin`` starts at the knee), not laid out."""
    return (
        LabelSpot("title", "DecARt-S (serial twin)", "hip_roll_link", (0.0, 0.0, 0.12)),
        LabelSpot("motor_pitch", "leg-pitch motor (swing)", "hip_roll_link", _motor(design, "leg_pitch_motor", True)),
        LabelSpot("motor_knee", "leg-length motor, drives the knee", "thigh", _motor(design, "leg_length_motor", True)),
        LabelSpot("knee", "knee joint (one axis)", "shin", (0.0, 0.0, 0.0)),
        LabelSpot("ankle", "ankle: roll then pitch", "ankle_link", (0.0, 0.0, 0.0)),
    )


def _reach(design: Design) -> float:
    return design.ankle_reach_m[1] + design.l4


def decart_views(design: Design) -> tuple[LayoutView, ...]:
    """The views DecARt's labels must read in: each preset alone and with DecARt-S beside; the Study side views."""
    reach = _reach(design)
    views = []
    for preset in PRESETS[:3]:
        views.append(LayoutView(preset_view(preset, reach, serial_shown=False)[0]))
        cam, offset = preset_view(preset, reach, serial_shown=True)
        views.append(LayoutView(cam, lane=((0.5 * offset[0], 0.5 * offset[1], 0.0), -1)))
    lo0, hi0 = leg_box(reach, None)
    for size in STUDY_PICTURES_PX:  # as StudyMap.frame_camera frames the leg and the map
        lo1, hi1 = placement(reach, size).box()
        views.append(LayoutView(frame_box(SIDE, np.minimum(lo0, lo1), np.maximum(hi0, hi1))))
    return tuple(views)


def serial_views(design: Design) -> tuple[LayoutView, ...]:
    """The views DecARt-S's labels must read in: each preset, DecARt-S beside DecARt, its labels on its side."""
    out = []
    for preset in PRESETS[:3]:
        cam, offset = preset_view(preset, _reach(design), serial_shown=True)
        out.append(LayoutView(cam, root=offset, lane=((0.5 * offset[0], 0.5 * offset[1], 0.0), 1)))
    return tuple(out)


def rod_stage_texts(design: Design, qs: Sequence[Sequence[float]],
                    poses: Sequence[dict[str, np.ndarray]]) -> tuple[FixedText, ...]:
    """The rod stages' labels (:class:`app.scene.rods.panel.RodsOverlay`) at each pose, as texts to keep clear of.

    The overlay's own rule (:func:`app.scene.views.rod_marks.stage_labels`); a pose the rods cannot take has none.
    """
    per_key: dict[str, list[tuple[str, Vec]]] = {}
    q = np.asarray(qs, float)
    try:
        batch = solve_rods(design, q[:, 3], q[:, 4], q[:, 5])  # every pose in one solve
    except DecartError:
        return ()
    for i, frames in enumerate(poses):
        active = np.asarray(batch.active[i]).reshape(-1)
        solved = dataclasses.replace(batch, active=active, dead_centre_margin=batch.dead_centre_margin[i])
        pts = drawn_points(batch.endpoints[i])
        T = frames["hip_link"]
        for key, text, mid, shown in stage_labels(solved, pts):
            if not shown:
                continue
            w = T[:3, :3] @ mid + T[:3, 3]
            per_key.setdefault(key, []).append((text, (float(w[0]), float(w[1]), float(w[2]))))
    out = []
    for items in per_key.values():  # the longest text a stage shows, at each pose it shows one
        if len(items) == len(poses):
            out.append(FixedText(max((t for t, _ in items), key=len), tuple(p for _, p in items)))
    return tuple(out)


def _laid_out(spots: tuple[LabelSpot, ...], poses: list[dict[str, np.ndarray]],
              views: tuple[LayoutView, ...], fixed: Sequence[FixedText] = (),
              hard_poses: int | None = None) -> tuple[LabelSpot, ...]:
    if not poses:
        raise ValueError("no pose to lay the labels out in")
    placed = place_labels({s.key: s.text for s in spots}, {s.key: (s.link, s.part) for s in spots}, poses, views,
                          fixed, hard_poses)
    return tuple(LabelSpot(s.key, s.text, s.link, s.part, placed[s.key].position, placed[s.key].anchor)
                 for s in spots)


def _targets(design: Design, targets: Sequence[Target] | None) -> list[Target]:
    out = [default_target(design)]
    out += [t for t in targets or () if t not in out]
    return out


def _decart_poses(design: Design, targets: Sequence[Target]) -> list[tuple[Target, tuple[float, ...]]]:
    """(target, DecARt's joints [rad]) of each target it reaches."""
    out = []
    for t in targets:
        try:
            out.append((t, tuple(t.solve(design))))
        except DecartError:
            continue
    return out


def layout_key(design: Design) -> tuple:
    """What the labels' layout depends on: the geometry, the joint ranges, the rods and the ankle motors' efforts.

    (The rod solver reads those efforts; masses and the other motors do not move a label: a change of them
    finds the layout of the design before it.)
    """
    efforts = tuple(design.motors[m].effort for m in ("ankle_motor_a", "ankle_motor_b") if m in design.motors)
    joints = tuple((k, j.lower, j.upper) for k, j in sorted(design.joints.items()))
    return design.geometry, joints, design.rods, efforts


@dataclass(frozen=True, eq=False)
class _SameLayout:
    """A design as a cache key: equal to every design with the same :func:`layout_key`."""

    design: Design

    def __hash__(self) -> int:
        return hash(layout_key(self.design))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _SameLayout) and layout_key(self.design) == layout_key(other.design)


def decart_labels(design: Design, targets: tuple[Target, ...] | None = None) -> tuple[LabelSpot, ...]:
    """The labels of the DecARt leg, laid out for its standing pose and the sole ``targets`` it reaches.

    Cached by :func:`layout_key`: a design differing only in masses or motor figures reuses the layout.
    """
    return _decart_labels(_SameLayout(design), targets)


def serial_labels(design: Design, targets: tuple[Target, ...] | None = None) -> tuple[LabelSpot, ...]:
    """The labels of DecARt-S, laid out for the standing pose and the sole ``targets`` both legs reach.

    They keep to DecARt-S's side of the line between the legs, and clear of DecARt's rod stage labels.
    Cached like :func:`decart_labels`.
    """
    return _serial_labels(_SameLayout(design), targets)


@functools.lru_cache(maxsize=64)
def _decart_labels(key: _SameLayout, targets: tuple[Target, ...] | None) -> tuple[LabelSpot, ...]:
    design = key.design
    urdf = design_urdf(design)
    qs = [q for _, q in _decart_poses(design, _targets(design, targets))]
    hard = len(qs)  # clear at the standing and the kept pose; as clear as can be over the knee's sweep
    qs += [tuple(p.joints) for p in named_poses(design) if p.name in SWEEP_POSES]
    poses = [link_frames(urdf, dict(zip(ACTUATED_JOINTS, q, strict=True))) for q in qs]
    fixed = rod_stage_texts(design, qs, poses) if design.rods is not None else ()
    return _laid_out(decart_parts(design), poses, decart_views(design), fixed, hard or None)


@functools.lru_cache(maxsize=64)
def _serial_labels(key: _SameLayout, targets: tuple[Target, ...] | None) -> tuple[LabelSpot, ...]:
    design = key.design
    urdf, durdf = serial_urdf(design), design_urdf(design)
    poses, qs, dposes = [], [], []
    for t, q in _decart_poses(design, _targets(design, targets)):
        try:
            qs_ = serial_ik(design, t.position_m, t.rpy_rad)
        except DecartError:
            continue
        poses.append(link_frames(urdf, dict(zip(SERIAL_ACTUATED_JOINTS, (float(v) for v in qs_), strict=True))))
        qs.append(q)
        dposes.append(link_frames(durdf, dict(zip(ACTUATED_JOINTS, q, strict=True))))
    if not poses:  # out of DecARt-S's reach: lay out at its joints' zero
        poses.append(link_frames(urdf, dict.fromkeys(SERIAL_ACTUATED_JOINTS, 0.0)))
    fixed = rod_stage_texts(design, qs, dposes) if design.rods is not None and qs else ()
    return _laid_out(serial_parts(design), poses, serial_views(design), fixed)


class PartLabels:
    """The labels of one leg view; ``set_visible`` is the "labels" toggle, :meth:`follow` moves them with the leg.

    Each text hangs under the leg's still root node, at its link's pose (:meth:`LegView.link_poses`) times its
    place in that link, recomputed in the same scene batch as every pose: a label under the moving link itself
    is drawn a browser frame behind its part (viser's label renderer reads the parent's world matrix before the
    frame's transforms are applied), and that frame stays on screen when no further one is drawn. Leader lines
    are plain geometry and stay under their links.
    """

    def __init__(self, scene: viser.SceneApi, leg: LegView, spots: tuple[LabelSpot, ...], visible: bool = True):
        """Add every label (and the leader line of a label standing off its part), placed at the leg's pose."""
        self.leg = leg
        self.spots = {s.key: s for s in spots}
        self.handles: dict[str, viser.LabelHandle] = {}
        self.leaders: dict[str, viser.LineSegmentsHandle] = {}
        poses = leg.link_poses()
        for s in spots:
            node = leg.node(s.link)
            self.handles[s.key] = scene.add_label(
                f"{leg.root}/teach_label_{s.key}",
                s.text,
                position=self._at(s, poses),
                visible=visible,
                font_screen_scale=FONT_SCALE,
                anchor=s.anchor,
            )
            if s.leader:
                self.leaders[s.key] = scene.add_line_segments(
                    f"{node}/teach_leader_{s.key}", np.array([[s.part, s.position]], np.float32),
                    np.array(LEADER_RGB, np.uint8), thickness=LEADER_WIDTH_M, visible=visible,
                )

    @staticmethod
    def _at(s: LabelSpot, poses: dict[str, np.ndarray]) -> Vec:
        T = poses[s.link]
        p = T[:3, :3] @ np.asarray(s.position if s.position is not None else s.part, float) + T[:3, 3]
        return (float(p[0]), float(p[1]), float(p[2]))

    def follow(self) -> None:
        """Move every label to its part at the pose the leg is drawn in (call in the pose's scene batch)."""
        poses = self.leg.link_poses()
        for key, h in self.handles.items():
            h.position = self._at(self.spots[key], poses)

    @property
    def texts(self) -> dict[str, str]:
        """Key -> text of every label (for tests and the panel's legend)."""
        return {k: h.text for k, h in self.handles.items()}

    def set_visible(self, visible: bool, only: tuple[str, ...] | None = None) -> None:
        """Show or hide the labels; with ``only``, show just those keys (a lesson step's parts)."""
        for k, h in self.handles.items():
            h.visible = visible and (only is None or k in only)
            if k in self.leaders:
                self.leaders[k].visible = h.visible

    def remove(self) -> None:
        """Remove the labels."""
        for h in self.handles.values():
            h.remove()
        for line in self.leaders.values():
            line.remove()
