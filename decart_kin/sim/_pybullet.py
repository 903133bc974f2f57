"""``load_pybullet``: a DecARt URDF in PyBullet with its mimic joints as gear constraints.

PyBullet ignores ``<mimic>``: loaded plainly, the knee joints of DecARt hang free and the
sole ends up far from where the leg puts it. :func:`load_pybullet` loads the URDF with the
inertias of the file (``URDF_USE_INERTIA_FROM_FILE``; by default PyBullet recomputes them
from the collision shapes), switches off PyBullet's default velocity motor on every mimic
joint, and couples each mimic joint to its leader with a ``JOINT_GEAR`` constraint
(``q_mimic = multiplier * q_leader``). The frame links (``hip_mount``, ``hip_pitch_axis``,
``ankle``, ``sole``) carry explicit zero inertials in URDFs written by decart, so PyBullet
sees the design's mass (a link without ``<inertial>`` would weigh 1 kg there).

Everything else (control, stepping, the time step) stays the caller's; ``time_step`` is a
convenience (the gear constraints hold to < 0.1 mm at 1 kHz, see docs/mjcf.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Final

from ..design import Design
from ..errors import InvalidInput
from ..urdf import parse_urdf

#: Error reduction parameter of the gear constraints (PyBullet's default is 0.2, which leaves ~1 mm at the sole).
GEAR_ERP: Final = 0.8
#: Largest torque a gear constraint may apply [N·m] (a gear pair is rigid: far above every motor's effort).
GEAR_MAX_FORCE_NM: Final = 1e4
#: Time step the loader sets unless told otherwise [s].
TIME_STEP_S: Final = 1e-3


@dataclass(frozen=True)
class PyBulletLeg:
    """A leg loaded in PyBullet.

    Attributes:
        client: the physics client id.
        body: the multibody id.
        joints: joint name -> PyBullet joint index (also the index of its child link).
        links: link name -> PyBullet link index (-1 for the base).
        mimic: mimic joint name -> (leader joint name, multiplier).
        gears: ids of the gear constraints, one per mimic joint.
        path: the URDF file loaded.
    """

    client: int
    body: int
    joints: Mapping[str, int]
    links: Mapping[str, int]
    mimic: Mapping[str, tuple[str, float]]
    gears: tuple[int, ...]
    path: Path

    def total_mass(self) -> float:
        """Sum of every link's mass as PyBullet holds it [kg] (the base included)."""
        import pybullet as p

        return float(sum(p.getDynamicsInfo(self.body, i, physicsClientId=self.client)[0] for i in self.links.values()))

    def frame_position(self, link: str) -> tuple[float, float, float]:
        """World position [m] of a link's frame (e.g. ``sole``), from PyBullet's forward kinematics."""
        import pybullet as p

        i = self.links[link]
        if i < 0:
            pos, _ = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
            return tuple(pos)
        state = p.getLinkState(self.body, i, computeForwardKinematics=True, physicsClientId=self.client)
        return tuple(state[4])

    def frame_rotation(self, link: str) -> tuple[float, ...]:
        """World rotation matrix (row-major, 9 numbers) of a link's frame."""
        import pybullet as p

        i = self.links[link]
        if i < 0:
            _, quat = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        else:
            quat = p.getLinkState(self.body, i, computeForwardKinematics=True, physicsClientId=self.client)[5]
        return tuple(p.getMatrixFromQuaternion(quat, physicsClientId=self.client))

    def positions(self) -> dict[str, float]:
        """Every movable joint's position [rad]."""
        import pybullet as p

        return {
            name: float(p.getJointState(self.body, i, physicsClientId=self.client)[0])
            for name, i in self.joints.items()
            if p.getJointInfo(self.body, i, physicsClientId=self.client)[2] != p.JOINT_FIXED
        }


def _urdf_path(source: Design | str | Path, serial: bool) -> Path:
    if isinstance(source, Design):
        if serial:
            from ..models import serial_urdf_path

            return serial_urdf_path(source)
        from ..models import design_urdf_path

        return design_urdf_path(source)
    if serial:
        raise InvalidInput("serial: only with a Design (a URDF file is loaded as it is)")
    return Path(source)


def load_pybullet(
    source: Design | str | Path,
    *,
    serial: bool = False,
    client: int | None = None,
    time_step: float | None = TIME_STEP_S,
    gear_erp: float = GEAR_ERP,
    gear_max_force: float = GEAR_MAX_FORCE_NM,
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> PyBulletLeg:
    """Load a leg in PyBullet with its mimic joints geared to their leaders.

    Args:
        source: a design (its generated URDF; ``serial=True``: DecARt-S), or a URDF file
            (e.g. from ``decart export``); any URDF whose mimic joints are revolute works.
        serial: with a design, load DecARt-S.
        client: a PyBullet physics client id; None connects a new DIRECT client.
        time_step: set the client's time step [s]; None leaves it as it is.
        gear_erp: error reduction of the gear constraints (0, 1].
        gear_max_force: largest gear torque [N·m].
        base_position: where the fixed base goes [m].

    Returns:
        The loaded leg: ids, joint and link indices, the gear constraints.

    Raises:
        InvalidInput: a bad parameter or a URDF PyBullet cannot load (the message names it).
    """
    import pybullet as p

    if not 0.0 < gear_erp <= 1.0:
        raise InvalidInput(f"gear_erp: {gear_erp!r} is out of range; valid range (0, 1]")
    if not gear_max_force > 0.0:
        raise InvalidInput(f"gear_max_force: {gear_max_force!r} must be > 0 [N·m]")
    if time_step is not None and not 0.0 < time_step <= 0.1:
        raise InvalidInput(f"time_step: {time_step!r} is out of range; valid range (0, 0.1] s")
    path = _urdf_path(source, serial)
    robot = parse_urdf(path, source=str(path)).robot  # bounded, no entities (untrusted files)
    if client is None:
        client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(
            str(path),
            basePosition=list(base_position),
            useFixedBase=True,
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
    except p.error as exc:
        raise InvalidInput(f"{path}: PyBullet cannot load this URDF ({exc})") from None
    joints: dict[str, int] = {}
    links: dict[str, int] = {p.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    for i in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, i, physicsClientId=client)
        joints[info[1].decode()] = i
        links[info[12].decode()] = i
    mimic: dict[str, tuple[str, float]] = {}
    gears: list[int] = []
    for j in robot.joints:
        if j.mimic is None:
            continue
        leader, k = j.mimic.joint, float(j.mimic.multiplier if j.mimic.multiplier is not None else 1.0)
        if leader not in joints or j.name not in joints:
            raise InvalidInput(f"{path}: mimic joint {j.name!r} follows unknown joint {leader!r}")
        mimic[j.name] = (leader, k)
        p.setJointMotorControl2(body, joints[j.name], p.VELOCITY_CONTROL, force=0.0, physicsClientId=client)
        axis: Any = [float(v) for v in j.axis] if j.axis is not None else [1.0, 0.0, 0.0]
        c = p.createConstraint(
            body, joints[leader], body, joints[j.name], p.JOINT_GEAR, axis, [0, 0, 0], [0, 0, 0], physicsClientId=client
        )
        # Bullet's gear row holds q_leader * ratio + q_follower = 0
        p.changeConstraint(c, gearRatio=-k, maxForce=gear_max_force, erp=gear_erp, physicsClientId=client)
        gears.append(c)
    if time_step is not None:
        p.setTimeStep(time_step, physicsClientId=client)
    return PyBulletLeg(
        client=client,
        body=body,
        joints=MappingProxyType(joints),
        links=MappingProxyType(links),
        mimic=MappingProxyType(mimic),
        gears=tuple(gears),
        path=path,
    )
