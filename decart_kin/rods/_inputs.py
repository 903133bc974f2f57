"""Input checks of the rod solvers: finite, broadcastable angle arrays inside the ranges the rods serve."""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput, UnreachableTarget

#: Slack on ranges for rounding [rad].
RANGE_TOL: Final = 1e-12


def angle_arrays(**named: ArrayLike) -> list[np.ndarray]:
    """The named values as float arrays broadcast to one shape; raises InvalidInput naming a non-finite one."""
    out = []
    for name, v in named.items():
        a = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))
            at = f" at index {tuple(int(i) for i in bad[0])}" if a.ndim else ""
            value = a[tuple(bad[0])] if a.ndim else a
            raise InvalidInput(f"{name}: non-finite value {value!r}{at}; expected finite numbers [rad]")
        out.append(a)
    try:
        return list(np.broadcast_arrays(*out))
    except ValueError:
        shapes = ", ".join(f"{n} {np.shape(v)}" for n, v in named.items())
        raise InvalidInput(f"shapes do not broadcast: {shapes}") from None


def check_range(name: str, a: np.ndarray, lo: float, hi: float, joint: tuple[float, float] | None = None) -> None:
    """Raise when a value of ``a`` lies outside ``[lo, hi]`` [rad], naming the first one and the range.

    Raises:
        UnreachableTarget: the value is inside the joint range ``joint`` but outside the rods' range.
        InvalidInput: otherwise.
    """
    bad = (a < lo - RANGE_TOL) | (a > hi + RANGE_TOL)
    if not bad.any():
        return
    idx = tuple(int(i) for i in np.argwhere(bad)[0]) if a.ndim else ()
    v = float(a[idx])
    where = f" (batch index {idx}, {int(bad.sum())} out of range in all)" if idx else ""
    if joint is not None and joint[0] - RANGE_TOL <= v <= joint[1] + RANGE_TOL:
        raise UnreachableTarget(
            f"{name}: {v:.6g} rad is inside the joint range [{joint[0]:g}, {joint[1]:g}] rad but outside the "
            f"range the ankle rods serve, [{lo:.6g}, {hi:.6g}] rad{where}",
            index=idx,
            count=int(bad.sum()),
        )
    raise InvalidInput(f"{name}: {v:.6g} rad is out of range; valid range [{lo:.6g}, {hi:.6g}] rad{where}")
