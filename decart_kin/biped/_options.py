"""The parts of the biped that are not the legs: torso, arms, hip width, feet, friction (:class:`BipedOptions`).

The DecARt design describes one leg. The walking robot of the published work was "extended
with a preliminary torso and arms, about 35 kg in all"; its upper body is not published. Ours
is taken from the Unitree G1 (29-dof rev 1.0 URDF, ``g1_29dof_rev_1_0.urdf``, the 35 kg robot
whose actuators the default design already borrows), measured with Pinocchio at its neutral
pose (``tests/test_biped.py`` recomputes every figure from that file when it is present):

* G1 pelvis + waist + torso: 11.93 kg, centre of mass 0.229 m above the midpoint of its hip
  joints, inertia about it diag(0.373, 0.360, 0.036) kg·m². We keep the CoM height and scale
  the inertia with the mass (same shape, heavier).
* G1 arm (shoulder, elbow, wrist links): 3.52 kg each, CoM at (0.063, ±0.146, 0.265) m from
  the hip midpoint, inertia about it [[0.0253, -0.0006, 0.0150], [-0.0006, 0.0515, 0.0009],
  [0.0150, 0.0009, 0.0281]] kg·m² (left arm; the right one is its mirror image). The arms are
  held: a lumped rigid mass each, welded to the torso.
* The torso mass is what is left of 35 kg after two default DecARt legs (6.86 kg each with
  the rod linkage's 0.08 kg) and the two arms: 35 - 13.72 - 7.04 = 14.24, rounded to 14.2 kg
  (the plant weighs 34.96 kg; DecARt-S, without rods, 34.80 kg).

Hip width (the distance of the two hip yaw axes) 0.2 m is our choice: the DecARt hip motors
reach 0.08 m to either side of the yaw axis (the leg-pitch motor), so two legs need at least
0.16 m; the G1's hip joints are 0.129 m apart. Foot contact: four spheres of radius 5 mm at
the corners of the design's foot (``foot_length`` x ``foot_width``, ``foot_forward_offset``
ahead of the ankle), their lowest points on the sole plane, as the G1's URDF does (four 5 mm
spheres per foot). Plant timestep 0.5 ms (``timestep_s``: why, there). Friction 0.8 (sliding)
is our choice for a rubber sole on a dry floor; the soles' geoms have contact priority 1, so
their friction is used whatever the ground's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

from ..errors import InvalidInput

#: Total robot mass the defaults aim at [kg] (the published walking robot: "about 35 kg").
TARGET_MASS_KG: Final = 35.0
#: The G1 upper body (pelvis + waist + torso) the torso is scaled from (module docstring).
G1_TORSO_MASS_KG: Final = 11.931
G1_TORSO_COM_M: Final = (-0.0012, 0.0, 0.2288)
G1_TORSO_INERTIA_KGM2: Final = (0.3733, 0.3602, 0.0356)
#: The G1 arm (left; the right arm is its mirror image about the x-z plane).
G1_ARM_MASS_KG: Final = 3.519
G1_ARM_COM_M: Final = (0.0631, 0.1456, 0.2654)
#: (ixx, iyy, izz, ixy, ixz, iyz) [kg·m²] about the arm's CoM, left arm.
G1_ARM_INERTIA_KGM2: Final = (0.0253, 0.0515, 0.0281, -0.0006, 0.0150, 0.0009)


def _scaled_torso_inertia(mass: float) -> tuple[float, float, float]:
    k = mass / G1_TORSO_MASS_KG
    return (G1_TORSO_INERTIA_KGM2[0] * k, G1_TORSO_INERTIA_KGM2[1] * k, G1_TORSO_INERTIA_KGM2[2] * k)


@dataclass(frozen=True)
class BipedOptions:
    """Everything of the biped that the leg design does not say (SI units; defaults: module docstring).

    Attributes:
        torso_mass_kg: torso (pelvis, trunk, head) mass [kg], without the arms.
        torso_inertia_kgm2: principal moments (ixx, iyy, izz) about the torso's CoM, torso axes [kg·m²];
            None: the G1 upper body's, scaled by ``torso_mass_kg / 11.931``.
        torso_com_m: torso CoM in the torso frame (origin midway between the hip points) [m].
        arm_mass_kg: mass of each arm [kg], a rigid lumped body welded to the torso (arms held).
        arm_com_m: CoM of the left arm in the torso frame [m] (the right arm: y mirrored).
        arm_inertia_kgm2: (ixx, iyy, izz, ixy, ixz, iyz) of the left arm about its CoM [kg·m²].
        hip_width_m: distance between the two hip yaw axes [m]; the hips sit at y = ±hip_width_m / 2.
        friction: sliding friction coefficient of the soles.
        contact_radius_m: radius of the four corner spheres of each foot [m].
        timestep_s: MuJoCo integration step of the plant [s]; the loops' time constant is 2 steps. 0.5 ms
            keeps the rod loops closed while walking (measured at 0.5 m/s: p99 residual 2.8e-5 m; at 1 ms
            it was 1.1e-4 m, over the walking issue's 1e-4 m, the pushrod loops the worst); the leg-alone
            MJCF uses 0.25 ms.
    """

    torso_mass_kg: float = 14.2
    torso_inertia_kgm2: tuple[float, float, float] | None = None
    torso_com_m: tuple[float, float, float] = G1_TORSO_COM_M
    arm_mass_kg: float = G1_ARM_MASS_KG
    arm_com_m: tuple[float, float, float] = G1_ARM_COM_M
    arm_inertia_kgm2: tuple[float, float, float, float, float, float] = G1_ARM_INERTIA_KGM2
    hip_width_m: float = 0.2
    friction: float = 0.8
    contact_radius_m: float = 0.005
    timestep_s: float = 0.0005

    def __post_init__(self) -> None:
        """Validate every number (InvalidInput naming the value and its valid range)."""

        def check(name: str, v: float, lo: float, hi: float, unit: str) -> None:
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or not lo <= v <= hi:
                raise InvalidInput(f"{name}: {v!r} is out of range; expected {lo:g} to {hi:g} {unit}")

        check("torso_mass_kg", self.torso_mass_kg, 0.5, 200.0, "kg")
        check("arm_mass_kg", self.arm_mass_kg, 0.0, 50.0, "kg")
        check("hip_width_m", self.hip_width_m, 0.12, 0.6, "m")
        check("friction", self.friction, 0.05, 3.0, "")
        check("contact_radius_m", self.contact_radius_m, 0.001, 0.03, "m")
        check("timestep_s", self.timestep_s, 1e-5, 0.002, "s")
        for name, vec, lim in (("torso_com_m", self.torso_com_m, 1.0), ("arm_com_m", self.arm_com_m, 1.0)):
            if len(vec) != 3:
                raise InvalidInput(f"{name}: expected 3 numbers [m], got {len(vec)}")
            for v in vec:
                check(name, v, -lim, lim, "m")
        if self.torso_inertia_kgm2 is not None:
            if len(self.torso_inertia_kgm2) != 3:
                n = len(self.torso_inertia_kgm2)
                raise InvalidInput(f"torso_inertia_kgm2: expected 3 principal moments [kg m^2], got {n}")
            a, b, c = self.torso_inertia_kgm2
            for v in (a, b, c):
                check("torso_inertia_kgm2", v, 1e-6, 100.0, "kg m^2")
            if a + b < c or b + c < a or a + c < b:
                raise InvalidInput(f"torso_inertia_kgm2: {self.torso_inertia_kgm2} breaks the triangle inequality")

    @property
    def torso_inertia(self) -> tuple[float, float, float]:
        """The torso's principal moments [kg·m²] (the stated ones, or the scaled G1 figures)."""
        return self.torso_inertia_kgm2 or _scaled_torso_inertia(self.torso_mass_kg)
