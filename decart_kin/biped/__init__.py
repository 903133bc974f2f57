"""Walking robots: the DecARt and DecARt-S bipeds of a design (and the Unitree G1), plant and controller model.

* :class:`BipedOptions`: torso, arms, hip width, feet, friction, timestep (:mod:`.options`).
* :func:`biped_spec`, :func:`biped_mjcf_bytes`, :func:`biped_urdf_bytes`: the MuJoCo plant with
  every closed chain, and the floating-base URDF with mimic knees (:mod:`.build`).
* :class:`WalkingRobot`, :func:`decart_robot`: the controller's view of one robot and the maps
  between plant and controller (:mod:`.robot`).
* :func:`g1_robot`: the Unitree G1 of ``../shared/peers/g1``, arms and waist held (:mod:`.g1`).
"""

from ._build import ROD_LINKAGE_MASS_KG, biped_mjcf_bytes, biped_robot, biped_spec, biped_urdf_bytes, foot_corners
from ._g1 import g1_robot
from ._info import biped_info, standing_problems, static_torques
from ._options import BipedOptions
from ._robot import DecartRobot, WalkingRobot, decart_robot, mj_free_to_pin, pin_free_to_mj

__all__ = [
    "ROD_LINKAGE_MASS_KG",
    "BipedOptions",
    "DecartRobot",
    "WalkingRobot",
    "biped_info",
    "biped_mjcf_bytes",
    "biped_robot",
    "biped_spec",
    "biped_urdf_bytes",
    "decart_robot",
    "foot_corners",
    "g1_robot",
    "mj_free_to_pin",
    "pin_free_to_mj",
    "standing_problems",
    "static_torques",
]
