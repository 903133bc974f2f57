"""Cubic-spline swing-foot reference, as ETH's OCS2 swing planner: analytic position, velocity, acceleration.

Horizontal: one cubic from ``p_start`` to ``p_end`` with zero end velocities,
``s(t) = 3 τ² - 2 τ³`` with τ = t / T. Vertical (along ``up``): two cubics, lift-off (0) to apex
(h at T/2) and apex to touch-down (0), each with zero vertical velocity at both ends. Batch-first:
``evaluate`` takes an array of times (...,) and returns (..., 3) arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput


@dataclass(frozen=True)
class CubicSwing:
    """The swing of ``duration_s`` [s] from ``p_start`` to ``p_end`` (3,) [m], apex ``apex_m`` [m] along ``up``."""

    p_start: np.ndarray
    p_end: np.ndarray
    up: np.ndarray
    apex_m: float
    duration_s: float

    def __post_init__(self) -> None:
        """Refuse a non-positive or non-finite duration."""
        if not (np.isfinite(self.duration_s) and self.duration_s > 0):
            raise InvalidInput(f"swing duration {self.duration_s!r} s must be a positive finite number")

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position [m], velocity [m/s], acceleration [m/s²]) at times t [s] (..., ), each (..., 3).

        Times outside [0, T] are clamped (the reference rests at its ends).
        """
        T = float(self.duration_s)
        t = np.clip(np.asarray(t, dtype=float), 0.0, T)
        tau = t / T
        s = 3 * tau**2 - 2 * tau**3
        ds = (6 * tau - 6 * tau**2) / T
        dds = (6 - 12 * tau) / T**2
        first = t <= 0.5 * T
        sig = np.where(first, 2 * tau, 2 * (1 - tau))
        sgn = np.where(first, 1.0, -1.0)
        z = self.apex_m * (3 * sig**2 - 2 * sig**3)
        dz = sgn * self.apex_m * (6 * sig - 6 * sig**2) * (2 / T)
        ddz = self.apex_m * (6 - 12 * sig) * (4 / T**2)
        d = np.asarray(self.p_end) - np.asarray(self.p_start)
        up = np.asarray(self.up)
        p = np.asarray(self.p_start) + s[..., None] * d + z[..., None] * up
        v = ds[..., None] * d + dz[..., None] * up
        a = dds[..., None] * d + ddz[..., None] * up
        return p, v, a
