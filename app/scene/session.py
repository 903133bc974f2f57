"""One browser tab's explorer: its design, pose, leg, animation and event bus (two tabs never move each other).

The server builds a :class:`Session` per tab, then the panels from it
(:func:`app.scene.panels.build_panels`); panels talk only through
``session.events`` (:mod:`app.scene.events`). viser runs GUI callbacks on a
thread pool, so every change goes through ``Session.lock`` (re-entrant); events
are published with it held. The pose path (:meth:`Session.set_target`,
:meth:`Session.set_joints`) is what a slider callback runs; the benchmark times it.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import viser
import viser.transforms as vtf

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import Design
from decart_kin.errors import UnreachableTarget
from decart_kin.kinematics import FKResult, forward_kinematics, rpy_from_rotation

from ..state import ExplorerState
from .animate import Animator
from .events import AnimationOwner, AnimationStopped, DesignChanged, EventBus, PoseChanged, SessionClosed
from .leg import LegView
from .quaternions import wxyz_from_matrix
from .target import PoseSource, PoseUpdate, Target, standing_pose
from .theme import UNREACHABLE_RED
from .urdf_scene import decart_urdf

TEXT_HZ = 20.0  #: rate of the deferred text and read-out updates [Hz]


class Session:
    """The explorer of one tab (``target`` is a ``ClientHandle``; the benchmark passes the server)."""

    def __init__(self, target: viser.ClientHandle | viser.ViserServer, state: ExplorerState):
        """Draw the ground, the leg at its standing pose and the foot gizmo; no panels (see ``build_panels``)."""
        self.target = target
        self.state = state
        self.scene = target.scene
        self.gui = target.gui
        self.lock = threading.RLock()
        self.events = EventBus()
        self.design: Design = state.design
        self.closed = False
        self._pending: dict[str, Callable[[], None]] = {}
        self._pending_lock = threading.Lock()
        self._flusher: threading.Thread | None = None
        self._animator = Animator()
        self._anim_owner: AnimationOwner | None = None
        self._anim_gen = 0

        self._add_ground()
        self.leg = LegView(target, decart_urdf(self.design), "/leg")
        self.requested, self.q = standing_pose(self.design)
        self.reached = self.requested
        self.last: PoseUpdate | None = None
        self.design_changes = 0  #: designs set since the tab opened
        self.design_set_s = 0.0  #: ``time.monotonic()`` when the latest :meth:`set_design` began (before the redraw)

        self.gizmo = self.scene.add_transform_controls(
            "/foot_target", scale=0.18, line_width=3.0, depth_test=False, opacity=0.9
        )
        self.gizmo.on_update(self._on_gizmo)
        self.ghost = self.scene.add_icosphere("/unreachable_target", radius=0.025, color=UNREACHABLE_RED,
                                              visible=False)

    def start(self) -> PoseUpdate:
        """Draw the first pose (after the panels subscribed, so they draw it too)."""
        return self.apply(self.q, self.requested, True, "", "init")

    # -- deferred text -------------------------------------------------------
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
        with self.lock, self.target.atomic():  # one wake-up of viser's event loop, not one per message
            if self.closed:
                return
            for fn in pending.values():
                fn()

    def notify(self, title: str, body: str, color: str = "red") -> None:
        """A pop-up notification in this tab (nothing when the session draws on the whole server)."""
        if isinstance(self.target, viser.ClientHandle):
            self.target.add_notification(title, body, auto_close_seconds=6.0, color=color)  # type: ignore[call-overload]

    # -- the one animation of the tab -----------------------------------------
    @property
    def animation_owner(self) -> AnimationOwner | None:
        """Who started the running animation (None when none runs)."""
        return self._anim_owner

    def animate(
        self,
        owner: AnimationOwner,
        frame: Callable[[float], bool | None],
        duration_s: float,
        fps: float = 30.0,
        done: Callable[[], None] | None = None,
    ) -> None:
        """Run ``frame(t_s)`` under the session lock at ``fps`` for ``duration_s``, stopping any other animation.

        Each frame's scene changes go to the browser as one batch. ``frame`` returning False
        ends the animation; ``done()`` runs when it reaches ``duration_s`` (not when stopped).
        An :class:`~app.scene.events.AnimationStopped` event reports every end.
        """
        with self.lock:
            self._end_animation(finished=False)
            self._anim_gen += 1
            gen = self._anim_gen
            self._anim_owner = owner

        def guarded(t: float) -> bool | None:
            with self.lock:
                if gen != self._anim_gen or self.closed:
                    return False
                with self.target.atomic():
                    return frame(t)

        def finish(finished: bool) -> None:
            with self.lock:
                if gen != self._anim_gen or self.closed:
                    return  # replaced or stopped: already reported
                if finished and done is not None:
                    done()
                self._end_animation(finished)

        self._animator.start(guarded, duration_s, fps=fps, done=finish)

    def stop_animation(self) -> None:
        """Stop the running animation, whoever started it (no-op when none runs)."""
        with self.lock:
            self._end_animation(finished=False)

    def _end_animation(self, finished: bool) -> None:
        owner = self._anim_owner
        if owner is None:
            return
        self._anim_owner = None
        self._anim_gen += 1
        self._animator.stop()
        self.events.publish(AnimationStopped(owner=owner, finished=finished))

    # -- the pose path -----------------------------------------------------
    def set_target(self, target: Target, source: PoseSource = "sliders") -> PoseUpdate:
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
            start, best_q = standing_pose(self.design)
        best, lo, hi = start, 0.0, 1.0
        for _ in range(14):
            mid = 0.5 * (lo + hi)
            t = start.toward(goal, mid)
            try:
                best_q, best, lo = t.solve(self.design), t, mid
            except UnreachableTarget:
                hi = mid
        return best, best_q

    def set_joints(self, q: Sequence[float], source: PoseSource = "joints") -> PoseUpdate:
        """Pose by the six actuated joints [rad] (joint-space mode); the sole target follows by FK.

        Typed joint values (source ``"joints"``) outside the design's joint ranges are clamped
        to them, and the pose says so (``clamped``, ``message``, not ``reachable``).
        """
        with self.lock:
            qt = tuple(float(v) for v in q)
            clamped: list[str] = []
            notes: list[str] = []
            if source == "joints":
                out = []
                for name, v in zip(ACTUATED_JOINTS, qt, strict=True):
                    r = self.design.joints[name]
                    c = min(max(v, r.lower), r.upper)
                    if c != v:
                        clamped.append(name)
                        notes.append(f"{name} {v:g} rad is outside its range [{r.lower:g}, {r.upper:g}] rad: "
                                     f"clamped to {c:g}")
                    out.append(c)
                qt = tuple(out)
            fk = forward_kinematics(self.design, np.array(qt))
            t = Target.from_fk(fk)
            return self.apply(qt, t, not clamped, "; ".join(notes), source, requested=t, clamped=tuple(clamped),
                              fk=fk)

    def apply(
        self,
        q: Sequence[float],
        reached: Target,
        reachable: bool,
        message: str,
        source: PoseSource,
        requested: Target | None = None,
        clamped: tuple[str, ...] = (),
        fk: FKResult | None = None,
    ) -> PoseUpdate:
        """Draw a pose: the leg, the gizmo, then a :class:`~app.scene.events.PoseChanged` event.

        Everything drawn for the pose (the leg and every listener's overlays) goes out as one batch.
        ``fk`` is the forward kinematics of ``q`` when the caller has it already (joint mode).
        """
        with self.lock, self.target.atomic():
            if self.closed and self.last is not None:
                return self.last
            qt = tuple(float(v) for v in q)
            self.q, self.reached = qt, reached
            self.requested = requested or reached
            self.leg.set_joints(dict(zip(ACTUATED_JOINTS, qt, strict=True)))
            if source != "gizmo" or not reachable:
                self._place_gizmo(qt, fk)
            if reachable or clamped:
                self.ghost.visible = False
            else:
                r = self.requested
                self.ghost.position = (r.x, r.y, -r.height)
                self.ghost.visible = True
            upd = PoseUpdate(q=qt, reached=reached, requested=self.requested, reachable=reachable,
                             message=message, source=source, clamped=clamped)
            self.last = upd
            self.events.publish(PoseChanged(upd))
            return upd

    def _place_gizmo(self, q: Sequence[float], fk: FKResult | None = None) -> None:
        if fk is None:
            fk = forward_kinematics(self.design, np.array(q))
        self.gizmo.position = tuple(fk.position_m)
        self.gizmo.wxyz = wxyz_from_matrix(fk.rotation)

    def _on_gizmo(self, event: Any) -> None:
        self.move_foot_target(event.target.position, event.target.wxyz, event.phase)

    def move_foot_target(self, position: Sequence[float] | np.ndarray, wxyz: Sequence[float] | np.ndarray,
                         phase: str = "update") -> PoseUpdate:
        """What a drag of the foot gizmo runs: IK to the gizmo's pose; at release out of reach it snaps back."""
        rpy = rpy_from_rotation(vtf.SO3(np.asarray(wxyz, float)).as_matrix())
        p = np.asarray(position, float)
        t = Target(float(p[0]), float(p[1]), float(-p[2]), float(rpy[0]), float(rpy[1]), float(rpy[2]))
        upd = self.set_target(t, source="gizmo")
        if phase == "end" and not upd.reachable:
            with self.lock:
                self._place_gizmo(upd.q)  # snap back onto the leg
        return upd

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
        """Regenerate the leg from a new (validated) design and keep the pose if it is still reachable.

        Stops the animation (it belongs to the old design), then publishes
        :class:`~app.scene.events.DesignChanged` before the new pose.
        """
        with self.lock:
            self.design_set_s = time.monotonic()
            try:  # the pose first: nothing is replaced unless the new design has one to show
                target = self.requested
                q = target.solve(design)
            except UnreachableTarget:
                target, q = standing_pose(design)
            urdf = decart_urdf(design)  # built before the old leg goes, too
            self._end_animation(finished=False)
            self.design = design
            self.design_changes += 1
            self.leg.remove()
            self.leg = LegView(self.target, urdf, "/leg")
            self._add_ground()
            self.events.publish(DesignChanged(design))
            return self.apply(q, target, True, "", "design")

    def _ground_depth(self) -> float:
        return self.design.ankle_reach_m[1] + self.design.l4 + 0.02

    def close(self) -> None:
        """The tab went: stop the animation and the text thread; a :class:`SessionClosed` event tells the panels."""
        with self.lock:
            self._end_animation(finished=False)
            self.closed = True
            self.events.publish(SessionClosed())
        self._animator.stop(wait=True)
