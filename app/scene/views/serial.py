"""DecARt-S drawn beside DecARt: built on demand, placed across the camera's view, posed by IK or by joints.

DecARt-S stands at :func:`app.scene.camera.serial_offset` of the current camera preset
(same depth as DecARt, same scale). It follows DecARt's sole by its own closed-form IK
(:func:`decart_kin.serial.serial_ik_one`, one target in plain floats) unless an
animation drives it with its own joints. Its labels, motor colours and knee path hang under its own nodes, so they
move with it.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import viser

from decart_kin.conventions import SERIAL_ACTUATED_JOINTS
from decart_kin.errors import DecartError, UnreachableTarget
from decart_kin.serial import serial_geometry, serial_ik_one

from ..session import Session
from ..target import PoseUpdate
from ..theme import MOTOR_ROLE_RGB
from .axis import serial_knee_path
from .labels import PartLabels, serial_labels
from .leg import LegView
from .parts import JointAxes, MotorRoles
from .urdf_scene import serial_urdf

ROOT = "/decart_s"


class SerialView:
    """DecARt-S of the session's design, or nothing (``leg`` is None until :meth:`show`)."""

    def __init__(self, s: Session, offset: tuple[float, float, float]):
        """Nothing is drawn yet; ``offset`` is where DecARt-S will stand [m]."""
        self.s = s
        self.offset = offset
        self.leg: LegView | None = None
        self.labels: PartLabels | None = None
        self.motors: MotorRoles | None = None
        self.axes: JointAxes | None = None
        self.knee_path: viser.LineSegmentsHandle | None = None
        self.message = ""  #: why DecARt-S is not where DecARt's sole is ('' when it is)
        self.q: tuple[float, ...] | None = None  #: its joints drawn last [rad], SERIAL_ACTUATED_JOINTS order

    @property
    def shown(self) -> bool:
        """Whether DecARt-S is drawn."""
        return self.leg is not None

    def show(self, labels: bool, axes: bool) -> bool:
        """Build and draw DecARt-S (False, with :attr:`message` saying why, when the design has none)."""
        if self.leg is not None:
            return True
        d = self.s.design
        try:
            self.leg = LegView(self.s.target, serial_urdf(d), ROOT, position=self.offset)
        except DecartError as exc:  # the converter refuses this design, and says why
            self.message = f"DecARt-S could not be built: {exc}"
            return False
        self.labels = PartLabels(self.s.scene, self.leg, serial_labels(d, (self.s.requested,)), visible=labels)
        self.motors = MotorRoles(self.s.scene, self.leg, d, serial=True)
        self.axes = JointAxes(self.s.scene, self.leg, self.leg.urdf)
        self.axes.set_visible(axes)
        g = serial_geometry(d)
        self.knee_path = self.s.scene.add_line_segments(
            f"{self.leg.node('thigh')}/teach_knee_path",
            serial_knee_path(g.upper_m, g.lower_m, float(g.lower_limits[3]), float(g.upper_limits[3])),
            np.array(MOTOR_ROLE_RGB["length"], np.uint8), thickness=0.008, visible=False,
        )
        return True

    def hide(self) -> None:
        """Remove DecARt-S and everything drawn on it."""
        if self.leg is not None:
            self.leg.remove()  # its labels, motors, axes and path are below its root
        self.leg, self.labels, self.motors, self.axes, self.knee_path, self.q = None, None, None, None, None, None

    def rebuild(self) -> None:
        """Rebuild for a new design (keeps the display options)."""
        if self.leg is None:
            return
        labels = self.labels is not None and any(h.visible for h in self.labels.handles.values())
        axes = self.axes is not None and any(h.visible for h in self.axes.handles)
        self.hide()
        self.show(labels, axes)

    def place(self, offset: tuple[float, float, float]) -> None:
        """Stand DecARt-S at ``offset`` [m] (beside DecARt for the current view)."""
        self.offset = offset
        if self.leg is not None:
            self.leg.frame.position = offset

    def set_joints(self, joints: Mapping[str, float]) -> bool:
        """Pose DecARt-S by joint name -> angle [rad] (missing joints at 0); False when it is not shown."""
        if self.leg is None:
            return False
        q = tuple(float(joints.get(n, 0.0)) for n in SERIAL_ACTUATED_JOINTS)
        self.leg.set_joints(dict(zip(SERIAL_ACTUATED_JOINTS, q, strict=True)))
        if self.labels is not None:
            self.labels.follow()  # in the same batch as the joints: the labels never lag their parts
        self.q = q
        return True

    def follow(self, u: PoseUpdate) -> None:
        """Put DecARt-S's sole where DecARt's is (its own IK); out of its reach it stays and says why."""
        if self.leg is None:
            return
        r = u.reached
        try:
            q = serial_ik_one(self.s.design, r.xyz, [r.roll, r.pitch, r.yaw])
        except UnreachableTarget as exc:
            self.message = f"DecARt-S stays where it was: {exc}"
            return
        except DecartError as exc:
            self.message = f"Warning: DecARt-S IK: {exc}"
            return
        self.message = ""
        self.set_joints(dict(zip(SERIAL_ACTUATED_JOINTS, (float(v) for v in q), strict=True)))
