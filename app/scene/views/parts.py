"""The leg's motors coloured by role, and its joint axes on demand (children of the link nodes: no per-frame work).

Motor roles: *swing* (the leg-pitch motor), *length* (DecARt's leg-length motor; on
DecARt-S the same motor drives the knee), *ankle* (the two ankle motors, above the knee)
and *hip* (yaw and roll). Each motor is drawn as a coloured cylinder slightly larger
than the URDF's dark one, at the URDF's motor positions (``decart_kin.urdf._build``) and,
for the ankle motors, at the rod linkage's motor axes (``[rods]`` of the design), just
outside the hip housing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import trimesh
import viser
import yourdfpy

from decart_kin.design import Design

from ..theme import JOINT_AXIS_RGB, MOTOR_ROLE_RGB
from .leg import LegView

Role = Literal["swing", "length", "ankle", "hip"]
ROLE_NAMES: dict[Role, str] = {
    "swing": "leg-pitch motor (swing)",
    "length": "leg-length motor",
    "ankle": "ankle motors A/B",
    "hip": "hip yaw and roll motors",
}
_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class MotorSpot:
    """Where a motor is drawn: its link, centre [m] in the link frame, axis, radius and length [m], role."""

    name: str
    link: str
    centre: tuple[float, float, float]
    axis: Literal["x", "y", "z"]
    radius: float
    length: float
    role: Role


def motor_spots(design: Design, serial: bool = False) -> tuple[MotorSpot, ...]:
    """The motors of DecARt (or DecARt-S: same motors; its merged ``thigh`` link holds the hip link's)."""
    l1 = design.l1
    carrier = "thigh" if serial else "hip_link"
    spots = [
        MotorSpot("hip_yaw_motor", "hip_yaw_link", (0.0, 0.0, 0.045), "z", 0.048, 0.054, "hip"),
        MotorSpot("hip_roll_motor", "hip_roll_link", (-0.03, 0.0, 0.0), "x", 0.048, 0.064, "hip"),
        MotorSpot("leg_pitch_motor", "hip_roll_link", (0.0, 0.055, 0.0), "y", 0.053, 0.054, "swing"),
        MotorSpot("leg_length_motor", carrier, (0.0, -0.05, -l1), "y", 0.048, 0.044, "length"),
    ]
    g = design.rods
    if g is not None:
        for ch, sign in (("a", 1.0), ("b", -1.0)):
            spots.append(MotorSpot(f"ankle_motor_{ch}", carrier, (g.motor_x, sign * 0.06, -l1 + g.motor_height), "y",
                                   0.024, 0.03, "ankle"))
    return tuple(spots)


def _cylinder(spot: MotorSpot) -> trimesh.Trimesh:
    m = trimesh.creation.cylinder(radius=spot.radius, height=spot.length, sections=24)  # along z
    if spot.axis != "z":
        m.apply_transform(trimesh.geometry.align_vectors([0.0, 0.0, 1.0], _AXES[spot.axis]))
    m.apply_translation(spot.centre)
    return m


class MotorRoles:
    """Coloured motor cylinders on one leg view; ``highlight`` lifts one role (a lesson step's motor)."""

    def __init__(self, scene: viser.SceneApi, leg: LegView, design: Design, serial: bool = False):
        """Add one cylinder per motor under its link's node."""
        self.handles: dict[str, tuple[viser.MeshHandle, Role]] = {}
        for spot in motor_spots(design, serial):
            m = _cylinder(spot)
            h = scene.add_mesh_simple(
                f"{leg.node(spot.link)}/teach_{spot.name}",
                m.vertices.astype(np.float32),
                m.faces.astype(np.uint32),
                color=MOTOR_ROLE_RGB[spot.role],
                cast_shadow=False,
            )
            self.handles[spot.name] = (h, spot.role)

    def highlight(self, roles: tuple[Role, ...]) -> None:
        """Brighten the motors of ``roles`` and dim the others (empty: every motor in its role colour)."""
        for h, role in self.handles.values():
            base = np.array(MOTOR_ROLE_RGB[role], float)
            if roles and role not in roles:
                base = 0.35 * base + 0.65 * 200.0  # washed out
            h.color = (int(base[0]), int(base[1]), int(base[2]))

    def set_visible(self, visible: bool) -> None:
        """Show or hide every motor cylinder."""
        for h, _ in self.handles.values():
            h.visible = visible

    def remove(self) -> None:
        """Remove the cylinders."""
        for h, _ in self.handles.values():
            h.remove()


class JointAxes:
    """A short line along each revolute joint's axis at the joint, under the joint's child link (hidden by default)."""

    def __init__(self, scene: viser.SceneApi, leg: LegView, urdf: yourdfpy.URDF, length_m: float = 0.09):
        """One segment per revolute joint of ``urdf`` (its axis in the child link frame)."""
        self.handles = []
        for joint in urdf.joint_map.values():
            if joint.type not in ("revolute", "continuous"):
                continue
            a = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), float)
            a = a / np.linalg.norm(a)
            seg = np.array([[-0.5 * length_m * a, 0.5 * length_m * a]], np.float32)
            self.handles.append(
                scene.add_line_segments(
                    f"{leg.node(joint.child)}/teach_axis_{joint.name}",
                    seg,
                    np.array(JOINT_AXIS_RGB, np.uint8),
                    thickness=0.005,
                    visible=False,
                )
            )

    def set_visible(self, visible: bool) -> None:
        """Show or hide the joint axes."""
        for h in self.handles:
            h.visible = visible

    def remove(self) -> None:
        """Remove the segments."""
        for h in self.handles:
            h.remove()
