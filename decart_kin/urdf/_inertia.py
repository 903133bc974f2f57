"""Rigid-body helpers on yourdfpy objects: origins, joint motions, canonical poses and merged inertials."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import trimesh.transformations as tra
import yourdfpy


def origin(T: np.ndarray | None) -> np.ndarray:
    """A URDF origin as a (4, 4) matrix (identity when absent)."""
    return np.eye(4) if T is None else np.asarray(T, dtype=float)


def canonical(T: np.ndarray) -> np.ndarray:
    """The same pose rebuilt from (xyz, rpy) with negative zeros removed (stable, clean output)."""
    rpy = np.asarray(tra.euler_from_matrix(T), dtype=float) + 0.0
    out = tra.euler_matrix(rpy[0], rpy[1], rpy[2], axes="sxyz")
    out[:3, 3] = np.asarray(T[:3, 3], dtype=float) + 0.0
    return out


def joint_motion(joint: yourdfpy.Joint, q: float) -> np.ndarray:
    """Parent-link -> child-link transform of a revolute joint at angle q [rad]."""
    axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
    return origin(joint.origin) @ tra.rotation_matrix(q, axis / np.linalg.norm(axis))


def merge_inertials(parts: Iterable[tuple[np.ndarray, yourdfpy.Inertial | None]]) -> yourdfpy.Inertial | None:
    """One inertial equivalent to several rigidly joined ones.

    Args:
        parts: (T_target_link (4, 4), inertial of that link or None) pairs; each
            inertial is expressed in its link's frame, as in URDF.

    Returns:
        The inertial in the target frame: total mass [kg], centre of mass [m]
        (origin, identity rotation) and the inertia about it [kg·m²],
        ``sum(R I Rᵀ + m (|c - C|² E - (c - C)(c - C)ᵀ))``; None when no part
        has mass.
    """
    masses, coms, inertias = [], [], []
    for T, inertial in parts:
        if inertial is None or not inertial.mass:
            continue
        T_c = T @ origin(inertial.origin)
        R = T_c[:3, :3]
        I = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, dtype=float)
        masses.append(float(inertial.mass))
        coms.append(T_c[:3, 3])
        inertias.append(R @ I @ R.T)
    if not masses:
        return None
    m = np.array(masses)
    total = float(m.sum())
    com = (m[:, None] * np.array(coms)).sum(axis=0) / total
    I_tot = np.zeros((3, 3))
    for mi, ci, Ii in zip(masses, coms, inertias, strict=True):
        r = ci - com
        I_tot += Ii + mi * (float(r @ r) * np.eye(3) - np.outer(r, r))
    I_tot = 0.5 * (I_tot + I_tot.T) + 0.0
    T_com = np.eye(4)
    T_com[:3, 3] = com + 0.0
    return yourdfpy.Inertial(origin=T_com, mass=total, inertia=I_tot)
