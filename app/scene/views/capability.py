"""Capability views drawn at the foot: velocity ellipsoid, force polytope, reachable region (DecARt and DecARt-S).

Numbers come from :func:`decart_kin.capability.capability` (at the ankle, the point on
the leg axis) and :func:`decart_kin.reachable.reachable_region` (flat foot). Drawing
scales are fixed so the two legs compare by eye: ``VELOCITY_SCALE`` metres of scene
per m/s, ``FORCE_SCALE`` metres per newton. The ellipsoid is one icosphere scaled
along its axes (a transform, no new geometry per pose); the polytope is a small mesh
re-sent per pose; the region is a point cloud of its boundary nodes, sent once per
design. Each leg's drawings hang under that leg's root frame (DecARt-S moves with its
placement).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
import viser

from decart_kin.capability import (
    FootNumbers,
    foot_numbers,
    force_polytope,
    joint_limits,
    point_jacobian,
    velocity_ellipsoid,
)
from decart_kin.design import Design
from decart_kin.errors import DecartError
from decart_kin.reachable import reachable_region

from ..quaternions import wxyz_from_matrix
from ..theme import ELLIPSOID_RGB, POLYTOPE_RGB, REACH_DECART_RGB, REACH_SERIAL_RGB

View = Literal["none", "velocity", "force", "reach"]
VIEWS: tuple[View, ...] = ("none", "velocity", "force", "reach")
VIEW_LABELS: dict[View, str] = {
    "none": "None",
    "velocity": "Velocity ellipsoid",
    "force": "Force polytope",
    "reach": "Reachable foot region",
}
VELOCITY_SCALE = 0.012  #: [m of scene per m/s]: 20 m/s draws as 0.24 m
FORCE_SCALE = 0.0004  #: [m of scene per N]: 500 N draws as 0.2 m
LegKind = Literal["decart", "serial"]

EXPLAIN: dict[View, str] = {
    "none": "",
    "velocity": (
        "**Velocity ellipsoid** (blue, at the ankle): every foot velocity the motors can give when each turns "
        "within its speed limit (the ellipsoid of J·diag(q̇max), 1 m/s = {vs:.0f} mm). Long where the foot is fast."
    ),
    "force": (
        "**Force polytope** (orange, at the ankle): every foot force the motors can hold, each within its torque "
        "limit (|Jᵀf| ≤ τmax, 100 N = {fs:.0f} mm). DecARt's push **along the leg axis** loads only the "
        "leg-length motor; a push **across** it loads only the pitch motor."
    ),
    "reach": (
        "**Reachable foot region** (points: its boundary): where the sole can go with the foot flat, every joint "
        "within its range, the ankle roll and pitch included (sampled with the batch IK on a 2.5 cm grid).\n\n"
        "**Legend:** **blue** points, DecARt's region; **orange** points, DecARt-S's (drawn at DecARt-S when "
        "*Show DecARt-S beside* is ticked). Each cloud hangs at its own leg's hip."
    ),
}
#: What each figure of the table means (under the table: "Fastest foot speed 22.6 m/s" was unexplained).
FIGURES_NOTE = (
    "**What the figures mean.** *Fastest foot speed*: the ellipsoid's longest half-axis, the ankle's speed when "
    "every motor turns at its speed limit in the one best direction; a bound from the joint speeds alone (no "
    "torque, mass or acceleration), so far above what a swing reaches (FAST's swing time says that). "
    "*Slowest direction*: its shortest half-axis, the speed the motors can give in the worst direction. "
    "*Push along the leg axis*: the largest foot force along the hip-ankle line that every motor holds within "
    "its torque limit, and the motor that runs out first. *Torque per N across the axis*: how much the "
    "length (DecARt) or knee (DecARt-S) motor feels of a sideways push (0: none of it). *Foot motion vs leg "
    "axis*: the angle between the ankle's motion when only that motor turns and the leg axis (0°: it only "
    "lengthens the leg)."
)


@dataclass
class _LegDrawing:
    ellipsoid: viser.IcosphereHandle
    polytope: viser.MeshHandle | None
    reach: viser.PointCloudHandle | None
    root: str


class CapabilityView:
    """The capability drawings of DecARt and (when shown) DecARt-S, and the numbers they came from."""

    def __init__(self, scene: viser.SceneApi) -> None:
        """Nothing drawn until :meth:`attach`."""
        self.scene = scene
        self.view: View = "none"
        self.legs: dict[LegKind, _LegDrawing] = {}
        self.q: dict[LegKind, tuple[float, ...]] = {}  #: the pose each leg's drawing is for [rad]
        self.error: str = ""

    def attach(self, leg: LegKind, root: str) -> None:
        """Draw this leg's views under the scene node ``root`` (the leg's root frame)."""
        self.detach(leg)
        e = self.scene.add_icosphere(f"{root}/teach_velocity", radius=1.0, subdivisions=3, color=ELLIPSOID_RGB,
                                     opacity=0.45, visible=False, cast_shadow=False)
        self.legs[leg] = _LegDrawing(ellipsoid=e, polytope=None, reach=None, root=root)

    def detach(self, leg: LegKind) -> None:
        """Remove this leg's drawings."""
        d = self.legs.pop(leg, None)
        self.q.pop(leg, None)
        if d is not None:
            for h in (d.ellipsoid, d.polytope, d.reach):
                if h is not None:
                    h.remove()

    def set_view(self, view: View, design: Design) -> None:
        """Choose what is drawn; the region is built (cached per design) when first shown."""
        self.view = view
        for kind, d in self.legs.items():
            d.ellipsoid.visible = view == "velocity" and kind in self.q
            if d.polytope is not None:
                d.polytope.visible = view == "force"
            if view == "reach":
                self._draw_reach(kind, d, design)
            if d.reach is not None:
                d.reach.visible = view == "reach"

    def _draw_reach(self, kind: LegKind, d: _LegDrawing, design: Design) -> None:
        if d.reach is not None:
            return
        region = reachable_region(design, leg=kind)
        pts = region.boundary_m.astype(np.float32)
        rgb = REACH_DECART_RGB if kind == "decart" else REACH_SERIAL_RGB
        d.reach = self.scene.add_point_cloud(f"{d.root}/teach_reach", pts, np.array(rgb, np.uint8),
                                             point_size=0.008, point_shape="circle", visible=self.view == "reach")

    def on_pose(self, leg: LegKind, design: Design, q) -> bool:
        """Redraw one leg's ellipsoid or polytope at pose ``q`` [rad] (only the set shown is computed).

        Returns whether something was drawn; the full numbers (:func:`decart_kin.capability.capability`) are for
        the panel's table, computed off the pose path.
        """
        d = self.legs.get(leg)
        if d is None or self.view not in ("velocity", "force"):
            return False
        try:
            p, J = point_jacobian(design, np.asarray(q, float), leg=leg)
        except DecartError as exc:  # a pose outside a range: say so, keep the old drawing
            self.error = f"{leg}: {exc}"
            return False
        self.error = ""
        self.q[leg] = tuple(float(v) for v in q)
        _, _, qd_max, tau_max = joint_limits(design, leg)
        if self.view == "velocity":
            ell = velocity_ellipsoid(J, qd_max)
            d.ellipsoid.position = tuple(p)
            d.ellipsoid.wxyz = wxyz_from_matrix(ell.axes)
            s = np.maximum(ell.semi_axes_mps * VELOCITY_SCALE, 1e-4)
            d.ellipsoid.scale = (float(s[0]), float(s[1]), float(s[2]))
            d.ellipsoid.visible = True
        else:
            poly = force_polytope(J, tau_max)
            verts = (p + FORCE_SCALE * poly.vertices_n).astype(np.float32)
            faces = poly.faces.astype(np.uint32)
            if d.polytope is None or d.polytope.faces.shape != faces.shape:
                if d.polytope is not None:
                    d.polytope.remove()
                d.polytope = self.scene.add_mesh_simple(f"{d.root}/teach_force", verts, faces, color=POLYTOPE_RGB,
                                                        opacity=0.5, flat_shading=True, side="double",
                                                        cast_shadow=False)
            else:
                d.polytope.vertices = verts
                d.polytope.faces = faces
        return True

    def numbers(self, design: Design) -> dict[LegKind, FootNumbers]:
        """The table's numbers of each leg at the pose drawn last (computed now; see :func:`numbers_text`)."""
        return leg_numbers(design, self.poses())

    def poses(self) -> dict[LegKind, tuple[float, ...]]:
        """The pose [rad] each shown leg's drawing is for."""
        return {leg: q for leg, q in self.q.items() if leg in self.legs}

    def forget(self) -> None:
        """Drop every drawing whose nodes went with their leg (a design change rebuilt the legs)."""
        self.legs.clear()
        self.q.clear()

    def remove(self) -> None:
        """Remove every drawing."""
        for leg in list(self.legs):
            self.detach(leg)


def leg_numbers(design: Design, poses: Mapping[LegKind, tuple[float, ...]]) -> dict[LegKind, FootNumbers]:
    """:func:`decart_kin.capability.foot_numbers` of each leg at its pose (legs whose pose is refused left out)."""
    out: dict[LegKind, FootNumbers] = {}
    for leg, q in poses.items():
        try:
            out[leg] = foot_numbers(design, np.asarray(q), leg=leg)
        except DecartError:
            continue
    return out


def numbers_text(view: View, design: Design, poses: Mapping[LegKind, tuple[float, ...]]) -> str:
    """The panel's table for ``view`` at these poses ('' for the views without one); no scene access."""
    if view not in ("velocity", "force"):
        return ""
    return summary(leg_numbers(design, poses))


def explain(view: View) -> str:
    """The panel's sentence for a view (with its drawing scale)."""
    return EXPLAIN[view].format(vs=1000 * VELOCITY_SCALE, fs=100_000 * FORCE_SCALE)


def summary(caps: Mapping[LegKind, FootNumbers]) -> str:
    """A small table comparing the legs' capability numbers at the current pose."""
    if not caps:
        return ""
    names = {"decart": "DecARt", "serial": "DecARt-S"}
    lines = ["| at the ankle | " + " | ".join(names[k] for k in caps) + " |",
             "|---|" + "---|" * len(caps)]

    def row(label: str, fn: Callable[[FootNumbers], str]) -> None:
        lines.append(f"| {label} | " + " | ".join(fn(c) for c in caps.values()) + " |")

    row("fastest foot speed [m/s]", lambda c: f"{c.velocity.semi_axes_mps[0]:.1f}")
    row("slowest direction [m/s]", lambda c: f"{c.velocity.semi_axes_mps[2]:.2f}")
    row("push along the leg axis [N]",
        lambda c: "unbounded (stretched)" if math.isinf(c.max_axial_force_n) else f"{c.max_axial_force_n:.0f}")
    row("… limited by", lambda c: c.axial_limited_by or "–")
    row("length/knee motor torque per N across the axis [N·m/N]", lambda c: f"{abs(c.tangential_torque_per_n[3]):.3f}")
    row("length/knee motor's foot motion vs leg axis [deg]",
        lambda c: f"{math.degrees(c.length_motor_axis_angle_rad):.1f}")
    return "\n".join(lines) + "\n\n" + FIGURES_NOTE
