"""The ground a biped walks on: a flat plane, or a seeded rough heightfield of heights within +-H.

:func:`add_ground` adds it to a robot's :class:`mujoco.MjSpec` (built with the spec's API, no MJCF
strings). ``rough:H`` is a MuJoCo height field on a regular grid of :data:`ROUGH_CELL_M` spacing whose
node heights are drawn uniformly from [-H, +H] by ``numpy.random.default_rng(seed)`` (MuJoCo joins the
nodes by triangles, so the steepest slope is about 2H / :data:`ROUGH_CELL_M`: 0.5 for H = 5 cm). A
patch of :data:`START_PATCH_M` around the start is level at z = 0, so every robot starts standing on
the same flat ground; beyond it the field runs :data:`ROUGH_LENGTH_M` forward (x) and
:data:`ROUGH_HALF_WIDTH_M` to each side. Below the field a plane at z = -H - :data:`ROUGH_BASE_M`
catches a robot that walks off its end (it would be a fall anyway).

Friction: the ground's sliding friction is ``friction`` (default :data:`GROUND_FRICTION`); MuJoCo takes
the larger of two touching geoms' friction, so the simulation passes the feet's own figure (the
robot's ``friction``) to make the contact's friction the feet's.
"""

from __future__ import annotations

from typing import Final

import mujoco
import numpy as np

from ..errors import InvalidInput
from .config import Terrain

#: Sliding friction of the ground when the caller states none (rubber on concrete is about 0.8-1.0).
GROUND_FRICTION: Final = 1.0
#: Torsional and rolling friction of the ground (MuJoCo's defaults).
GROUND_FRICTION_SPIN_ROLL: Final = (0.005, 0.0001)
#: Spacing of the rough field's grid nodes [m].
ROUGH_CELL_M: Final = 0.2
#: The level patch around the start: |x| and |y| within this [m] is at z = 0.
START_PATCH_M: Final = 0.6
#: How far the rough field reaches forward of the start [m] (3 m/s for 120 s, the longest run, plus margin).
ROUGH_LENGTH_M: Final = 380.0
#: How far behind the start the rough field begins [m].
ROUGH_BACK_M: Final = 2.0
#: Half the rough field's width [m].
ROUGH_HALF_WIDTH_M: Final = 2.0
#: Depth of the field's solid base below its lowest point [m].
ROUGH_BASE_M: Final = 0.05
#: Name of the ground geom (the plane, or the height field).
GROUND_NAME: Final = "ground"


def rough_heights(height_m: float, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rough field's node heights [m] and node coordinates: ``(z (nrow, ncol), x (ncol,), y (nrow,))``.

    Rows run along y (right to left), columns along x (back to front), as MuJoCo stores a height field.
    """
    ncol = int(round((ROUGH_BACK_M + ROUGH_LENGTH_M) / ROUGH_CELL_M)) + 1
    nrow = int(round(2 * ROUGH_HALF_WIDTH_M / ROUGH_CELL_M)) + 1
    x = -ROUGH_BACK_M + ROUGH_CELL_M * np.arange(ncol)
    y = -ROUGH_HALF_WIDTH_M + ROUGH_CELL_M * np.arange(nrow)
    rng = np.random.default_rng(seed)
    z = rng.uniform(-height_m, height_m, size=(nrow, ncol))
    level = (np.abs(y)[:, None] <= START_PATCH_M + 1e-9) & (np.abs(x)[None, :] <= START_PATCH_M + 1e-9)
    z[level] = 0.0
    return z, x, y


def ground_height(terrain: Terrain, seed: int, x: float, y: float) -> float:
    """The ground's height [m] at a grid node nearest (x, y) (0 on flat ground); for checks and plots."""
    if terrain.kind == "flat":
        return 0.0
    z, xs, ys = rough_heights(terrain.height_m, seed)
    i = int(np.clip(round((y - ys[0]) / ROUGH_CELL_M), 0, len(ys) - 1))
    j = int(np.clip(round((x - xs[0]) / ROUGH_CELL_M), 0, len(xs) - 1))
    return float(z[i, j])


def add_ground(spec: mujoco.MjSpec, terrain: Terrain, seed: int, friction: float = GROUND_FRICTION) -> mujoco.MjsGeom:
    """Add the ground of ``terrain`` to ``spec``'s world body; returns its geom (named :data:`GROUND_NAME`).

    Args:
        spec: the plant, without a floor (e.g. ``WalkingRobot.spec()``).
        terrain: flat, or rough with heights within +-``terrain.height_m``.
        seed: draws the rough field's heights (same seed, same field); unused on flat ground.
        friction: the ground's sliding friction (see the module docstring for how MuJoCo combines it).
    """
    if not isinstance(terrain, Terrain):
        raise InvalidInput(f"terrain: {terrain!r}; expected a Terrain (flat or rough:H)")
    if isinstance(friction, bool) or not isinstance(friction, int | float) or not 0.05 <= friction <= 3.0:
        raise InvalidInput(f"ground friction: {friction!r}; expected 0.05 to 3")
    fr = [float(friction), *GROUND_FRICTION_SPIN_ROLL]
    if terrain.kind == "flat" or terrain.height_m == 0.0:
        geom = spec.worldbody.add_geom(name=GROUND_NAME, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05],
                                       friction=fr, rgba=[0.8, 0.8, 0.78, 1.0])
        return geom
    h = terrain.height_m
    z, xs, ys = rough_heights(h, seed)
    hf = spec.add_hfield()
    hf.name = "rough"
    hf.nrow, hf.ncol = z.shape
    # size: (half length x, half width y, elevation range, base depth); data 0..1 spans the elevation range.
    hf.size = [(xs[-1] - xs[0]) / 2, (ys[-1] - ys[0]) / 2, 2 * h, ROUGH_BASE_M]
    hf.userdata = ((z + h) / (2 * h)).ravel().tolist()
    geom = spec.worldbody.add_geom(name=GROUND_NAME, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="rough",
                                   pos=[(xs[0] + xs[-1]) / 2, (ys[0] + ys[-1]) / 2, -h], friction=fr,
                                   rgba=[0.72, 0.7, 0.62, 1.0])
    spec.worldbody.add_geom(name="ground_below", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05],
                            pos=[0.0, 0.0, -h - ROUGH_BASE_M], friction=fr, rgba=[0.5, 0.5, 0.5, 1.0])
    return geom


__all__ = ["GROUND_FRICTION", "GROUND_NAME", "ROUGH_CELL_M", "START_PATCH_M", "add_ground", "ground_height",
           "rough_heights"]
