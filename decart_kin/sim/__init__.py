"""Loading the leg's URDF in other simulators truthfully (PyBullet: the mimic joints as gear constraints)."""

from ._pybullet import GEAR_ERP, GEAR_MAX_FORCE_NM, TIME_STEP_S, PyBulletLeg, load_pybullet

__all__ = ["GEAR_ERP", "GEAR_MAX_FORCE_NM", "TIME_STEP_S", "PyBulletLeg", "load_pybullet"]
