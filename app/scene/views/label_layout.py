"""Where each part label stands: a small search that keeps every label's text clear of the others in every view.

The labels' text has a constant size on screen (viser's screen-space labels), so how much room a
text takes in the scene grows with the camera's distance, i.e. with the leg's size (the presets
frame the leg), while the parts the labels name crowd at the hip by the design's own measures.
No fixed offsets serve every design, so the offsets come from a search over the design's
geometry, once per design (the labels then hang under their links: nothing is done per pose):

1. the parts' points in the leg's root frame at one or more poses (forward kinematics of the
   URDF's joint frames, as the scene draws them);
2. the views a person gets: the side, front and three-quarter presets with and without DecARt-S
   beside, and the Study tab's side view (:mod:`app.scene.study.map`);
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

from decart_kin.rotations import rodrigues

from ..camera import FOV_RAD, PANEL_FRACTION, CameraView, right_of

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
#: Candidates scored at a time, nearest first (the search stops at the first chunk with a clear place).
CHUNK = 64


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
                axis = np.asarray(j.axis, float)
                R[:3, :3] = rodrigues(axis / np.linalg.norm(axis), math.cos(a), math.sin(a))
                T = T @ R
            frames[j.child] = frames[j.parent] @ T
        if len(rest) == len(pending):
            raise ValueError(f"joints {[j.name for j in rest]} hang from no link of the chain")
        pending = rest
    return frames


class _Cameras:
    """Screen coordinates [tan units] of points in every view at once (pinhole cameras, z up)."""

    def __init__(self, views: Sequence[LayoutView]):
        cams = [v.camera for v in views]
        self.c = np.array([c.position for c in cams], float) - np.array([v.root for v in views], float)  # (V, 3)
        self.f = np.array([c.direction for c in cams])
        self.r = np.array([right_of(f) for f in self.f])
        self.u = np.cross(self.r, self.f)
        self.distance = np.linalg.norm(np.array([c.look_at for c in cams]) - np.array([c.position for c in cams]),
                                       axis=1)

    def project(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(sx, sy), each (P, V, n), of points ``w`` (P, n, 3) in the leg's root frame, in each view."""
        depth = w @ self.f.T - np.sum(self.c * self.f, axis=1)  # (P, n, V)
        sx = (w @ self.r.T - np.sum(self.c * self.r, axis=1)) / depth
        sy = (w @ self.u.T - np.sum(self.c * self.u, axis=1)) / depth
        return sx.transpose(0, 2, 1), sy.transpose(0, 2, 1)


def _boxes(sx: np.ndarray, sy: np.ndarray, width: float, left_end: np.ndarray | bool,
           scale: float = 1.0) -> np.ndarray:
    """Text boxes (..., 4) = (x0, x1, y0, y1) [tan units] anchored at screen points (sx, sy), ``width`` wide.

    ``left_end``: the anchor is the text's left end (else its right end); ``scale``: font size over the labels'.
    """
    x0 = np.where(left_end, sx, sx - width)
    return np.stack([x0, x0 + width, sy - 0.5 * scale * LINE_H, sy + 0.5 * scale * LINE_H], axis=-1)


def _score(local: np.ndarray, left_end: np.ndarray, width: float, T: np.ndarray, cams: _Cameras,
           roots: np.ndarray, lanes: list[tuple[int, np.ndarray, int]], Q: list[np.ndarray] | None,
           n_hard: int) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray]:
    """Rank candidate anchors ``local`` (n, 3) of a link posed at ``T`` (P, 4, 4): ((primary, gap) keys, boxes).

    primary: 1000 if the text meets a placed one (``Q``: x0, x1, y0, y1, each (P, V, 1, m)) in a hard pose
    or crosses to the other leg's side, plus 10 per (pose, view) of the other poses where it meets one, plus 1 per view
    where it leaves the free part of the window (0: a place clear everywhere). gap: minus the clearance
    (up to :data:`PAD`) in the hard poses. boxes: (P, V, n, 4).
    """
    fx0, fx1, fy0, fy1 = _frame_limits()
    w = np.einsum("pij,nj->pni", T[:, :3, :3], local) + T[:, None, :3, 3]  # (P, n, 3)
    sx, sy = cams.project(w)  # (P, V, n)
    B = _boxes(sx, sy, width, left_end)  # (P, V, n, 4)
    inside = (B[..., 0] >= fx0) & (B[..., 1] <= fx1) & (B[..., 2] >= fy0) & (B[..., 3] <= fy1)
    bad = (~inside).sum(axis=(0, 1))
    crossing = np.zeros(len(local), bool)
    for i, point, keep in lanes:
        lw = np.concatenate([np.broadcast_to(point[:2] - roots[i, :2], w.shape[:2] + (2,)), w[..., 2:]], axis=-1)
        lx = cams.project(lw)[0][:, i]  # (P, n): the line between the legs at each candidate's height
        crossing |= np.any((B[:, i, :, 1] > lx - 0.5 * PAD) if keep < 0 else (B[:, i, :, 0] < lx + 0.5 * PAD), axis=0)
    worst_gap, soft = np.full(len(local), np.inf), np.zeros(len(local), int)
    if Q is not None:
        b = [np.ascontiguousarray(B[..., i])[..., None] for i in range(4)]  # contiguous: ~3x faster than strided
        g = np.maximum(np.maximum(Q[0] - b[1], b[0] - Q[1]), np.maximum(Q[2] - b[3], b[2] - Q[3]))
        g = g.min(axis=3)  # (P, V, n): the clearance to the nearest placed text
        if n_hard:
            worst_gap = g[:n_hard].min(axis=(0, 1))
        soft = (g[n_hard:] < PAD).sum(axis=(0, 1))
    clear = (worst_gap >= PAD) & ~crossing
    return (bad + 10 * soft + 1000 * ~clear, -np.minimum(worst_gap, PAD)), B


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
    cams = _Cameras(views)
    scale = float(np.mean(cams.distance))  # metres per tan unit at the leg
    right = np.sum(cams.r, axis=0)
    right = right / max(float(np.linalg.norm(right)), 1e-9)  # screen-right in every view
    pitch = 0.5 * (LINE_H + PAD) * float(np.max(cams.distance))  # half a text line at the farthest camera
    n_hard = len(poses) if hard_poses is None else hard_poses
    roots = np.array([v.root for v in views], float)
    # the other leg's side: x of the line between the legs at each candidate's height is found per view
    lanes = [(i, np.asarray(v.lane[0], float), v.lane[1]) for i, v in enumerate(views) if v.lane is not None]
    placed: list[np.ndarray] = []  # each (P, V, 4)
    for ft in fixed:  # world points: seen from each camera as they are (not from the leg's root)
        k = ft.font_scale / FONT_SCALE
        w = np.asarray(ft.points, float)[:, None, :] - roots[None, :, :]  # (P, V, 3) as if in each leg's frame
        sx, sy = cams.project(w.reshape(len(poses) * len(views), 1, 3))
        sx = sx.reshape(len(poses), len(views), len(views))[:, np.arange(len(views)), np.arange(len(views))]
        sy = sy.reshape(len(poses), len(views), len(views))[:, np.arange(len(views)), np.arange(len(views))]
        placed.append(_boxes(sx, sy, k * CHAR_W * len(ft.text), True, k))
    # candidate offsets from the part (world, first pose), nearest first: rows up and down, text right or left
    side, n, row = (a.ravel() for a in np.meshgrid([1.0, -1.0], np.arange(len(STANDOFFS)), np.arange(-ROWS, ROWS + 1),
                                                   indexing="ij"))
    order = np.argsort(np.abs(row) + 2.5 * n + 0.8 * (side < 0), kind="stable")
    side, n, row = side[order], n[order], row[order]
    offsets = ((side * np.asarray(STANDOFFS)[n] * CHAR_W * scale)[:, None] * right[None, :]
               + (row * pitch)[:, None] * np.array([0.0, 0.0, 1.0])[None, :])
    left_end = side > 0  # text to the right: anchored at its left end
    out: dict[str, Placed] = {}
    for key, text in texts.items():
        link, part = parts[key]
        p0 = poses[0][link]
        world0 = p0[:3, :3] @ np.asarray(part, float) + p0[:3, 3]
        width = CHAR_W * len(text)
        T = np.array([pose[link] for pose in poses])  # (P, 4, 4)
        Q = None  # the placed texts' x0, x1, y0, y1, each (P, V, 1, m)
        if placed:
            stacked = np.stack(placed, axis=2)
            Q = [np.ascontiguousarray(stacked[..., i])[:, :, None, :] for i in range(4)]
        cw = world0 + offsets  # (n, 3) world, first pose
        local = (cw - p0[:3, 3]) @ p0[:3, :3]  # in the link frame
        keys, boxes = [], []
        for lo in range(0, len(cw), CHUNK):  # nearest first; stop at the first chunk with a place clear everywhere
            key_c, box_c = _score(local[lo:lo + CHUNK], left_end[lo:lo + CHUNK], width, T, cams, roots, lanes, Q,
                                  n_hard)
            keys.append(key_c)
            boxes.append(box_c)
            if np.any(key_c[0] == 0):
                break
        primary, gap_key = np.concatenate([k[0] for k in keys]), np.concatenate([k[1] for k in keys])
        best = int(np.lexsort((np.arange(len(primary)), gap_key, primary))[0])
        B = np.concatenate(boxes, axis=2)
        anchor: Anchor = "center-left" if left_end[best] else "center-right"
        x, y, z = (float(c) for c in local[best])
        out[key] = Placed((x, y, z), anchor)
        placed.append(B[:, :, best, :])  # its boxes join the placed ones
    return out
