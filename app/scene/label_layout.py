"""Where each part label stands: a small search that keeps every label's text clear of the others in every view.

The labels' text has a constant size on screen (viser's screen-space labels), so how much room a
text takes in the scene grows with the camera's distance, i.e. with the leg's size (the presets
frame the leg), while the parts the labels name crowd at the hip by the design's own measures.
No fixed offsets serve every design, so the offsets come from a search over the design's
geometry, once per design (the labels then hang under their links: nothing is done per pose):

1. the parts' points in the leg's root frame at one or more poses (forward kinematics of the
   URDF's joint frames, as the scene draws them);
2. the views a person gets: the side, front and three-quarter presets with and without DecARt-S
   beside, and the Study tab's side view (:mod:`app.scene.study_map`);
3. for each label in turn, candidate anchors around its part (rows one text height apart, to
   the right of the part with the text running right, or to its left with the text ending
   there), nearest first; the first whose text box keeps :data:`PAD` clear of every label
   placed so far, in every view and pose, stays inside the part of the window the GUI panel
   leaves free, and (DecARt-S shown) on its own leg's side of the line between the legs.

The text box model: ~5 px a character and ~10 px a line at ``font_screen_scale`` 0.85, 75 deg
vertical field of view, 800 px high canvas (:data:`CHAR_W`, :data:`LINE_H`, in tan units).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import yourdfpy

from .camera import FOV_RAD, PANEL_FRACTION, CameraView, right_of

Anchor = Literal["center-left", "center-right"]
Vec = tuple[float, float, float]
#: Text box per character and per line [tan of the view angle] at font_screen_scale 0.85.
CHAR_W, LINE_H = 0.0096, 0.019
FONT_SCALE = 0.85  #: the part labels' font_screen_scale
#: Clearance kept between two text boxes [tan units] (a third of a line, ~3 px).
PAD = 0.34 * LINE_H
#: The window's aspect the presets are framed for (as :func:`app.scene.camera.preset_view`).
ASPECT = 1.6
#: Candidate rows above and below the part, and stand-offs [characters] beside it.
ROWS = 14
STANDOFFS = (3.0, 7.0, 12.0, 18.0)


@dataclass(frozen=True)
class LayoutView:
    """A view the labels must read in: the camera, where the leg's root stands, and its lane (DecARt-S shown).

    ``lane`` is a world point on the line between the two legs [m] and the side of it the leg's
    labels keep to (-1: left, +1: right on screen); None when only one leg is shown.
    """

    camera: CameraView
    root: Vec = (0.0, 0.0, 0.0)
    lane: tuple[Vec, int] | None = None


@dataclass(frozen=True)
class FixedText:
    """A text of the scene placed elsewhere (e.g. a rod stage's label) that the labels keep clear of.

    ``points`` holds its anchor [m] (world frame) at each pose of the layout; it is anchored centre-left.
    """

    text: str
    points: tuple[Vec, ...]
    font_scale: float = 0.75


@dataclass(frozen=True)
class Placed:
    """A label's place: anchor point [m] in its link's frame and which end of the text is there."""

    position: Vec
    anchor: Anchor


def _rot(axis: np.ndarray, a: float) -> np.ndarray:
    x, y, z = axis / np.linalg.norm(axis)
    c, s, C = math.cos(a), math.sin(a), 1.0 - math.cos(a)
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


def link_frames(urdf: yourdfpy.URDF, values: Mapping[str, float]) -> dict[str, np.ndarray]:
    """Every link's 4x4 pose in the leg's root frame at joint ``values`` [rad] (mimic joints follow their leader).

    The same composition the scene draws (each joint frame is its URDF origin turned about its axis);
    the URDF object is only read.
    """
    pending = list(urdf.joint_map.values())
    children = {j.child for j in pending}
    frames: dict[str, np.ndarray] = {j.parent: np.eye(4) for j in pending if j.parent not in children}
    while pending:
        rest = []
        for j in pending:
            if j.parent not in frames:
                rest.append(j)
                continue
            T = np.asarray(j.origin, float).copy() if j.origin is not None else np.eye(4)
            if j.type in ("revolute", "continuous"):
                if j.mimic is not None:
                    a = float(j.mimic.multiplier or 1.0) * float(values[j.mimic.joint]) + float(j.mimic.offset or 0.0)
                else:
                    a = float(values[j.name])
                R = np.eye(4)
                R[:3, :3] = _rot(np.asarray(j.axis, float), a)
                T = T @ R
            frames[j.child] = frames[j.parent] @ T
        if len(rest) == len(pending):
            raise ValueError(f"joints {[j.name for j in rest]} hang from no link of the chain")
        pending = rest
    return frames


class _Projector:
    """Screen coordinates [tan units] of world points for one camera (pinhole, z up)."""

    def __init__(self, cam: CameraView):
        self.c = np.asarray(cam.position, float)
        self.f = cam.direction
        self.r = right_of(self.f)
        self.u = np.cross(self.r, self.f)
        self.distance = float(np.linalg.norm(np.subtract(cam.look_at, cam.position)))

    def __call__(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = p - self.c
        depth = d @ self.f
        return (d @ self.r) / depth, (d @ self.u) / depth


def _boxes(pr: _Projector, w: np.ndarray, width: float, left_end: np.ndarray | bool,
           scale: float = 1.0) -> np.ndarray:
    """(n, 4) text boxes (x0, x1, y0, y1) [tan units] anchored at world points ``w`` (n, 3), ``width`` wide.

    ``left_end``: the anchor is the text's left end (else its right end); ``scale``: font size over the labels'.
    """
    sx, sy = pr(w)
    x0 = np.where(left_end, sx, sx - width)
    return np.column_stack([x0, x0 + width, sy - 0.5 * scale * LINE_H, sy + 0.5 * scale * LINE_H])


def _frame_limits() -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) [tan units] of the part of the window the GUI panel leaves free."""
    t = math.tan(0.5 * FOV_RAD)
    half_w = t * ASPECT
    return -half_w, half_w * (1.0 - 2.0 * PANEL_FRACTION), -t, t


def place_labels(texts: Mapping[str, str], parts: Mapping[str, tuple[str, Vec]],
                 poses: Sequence[Mapping[str, np.ndarray]], views: Sequence[LayoutView],
                 fixed: Sequence[FixedText] = (), hard_poses: int | None = None) -> dict[str, Placed]:
    """Place every label (in the order of ``texts``) so no two text boxes come within :data:`PAD` in any view.

    Args:
        texts: key -> label text (placement order: the most crowded parts first).
        parts: key -> (link, the point the label names [m] in that link's frame).
        poses: link frames (:func:`link_frames`) of each pose the labels must read at; the first is
            the pose the offsets are chosen in.
        views: the cameras (:class:`LayoutView`).
        fixed: other texts of the scene the labels keep clear of.
        hard_poses: how many of the first ``poses`` the texts must be clear in (default: all); in the
            others a clear place is preferred, one that overlaps there less next.

    Returns:
        key -> :class:`Placed`. A label with no clear candidate gets the one that overlaps least.
    """
    proj = [_Projector(v.camera) for v in views]
    scale = float(np.mean([p.distance for p in proj]))  # metres per tan unit at the leg
    right = np.sum([right_of(v.camera.direction) for v in views], axis=0)
    right = right / max(float(np.linalg.norm(right)), 1e-9)  # screen-right in every view
    pitch = 0.5 * (LINE_H + PAD) * max(p.distance for p in proj)  # half a text line at the farthest camera
    fx0, fx1, fy0, fy1 = _frame_limits()
    n_pv = len(poses) * len(views)
    placed: list[list[np.ndarray]] = [[] for _ in range(n_pv)]
    for ft in fixed:
        k = ft.font_scale / FONT_SCALE
        i = 0
        for point in ft.points:
            for pr in proj:
                placed[i].append(_boxes(pr, np.asarray(point, float)[None, :], k * CHAR_W * len(ft.text), True, k)[0])
                i += 1
    out: dict[str, Placed] = {}
    z = np.array([0.0, 0.0, 1.0])
    for key, text in texts.items():
        link, part = parts[key]
        p0 = poses[0][link]
        world0 = p0[:3, :3] @ np.asarray(part, float) + p0[:3, 3]
        width = CHAR_W * len(text)
        cands, anchors, costs = [], [], []
        for side, anchor in ((1.0, "center-left"), (-1.0, "center-right")):
            for k, standoff in enumerate(STANDOFFS):
                h = side * standoff * CHAR_W * scale * right
                for row in range(-ROWS, ROWS + 1):
                    cands.append(world0 + h + row * pitch * z)
                    anchors.append(anchor)
                    costs.append(abs(row) + 2.5 * k + (0.8 if side < 0 else 0.0))
        cw = np.array(cands)  # (n, 3) world, first pose
        local = (cw - p0[:3, 3]) @ p0[:3, :3]  # in the link frame
        left_end = np.array([a == "center-left" for a in anchors])
        worst_gap = np.full(len(cw), np.inf)  # in the hard poses
        soft = np.zeros(len(cw), int)  # (pose, view)s of the other poses where the text meets another
        bad = np.zeros(len(cw), int)  # views where the text leaves the free part of the window
        crossing = np.zeros(len(cw), bool)  # ... or crosses to the other leg's side
        i = 0
        n_hard = len(poses) if hard_poses is None else hard_poses
        for n, pose in enumerate(poses):
            T = pose[link]
            w = local @ T[:3, :3].T + T[:3, 3]
            for v, pr in zip(views, proj, strict=True):
                x0, x1, y0, y1 = _boxes(pr, w + np.asarray(v.root), width, left_end).T
                inside = (x0 >= fx0) & (x1 <= fx1) & (y0 >= fy0) & (y1 <= fy1)
                bad += ~inside
                if v.lane is not None:
                    point, keep = v.lane
                    lx, _ = pr(np.column_stack([np.full(len(w), point[0]), np.full(len(w), point[1]),
                                                w[:, 2] + v.root[2]]))
                    crossing |= (x1 > lx - 0.5 * PAD) if keep < 0 else (x0 < lx + 0.5 * PAD)
                if placed[i]:
                    B = np.array(placed[i])  # (m, 4)
                    g = np.maximum.reduce([B[None, :, 0] - x1[:, None], x0[:, None] - B[None, :, 1],
                                           B[None, :, 2] - y1[:, None], y0[:, None] - B[None, :, 3]])
                    if n < n_hard:
                        worst_gap = np.minimum(worst_gap, g.min(axis=1))
                    else:
                        soft += g.min(axis=1) < PAD
                i += 1
        clear = (worst_gap >= PAD) & ~crossing
        order = np.lexsort((np.array(costs), -np.minimum(worst_gap, PAD), bad + 10 * soft + 1000 * ~clear))
        best = int(order[0])
        out[key] = Placed(tuple(float(c) for c in local[best]), anchors[best])  # type: ignore[arg-type]
        # its boxes join the placed ones
        i = 0
        for pose in poses:
            T = pose[link]
            w = T[:3, :3] @ local[best] + T[:3, 3]
            for v, pr in zip(views, proj, strict=True):
                placed[i].append(_boxes(pr, (w + np.asarray(v.root))[None, :], width, bool(left_end[best]))[0])
                i += 1
    return out
