"""Targets of the IK solvers of both legs: batch input checks and the unreachable-target messages, written once.

Both :mod:`decart_kin.kinematics` (DecARt) and :mod:`decart_kin.serial._kinematics`
(DecARt-S) check targets and word their :class:`~decart_kin.errors.UnreachableTarget`
errors through these functions, so the two legs say the same thing the same way.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .errors import InvalidInput, UnreachableTarget


def as_batch(name: str, value: ArrayLike, last: int) -> np.ndarray:
    """``value`` as a float array (..., last); raises naming the bad shape or the first non-finite value.

    Raises:
        InvalidInput: the last axis is not ``last`` long, or a value is not finite (NaN or infinite input is
            a bad argument, never a target out of reach: one rule for every function of the library).
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != last:
        raise InvalidInput(f"{name}: expected an array of shape (..., {last}), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InvalidInput(
            f"{name}: non-finite value {arr[tuple(bad)]!r} at index {tuple(int(i) for i in bad)}; "
            "targets must be finite numbers [m, rad]"
        )
    return arr


def targets(position_m: ArrayLike, rpy_rad: ArrayLike | None) -> tuple[np.ndarray, np.ndarray]:
    """Checked sole targets: positions (..., 3) [m] and orientations (..., 3) [rad] broadcast to one shape.

    ``rpy_rad`` None is a flat foot facing forward.
    """
    p = as_batch("position_m", position_m, 3)
    rpy = np.zeros(p.shape) if rpy_rad is None else as_batch("rpy_rad", rpy_rad, 3)
    if p.shape != rpy.shape:
        p, rpy = (np.ascontiguousarray(a) for a in np.broadcast_arrays(p, rpy))
    return p, rpy


def first_unreachable(
    p: np.ndarray, rpy: np.ndarray, reachable: np.ndarray, label: str = "target"
) -> tuple[tuple[int, ...], int, str]:
    """(batch index, count, text) of the first unreachable target of a batch, for error messages."""
    bad = ~reachable
    count = int(np.count_nonzero(bad))
    idx = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
    pt, rt = p[idx], rpy[idx]
    where = f" (batch index {idx}, {count} unreachable in all)" if idx else ""
    text = (
        f"{label} x={pt[0]:.4f} y={pt[1]:.4f} z={pt[2]:.4f} m, "
        f"roll={rt[0]:.4f} pitch={rt[1]:.4f} yaw={rt[2]:.4f} rad{where}"
    )
    return idx, count, text


def distance_error(
    target: str, need_m: float, reach_m: tuple[float, float], sole_m: float, leg: str, idx: tuple[int, ...], count: int
) -> UnreachableTarget:
    """The target needs a hip-pitch-axis-to-ankle distance ``need_m`` outside the leg's ``reach_m`` [m]."""
    return UnreachableTarget(
        f"{target} is out of reach: it needs a hip-pitch-axis-to-ankle distance of {need_m:.4f} m, "
        f"{leg} reaches {reach_m[0]:.4f} to {reach_m[1]:.4f} m "
        f"(sole {sole_m:.3f} m below the ankle along the foot's -z)",
        index=idx,
        count=count,
    )


def orientation_error(target: str, at: str, idx: tuple[int, ...], count: int) -> UnreachableTarget:
    """The two-axis ankle cannot give the target's foot orientation (``at``: where, e.g. the leg length)."""
    return UnreachableTarget(
        f"{target} is out of reach: the two-axis ankle cannot give this foot orientation {at}",
        index=idx,
        count=count,
    )


def joint_range_error(
    target: str, joint: str, value: float, lo: float, hi: float, idx: tuple[int, ...], count: int, note: str = ""
) -> UnreachableTarget:
    """The target needs ``joint`` = ``value`` [rad], outside its range ``[lo, hi]``; ``note`` is appended."""
    return UnreachableTarget(
        f"{target} is out of reach: it needs {joint} = {value:.4f} rad, outside its range "
        f"[{lo:.4f}, {hi:.4f}] rad{note}",
        index=idx,
        count=count,
    )
