"""The reachable foot region: where the sole can be put with a given orientation, sampled by the batch IK.

A regular grid of sole positions (spacing ``step_m``) around the hip is handed to the
closed-form IK of the leg (:func:`decart_kin.kinematics.inverse_kinematics` for DecARt,
:func:`decart_kin.serial.serial_ik_reachable` for DecARt-S) with one foot
orientation for all (default: flat, facing forward). A node is reachable when the IK
finds joint angles inside every joint range, the ankle roll and pitch included (the
orientation must be held by the ankle), and, for DecARt with a rod linkage, inside the
ankle range the rods serve (:func:`decart_kin.rods.working_range`).

The region is the set of reachable nodes. A point between nodes is *decided* when the
eight nodes of its grid cell agree; the region's answer there is theirs. Near the
boundary (cells with both kinds of nodes) it is undecided: the grid resolves the
boundary to one ``step_m``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .capability import LEGS, Leg
from .design import Design
from .errors import InvalidInput

#: Grid spacing [m] the explorer uses (about 190 k nodes for the default leg, ~0.1 s of IK).
DEFAULT_STEP_M = 0.025
_MIN_STEP_M, _MAX_NODES = 0.005, 2_000_000


@dataclass(frozen=True)
class ReachableRegion:
    """Reachable sole positions on a grid, for one leg and one foot orientation.

    Attributes:
        leg: ``"decart"`` or ``"serial"``.
        rpy_rad: (3,) the foot orientation (roll, pitch, yaw) [rad] every node is tried with.
        origin_m: (3,) position of node (0, 0, 0) [m], ``hip_mount`` frame.
        step_m: grid spacing [m].
        mask: (nx, ny, nz) True where the IK reaches the node.
    """

    leg: Leg
    rpy_rad: np.ndarray
    origin_m: np.ndarray
    step_m: float
    mask: np.ndarray

    def node_positions(self, index: np.ndarray) -> np.ndarray:
        """(..., 3) positions [m] of grid indices (..., 3)."""
        return self.origin_m + self.step_m * np.asarray(index, dtype=float)

    @property
    def points_m(self) -> np.ndarray:
        """(N, 3) every reachable node [m]."""
        return self.node_positions(np.argwhere(self.mask))

    @property
    def boundary_m(self) -> np.ndarray:
        """(M, 3) reachable nodes with an unreachable neighbour along x, y or z [m] (the region's skin)."""
        m = np.pad(self.mask, 1)
        inner = m[1:-1, 1:-1, 1:-1]
        full = inner.copy()
        for ax in range(3):
            for sh in (1, -1):
                full &= np.roll(m, sh, axis=ax)[1:-1, 1:-1, 1:-1]
        return self.node_positions(np.argwhere(inner & ~full))

    @property
    def volume_m3(self) -> float:
        """Reachable volume [m³]: reachable nodes times the cell volume."""
        return float(self.mask.sum()) * self.step_m**3

    def _cell(self, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.asarray(points_m, dtype=float)
        u = (p - self.origin_m) / self.step_m
        lo = np.floor(u).astype(np.int64)
        inside = np.all((lo >= 0) & (lo < np.array(self.mask.shape) - 1), axis=-1)
        return np.where(inside[..., None], lo, 0), inside

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        """(...,) True where the nearest node of each point (..., 3) [m] is reachable (False off the grid)."""
        p = np.asarray(points_m, dtype=float)
        k = np.rint((p - self.origin_m) / self.step_m).astype(np.int64)
        inside = np.all((k >= 0) & (k < np.array(self.mask.shape)), axis=-1)
        k = np.where(inside[..., None], k, 0)
        return inside & self.mask[k[..., 0], k[..., 1], k[..., 2]]

    def decided(self, points_m: np.ndarray) -> np.ndarray:
        """(...,) True where the eight nodes of the point's grid cell agree (reachable or not); False off the grid."""
        lo, inside = self._cell(points_m)
        vals = np.stack(
            [
                self.mask[lo[..., 0] + i, lo[..., 1] + j, lo[..., 2] + k]
                for i in (0, 1)
                for j in (0, 1)
                for k in (0, 1)
            ],
            axis=-1,
        )
        return inside & (vals.all(-1) | ~vals.any(-1))


def _reach_radius(design: Design, leg: Leg) -> float:
    if leg == "decart":
        return design.ankle_reach_m[1] + design.l4
    from .serial import serial_geometry

    g = serial_geometry(design)
    return g.ankle_reach_m[1] + float(np.linalg.norm(g.sole_m))


def reachable_mask(design: Design, points_m: np.ndarray, rpy_rad=(0.0, 0.0, 0.0), *, leg: Leg = "decart") -> np.ndarray:
    """(...,) True where the leg's IK puts the sole at ``points_m`` (..., 3) [m] with ``rpy_rad`` (3,) [rad].

    Every joint inside its range (ankle roll and pitch included) and, for DecARt with rods, the
    ankle inside the range the rods serve.
    """
    p = np.asarray(points_m, dtype=float)
    rpy = np.broadcast_to(np.asarray(rpy_rad, dtype=float), p.shape)
    if leg == "serial":
        from .serial import serial_ik_reachable

        return serial_ik_reachable(design, p, rpy)[1]
    from .kinematics import inverse_kinematics

    ik = inverse_kinematics(design, p, rpy, on_unreachable="mask")
    ok = np.asarray(ik.reachable)
    if design.rods is not None:
        from .rods import working_range

        wr = working_range(design)
        for k, name in ((4, "ankle_roll"), (5, "ankle_pitch")):
            lo, hi = wr[name]
            ok = ok & (ik.q[..., k] >= lo - 1e-12) & (ik.q[..., k] <= hi + 1e-12)
    return ok


def reachable_region(
    design: Design, *, leg: Leg = "decart", rpy_rad=(0.0, 0.0, 0.0), step_m: float = DEFAULT_STEP_M
) -> ReachableRegion:
    """The sole's reachable region of ``leg`` for one foot orientation ``rpy_rad`` [rad], on a grid of ``step_m`` [m].

    The grid covers the cube of half-width (longest reach + one step) about the hip-pitch axis. Cached per
    (design, leg, orientation, step).

    Raises:
        InvalidInput: a bad ``leg``, a non-finite orientation, or a step outside [0.005, 0.2] m or giving more
            than 2 million nodes.
    """
    if leg not in LEGS:
        raise InvalidInput(f"leg: {leg!r} is not one of {', '.join(LEGS)}")
    rpy = np.asarray(rpy_rad, dtype=float)
    if rpy.shape != (3,) or not np.all(np.isfinite(rpy)):
        raise InvalidInput(f"rpy_rad: expected 3 finite angles (roll, pitch, yaw) [rad], got {rpy_rad!r}")
    if not isinstance(step_m, (int, float)) or not (_MIN_STEP_M <= float(step_m) <= 0.2):
        raise InvalidInput(f"step_m: {step_m!r} is out of range; valid range [{_MIN_STEP_M}, 0.2] m")
    return _region(design, leg, tuple(float(v) for v in rpy), float(step_m))


@functools.lru_cache(maxsize=16)
def _region(design: Design, leg: Leg, rpy: tuple[float, float, float], step: float) -> ReachableRegion:
    R = _reach_radius(design, leg) + step
    n = int(math.ceil(2 * R / step)) + 1
    if n**3 > _MAX_NODES:
        raise InvalidInput(f"step_m: {step!r} m gives {n**3} grid nodes; at most {_MAX_NODES} (use a larger step)")
    axis = -R + step * np.arange(n)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1)
    mask = reachable_mask(design, grid, rpy, leg=leg)
    mask.setflags(write=False)
    return ReachableRegion(
        leg=leg, rpy_rad=np.array(rpy), origin_m=np.full(3, -R), step_m=step, mask=mask
    )
