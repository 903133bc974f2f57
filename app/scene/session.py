"""One browser tab's explorer: its own design, pose, leg and panels (two tabs never move each other's leg).

viser runs GUI callbacks on a thread pool, so every change goes through
``Session.lock``. The pose path (:meth:`Session.set_target` and
:meth:`Session.set_joints`) is what a slider callback runs; the benchmark times it.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import viser
import viser.transforms as vtf

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import Design
from decart_kin.errors import UnreachableTarget
from decart_kin.kinematics import forward_kinematics, ik_single, rpy_from_rotation

from ..state import ExplorerState
from .leg import LegView
from .urdf_scene import decart_urdf

#: Colours used across the scene (RGB 0..255).
FRONT_BLUE = (30, 100, 230)
REAR_RED = (220, 40, 40)
INACTIVE_GREY = (150, 150, 150)
TEXT_HZ = 20.0  #: rate of the deferred text and read-out updates [Hz]


@dataclass(frozen=True)
class Target:
    """A sole target: x forward, y left, height below the hip-pitch axis [m]; roll, pitch, yaw [rad]."""

    x: float = 0.0
    y: float = 0.0
    height: float = 0.6
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    def solve(self, design: Design) -> tuple[float, ...]:
        """The IK solution (raises UnreachableTarget)."""
        return ik_single(design, self.x, self.y, -self.height, self.roll, self.pitch, self.yaw)

    def toward(self, other: Target, s: float) -> Target:
        a, b = self.__dict__, other.__dict__
        return Target(**{k: a[k] + s * (b[k] - a[k]) for k in a})


def default_target(design: Design) -> Target:
    """A comfortable standing pose: the ankle at 80 % of the longest reach, the foot flat."""
    return Target(height=0.8 * design.ankle_reach_m[1] + design.l4)


@dataclass(frozen=True)
class PoseUpdate:
    """What a pose change produced (panels draw from it)."""

    q: tuple[float, ...]  #: actuated joints [rad], ACTUATED_JOINTS order
    reached: Target  #: the sole pose the leg is at
    requested: Target  #: what was asked for
    reachable: bool
    message: str  #: why not, when not reachable
    source: str  #: "sliders", "gizmo", "joints", "design", "animation", "init"


class Session:
    """The explorer of one tab (``target`` is a ``ClientHandle``; the benchmark passes the server)."""

    def __init__(self, target: viser.ClientHandle | viser.ViserServer, state: ExplorerState, *, panels: bool = True):
        self.target = target
        self.state = state
        self.scene = target.scene
        self.gui = target.gui
        self.lock = threading.RLock()
        self.design: Design = state.design
        self.closed = False
        self._pose_listeners: list[Callable[[PoseUpdate], None]] = []
        self._pending: dict[str, Callable[[], None]] = {}
        self._pending_lock = threading.Lock()
        self._flusher: threading.Thread | None = None
        self._design_listeners: list[Callable[[Design], None]] = []

        self._add_ground()
        self.leg = LegView(target, decart_urdf(self.design), "/leg")
        self.requested = default_target(self.design)
        self.reached = self.requested
        self.q = self.requested.solve(self.design)
        self.last: PoseUpdate | None = None

        self.gizmo = self.scene.add_transform_controls(
            "/foot_target", scale=0.18, line_width=3.0, depth_test=False, opacity=0.9
        )
        self.gizmo.on_update(self._on_gizmo)
        self.ghost = self.scene.add_icosphere("/unreachable_target", radius=0.025, color=(230, 30, 30), visible=False)

        self.panels: list = []
        if panels:
            from .panels import build_panels

            self.panels = build_panels(self)
        else:
            from .rods_overlay import RodsOverlay

            self.panels = [RodsOverlay(self, gui=False)]
        self.apply(self.q, self.requested, True, "", "init")

    # -- listeners ---------------------------------------------------------
    def on_pose(self, fn: Callable[[PoseUpdate], None]) -> None:
        self._pose_listeners.append(fn)

    def on_design(self, fn: Callable[[Design], None]) -> None:
        self._design_listeners.append(fn)

    def defer(self, key: str, fn: Callable[[], None]) -> None:
        """Run ``fn`` soon (within ~1/TEXT_HZ s) on the text thread; a newer ``fn`` with the same key replaces it.

        The pose path draws geometry at once and leaves text and slider read-outs to this
        thread, so a slider drag is not slowed by panels nobody reads at 100 Hz.
        """
        with self._pending_lock:
            self._pending[key] = fn
            if self._flusher is None:
                self._flusher = threading.Thread(target=self._flush_loop, name="decart-text", daemon=True)
                self._flusher.start()

    def _flush_loop(self) -> None:
        while not self.closed:
            time.sleep(1.0 / TEXT_HZ)
            self.flush()

    def flush(self) -> None:
        """Run the deferred text updates now."""
        with self._pending_lock:
            pending, self._pending = self._pending, {}
        if not pending:
            return
        with self.lock:
            if self.closed:
                return
            for fn in pending.values():
                fn()

    def notify(self, title: str, body: str, color: str = "red") -> None:
        add = getattr(self.target, "add_notification", None)
        if add is not None:
            add(title, body, auto_close_seconds=6.0, color=color)

    # -- the pose path -----------------------------------------------------
    def set_target(self, target: Target, source: str = "sliders") -> PoseUpdate:
        """Closed-form IK of a sole target; out of reach, the leg stops on the way at the boundary."""
        with self.lock:
            try:
                q = target.solve(self.design)
                return self.apply(q, target, True, "", source, requested=target)
            except UnreachableTarget as exc:
                reached, q = self._boundary(self.reached, target)
                return self.apply(q, reached, False, str(exc), source, requested=target)

    def _boundary(self, start: Target, goal: Target) -> tuple[Target, tuple[float, ...]]:
        """The last reachable target on the straight way from ``start`` (reachable) to ``goal`` (bisection)."""
        try:
            best_q = start.solve(self.design)
        except UnreachableTarget:  # the design changed under us: start from its standing pose
            start = default_target(self.design)
            best_q = start.solve(self.design)
        best, lo, hi = start, 0.0, 1.0
        for _ in range(14):
            mid = 0.5 * (lo + hi)
            t = start.toward(goal, mid)
            try:
                best_q, best, lo = t.solve(self.design), t, mid
            except UnreachableTarget:
                hi = mid
        return best, best_q

    def set_joints(self, q, source: str = "joints") -> PoseUpdate:
        """Pose by the six actuated joints [rad] (joint-space mode); the sole target follows by FK."""
        with self.lock:
            q = tuple(float(v) for v in q)
            fk = forward_kinematics(self.design, np.array(q))
            p, rpy = fk.position_m, fk.rpy_rad
            t = Target(float(p[0]), float(p[1]), float(-p[2]), float(rpy[0]), float(rpy[1]), float(rpy[2]))
            return self.apply(q, t, True, "", source, requested=t)

    def apply(
        self, q, reached: Target, reachable: bool, message: str, source: str, requested: Target | None = None
    ) -> PoseUpdate:
        """Draw a pose: the leg, the gizmo, the listeners (rods, teach overlays, GUI)."""
        with self.lock:
            if self.closed:
                return self.last  # type: ignore[return-value]
            q = tuple(float(v) for v in q)
            self.q, self.reached = q, reached
            self.requested = requested or reached
            self.leg.set_joints(dict(zip(ACTUATED_JOINTS, q, strict=False)))
            if source != "gizmo" or not reachable:
                self._place_gizmo(q)
            if reachable:
                self.ghost.visible = False
            else:
                r = self.requested
                self.ghost.position = (r.x, r.y, -r.height)
                self.ghost.visible = True
            upd = PoseUpdate(
                q=q, reached=reached, requested=self.requested, reachable=reachable, message=message, source=source
            )
            self.last = upd
            for fn in self._pose_listeners:
                fn(upd)
            return upd

    def _place_gizmo(self, q) -> None:
        fk = forward_kinematics(self.design, np.array(q))
        self.gizmo.position = fk.position_m
        self.gizmo.wxyz = vtf.SO3.from_matrix(fk.rotation).wxyz

    def _on_gizmo(self, event) -> None:
        g = event.target
        rpy = rpy_from_rotation(vtf.SO3(np.asarray(g.wxyz)).as_matrix())
        p = np.asarray(g.position)
        t = Target(float(p[0]), float(p[1]), float(-p[2]), float(rpy[0]), float(rpy[1]), float(rpy[2]))
        upd = self.set_target(t, source="gizmo")
        if getattr(event, "phase", "update") == "end" and not upd.reachable:
            with self.lock:
                self._place_gizmo(upd.q)  # snap back onto the leg

    def _add_ground(self) -> None:
        """The ground grid just below the stretched sole (re-added when the design changes the leg length)."""
        self.scene.add_grid(
            "/ground",
            width=2.0,
            height=2.0,
            cell_size=0.1,
            section_size=0.5,
            position=(0.0, 0.0, -self._ground_depth()),
        )

    # -- design ------------------------------------------------------------
    def set_design(self, design: Design) -> PoseUpdate:
        """Regenerate the leg from a new (validated) design and keep the pose if it is still reachable."""
        with self.lock:
            self.design = design
            self.leg.remove()
            self.leg = LegView(self.target, decart_urdf(design), "/leg")
            self._add_ground()
            for fn in self._design_listeners:
                fn(design)
            try:
                q = self.requested.solve(design)
                return self.apply(q, self.requested, True, "", "design")
            except UnreachableTarget:
                t = default_target(design)
                return self.apply(t.solve(design), t, True, "", "design")

    def _ground_depth(self) -> float:
        return self.design.ankle_reach_m[1] + self.design.l4 + 0.02

    def close(self) -> None:
        with self.lock:
            self.closed = True
        for p in self.panels:
            close = getattr(p, "close", None)
            if close is not None:
                close()

