"""3-vectors as plain float tuples: what the one-pose solvers use where numpy's call overhead would dominate."""

from __future__ import annotations

Vec = tuple[float, float, float]


def dot(a: Vec, b: Vec) -> float:
    """A · b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec, b: Vec) -> Vec:
    """A × b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


__all__ = ["Vec", "cross", "dot"]
