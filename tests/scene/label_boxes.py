"""The screen-box model of the label tests: each 3D label as the text box a camera preset shows.

A label is a box anchored at its position (``center-left``: the text runs right of it; ``center-right``: left of
it), ~5 px a character and ~10 px high at the default 75 deg field of view in an 800 px high canvas, seen through a
pinhole camera with z up. Anchors are composed from the scene's own nodes (the leg's root and joint frames, as
sent), not from the layout code.
"""

from __future__ import annotations

import numpy as np
import viser.transforms as vtf

#: [tan of the view angle] per character and per line, for a label drawn at ``font_screen_scale`` 0.85.
CHAR_W, LINE_H = 0.0096, 0.019
FONT_SCALE = 0.85


def se3(handle) -> vtf.SE3:
    """A scene node's pose relative to its parent, as sent."""
    return vtf.SE3.from_rotation_and_translation(vtf.SO3(np.asarray(handle.wxyz, float)),
                                                 np.asarray(handle.position, float))


def anchors(leg, labels) -> dict[str, np.ndarray]:
    """Each label's anchor in the world, composed from the scene's own nodes (the leg root, its joint frames)."""
    nodes = {leg.frame.name: leg.frame, **{h.name: h for _, h in leg.joint_frames}}
    out = {}
    for key, h in labels.handles.items():
        T = vtf.SE3.identity()
        parts = h.name.split("/")
        for i in range(2, len(parts)):
            prefix = "/".join(parts[:i])
            if prefix in nodes:
                T = T @ se3(nodes[prefix])
        out[key] = T @ np.asarray(h.position, float)
    return out


def shown_boxes(view, legs) -> dict[str, tuple[float, float, float, float]]:
    """Prefixed key -> text box seen from ``view`` of every visible label of ``legs`` ((prefix, leg, labels) each)."""
    pts, texts, anchor, scale = {}, {}, {}, {}
    for prefix, leg, labels in legs:
        for key, x in anchors(leg, labels).items():
            h = labels.handles[key]
            if h.visible:
                k = prefix + key
                pts[k], texts[k], anchor[k], scale[k] = x, h.text, h.anchor, h.font_screen_scale
    return screen_boxes(view, pts, texts, anchor, scale)


def screen_boxes(view, points: dict[str, np.ndarray], texts: dict[str, str], anchor: dict[str, str],
                 scale: dict[str, float] | None = None) -> dict[str, tuple[float, float, float, float]]:
    """Key -> (x0, x1, y0, y1) [tan units] of each label's text box seen from ``view`` (a CameraView)."""
    c = np.asarray(view.position, float)
    f = np.asarray(view.look_at, float) - c
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    boxes = {}
    for key, x in points.items():
        d = x - c
        sx, sy = d @ r / (d @ f), d @ u / (d @ f)
        k = (scale or {}).get(key, FONT_SCALE) / FONT_SCALE
        w, h = CHAR_W * k * len(texts[key]), LINE_H * k
        x0 = sx - w if anchor[key] == "center-right" else sx
        boxes[key] = (x0, x0 + w, sy - h / 2, sy + h / 2)
    return boxes


def gap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """The clearance [tan units] between two boxes: > 0 apart (the larger of the x and y gaps), <= 0 overlapping."""
    return max(b[0] - a[1], a[0] - b[1], b[2] - a[3], a[2] - b[3])
