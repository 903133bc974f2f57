"""The schema of a DecARt leg design: every parameter's flat key, unit and range, and the section records.

Every numeric parameter has a flat *key* (``thigh_length``,
``leg_pitch_motor.effort``, ``leg_length.lower``) with a unit and a valid range;
:data:`FIELDS` lists them in file order.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ..conventions import ACTUATED_JOINTS, MOTORS
from ..rods import _dimensions as rods_geometry


@dataclass(frozen=True)
class FieldSpec:
    """One design parameter: its flat key, unit, valid closed range and meaning."""

    key: str
    unit: str
    lower: float
    upper: float
    doc: str


@dataclass(frozen=True)
class Geometry:
    """Segment lengths and shapes [m]. DECART.md names: l1..l4."""

    hip_link_length: float  #: l1 [m], leg-pitch axis to leg-length axis
    thigh_length: float  #: l2 [m], thigh and shin (equal lengths keep the ankle on the leg axis)
    knee_link_length: float  #: l3 [m], between the two knee axes
    ankle_height: float  #: l4 [m], ankle axes to the sole
    foot_length: float  #: [m] sole box length
    foot_width: float  #: [m] sole box width
    foot_forward_offset: float  #: [m] foot box centre ahead of the ankle
    link_radius: float  #: [m] radius of the thigh/shin/knee cylinders (drawing and inertia)
    parallel_bar_offset: float  #: [m] the 4-bar's parallel bar sits this far behind the thigh


@dataclass(frozen=True)
class Masses:
    """Link masses [kg]. Inertias follow from the link shapes (uniform solids)."""

    hip_yaw_link_mass: float
    hip_roll_link_mass: float  #: carries the leg-pitch motor
    hip_link_mass: float  #: carries the leg-length motor and both ankle motors
    thigh_mass: float
    knee_link_mass: float
    parallel_bar_mass: float
    shin_mass: float
    ankle_link_mass: float
    foot_mass: float


@dataclass(frozen=True)
class JointRange:
    """Position range of an actuated joint [rad]."""

    lower: float
    upper: float


@dataclass(frozen=True)
class Motor:
    """A motor's output limits and where the figures come from.

    Attributes:
        effort: peak torque at the joint [N·m]. velocity: no-load speed at the joint [rad/s].
        source: where the figures come from.
        mass: the motor's mass [kg], added to the link it sits on (``decart_kin.actuators.MOTOR_LINKS``);
            0 when it is counted in the link masses (the shipped design).
        actuator: the catalogue actuator (``decart_kin/data/actuators.toml``) that gave effort, velocity,
            mass and source; empty for free numbers.
    """

    effort: float
    velocity: float
    source: str = ""
    mass: float = 0.0
    actuator: str = ""


_GEOMETRY_SPECS = (
    ("hip_link_length", "m", 0.0, 0.5, "l1: leg-pitch axis to leg-length axis"),
    ("thigh_length", "m", 0.05, 1.0, "l2: thigh length, equal to the shin length"),
    ("knee_link_length", "m", 0.0, 0.5, "l3: knee link between the two knee axes"),
    ("ankle_height", "m", 0.0, 0.3, "l4: ankle axes to the sole"),
    ("foot_length", "m", 0.02, 0.6, "foot box length"),
    ("foot_width", "m", 0.02, 0.3, "foot box width"),
    ("foot_forward_offset", "m", -0.2, 0.3, "foot box centre ahead of the ankle"),
    ("link_radius", "m", 0.005, 0.1, "radius of the leg cylinders"),
    ("parallel_bar_offset", "m", 0.005, 0.2, "parallel bar distance behind the thigh"),
)
_MASS_SPECS = tuple(
    (f.name, "kg", 0.001, 100.0, f"mass of {f.name.removesuffix('_mass')}") for f in dataclasses.fields(Masses)
)
_JOINT_BOUNDS = {
    "hip_yaw": (-math.pi, math.pi),
    "hip_roll": (-1.5, 1.5),
    "leg_pitch": (-math.pi, math.pi),
    "leg_length": (-1.55, 0.0),  # 0 = stretched; below -1.55 the knee folds past 89 deg
    "ankle_roll": (-1.5, 1.5),
    "ankle_pitch": (-math.pi, math.pi),
}

#: Every design parameter, in file order.
FIELDS: tuple[FieldSpec, ...] = (
    tuple(FieldSpec(k, u, lo, hi, d) for k, u, lo, hi, d in _GEOMETRY_SPECS)
    + tuple(FieldSpec(k, u, lo, hi, d) for k, u, lo, hi, d in _MASS_SPECS)
    + tuple(
        FieldSpec(f"{j}.{end}", "rad", lo, hi, f"{end} position limit of joint {j}")
        for j in ACTUATED_JOINTS
        for end in ("lower", "upper")
        for lo, hi in [_JOINT_BOUNDS[j]]
    )
    + tuple(
        spec
        for m in MOTORS
        for spec in (
            FieldSpec(f"{m}.effort", "N·m", 0.1, 5000.0, f"peak torque of {m}"),
            FieldSpec(f"{m}.velocity", "rad/s", 0.1, 500.0, f"no-load speed of {m}"),
            FieldSpec(f"{m}.mass", "kg", 0.0, 50.0,
                      f"mass of {m}, added to the link it sits on (0: in the link masses)"),
        )
    )
    + tuple(FieldSpec(f"rods.{k}", u, lo, hi, d) for k, u, lo, hi, d in rods_geometry.SPECS)
)
#: Every design parameter by its flat key.
FIELD_MAP: Mapping[str, FieldSpec] = MappingProxyType({f.key: f for f in FIELDS})
