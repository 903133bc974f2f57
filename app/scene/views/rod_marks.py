"""The ankle rods as drawn: their points moved outside the links, and the label of each rod stage (no viser).

The Rods tab (:class:`app.scene.rods.panel.RodsOverlay`) draws them; the part labels
(:mod:`app.scene.views.labels`) keep clear of the stage labels.
"""

from __future__ import annotations

import math

import numpy as np

from decart_kin.rods import RodState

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
