"""The ankle rods drawn on the leg: front rods blue, rear rods red when active, grey when not; margins listed.

Every number comes from :func:`decart_kin.rods.solve_rods`; the end points are in
the ``hip_link`` frame, so the segments hang under that link's scene node.
"""

from __future__ import annotations

import math

import numpy as np

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.errors import DecartError

from .. import lib
from .session import FRONT_BLUE, INACTIVE_GREY, REAR_RED, PoseUpdate, Session

_LENGTH, _ROLL, _PITCH = (ACTUATED_JOINTS.index(j) for j in ("leg_length", "ankle_roll", "ankle_pitch"))


def rod_colors(rods: list[dict]) -> np.ndarray:
    """(N, 2, 3) uint8 colours: active front blue, active rear red, inactive grey."""
    out = np.empty((len(rods), 2, 3), dtype=np.uint8)
    for i, r in enumerate(rods):
        c = INACTIVE_GREY if not r.get("active") else (FRONT_BLUE if r.get("set") == "front" else REAR_RED)
        out[i, :, :] = c
    return out


def rod_points(rods: list[dict]) -> np.ndarray:
    """(N, 2, 3) end points [m] of each rod."""
    return np.asarray([np.asarray(r["endpoints"], dtype=float).reshape(2, 3) for r in rods], dtype=np.float32)


def active_set(rods: list[dict]) -> str:
    sets = sorted({r["set"] for r in rods if r.get("active")})
    return " and ".join(sets) if sets else "none"


class RodsOverlay:
    """Draws the rods for every pose; with ``gui`` a panel shows the active set and every rod's margins."""

    def __init__(self, s: Session, gui: bool = True):
        self.s = s
        self.available = lib.available("rods")
        self.segments = None
        self.show = None
        self.table = None
        self.state: dict | None = None
        self._sets: list[str] | None = None
        self._active: tuple[bool, ...] | None = None
        if gui:
            g = s.gui
            if not self.available:
                g.add_markdown("**Rods: not available yet** — the rod solver (`decart_kin.rods`) is not in this build.")
            else:
                g.add_markdown(
                    "The two ankle motors sit above the knee; rods carry their torque to the foot. "
                    "**Blue**: front rods carrying the load, **red**: rear rods carrying the load, "
                    "**grey**: idle. Bend the knee (height slider) and watch the load move from one set to the other."
                )
                self.show = g.add_checkbox("Show rods", True)
                self.show.on_update(lambda _: self._visibility())
            self.summary = g.add_markdown("")
            self.table = g.add_markdown("")
        else:
            self.summary = None
        s.on_pose(self.on_pose)
        s.on_design(self.on_design)

    def _visibility(self) -> None:
        with self.s.lock:
            if self.segments is not None and self.show is not None:
                self.segments.visible = bool(self.show.value)

    def on_design(self, _design) -> None:
        self.segments = None  # its parent node went with the old leg
        self._sets = None

    def on_pose(self, u: PoseUpdate) -> None:
        """Draw the rods at once (end points, colours when the activity changes); the table follows later."""
        if not self.available:
            return
        try:
            solved = lib.solve_rods(self.s.design, u.q[_LENGTH], u.q[_ROLL], u.q[_PITCH])
        except DecartError as exc:
            if self.summary is not None:
                self.summary.content = f"Rod solver: {exc}"
            return
        if self._sets is None:  # which set each rod belongs to: fixed by the linkage, read once
            self._sets = [r["set"] for r in solved.to_dict()["rods"]]
        pts = np.asarray(solved.endpoints, dtype=np.float32).reshape(-1, 2, 3)
        active = tuple(bool(x) for x in np.asarray(solved.active).reshape(-1))
        if self.segments is None or self.segments.points.shape != pts.shape:
            if self.segments is not None:
                self.segments.remove()
            self.segments = self.s.scene.add_line_segments(
                self.s.leg.node("hip_link") + "/rods",
                pts,
                self._colors(active),
                thickness=0.008,
                visible=True if self.show is None else bool(self.show.value),
            )
        else:
            self.segments.points = pts
            if active != self._active:
                self.segments.colors = self._colors(active)
        self._active = active
        self.s.defer("rods", lambda: self._show(solved))

    def _colors(self, active: tuple[bool, ...]) -> np.ndarray:
        return rod_colors([{"active": a, "set": s} for a, s in zip(active, self._sets, strict=True)])

    def _show(self, solved) -> None:
        """The active set and the table of every rod (text thread)."""
        state = lib.jsonable(solved.to_dict())
        self.state = state
        if self.summary is not None:
            residual = float(state.get("residual") or 0.0)
            self.summary.content = f"**Active set: {active_set(state['rods'])}** (residual {residual:.1e} m)"
        if self.table is not None:
            self.table.content = rods_table(state)


def rods_table(state: dict) -> str:
    def deg(v) -> str:
        return "–" if v is None else f"{math.degrees(float(v)):.1f}°"

    lines = ["| rod | set | active | load | transmission | dead-centre margin |", "|---|---|---|---|---|---|"]
    for r in state["rods"]:
        share = r.get("load_share")
        lines.append(
            f"| {r['name']} | {r['set']} | {'yes' if r.get('active') else 'no'} | "
            f"{'–' if share is None else f'{100 * float(share):.0f} %'} | {deg(r.get('transmission_angle_rad'))} | "
            f"{deg(r.get('dead_centre_margin_rad'))} |"
        )
    motors = state.get("motor_angles")
    if motors is not None:
        vals = motors.items() if isinstance(motors, dict) else enumerate(motors)
        lines.append("")
        lines.append("Ankle motor angles: " + ", ".join(f"{k}: {float(v):+.3f} rad" for k, v in vals))
    return "\n".join(lines)
