"""The force polytope of a few joints in plain floats: the vertices and faces of ``|a_i · f| ≤ b_i`` (slabs) in 3-D.

A leg's foot force polytope at one pose has four to six slabs (one per joint that moves the
foot point). :func:`decart_kin.capability.force_polytope` draws it at every pose update; there
qhull's halfspace intersection, its convex hull and the numpy around them cost ~0.4 ms per leg
with the caches cold. Here: every vertex is where three slab faces of three different joints
meet (Cramer's rule on the three normals, eight sign choices) and no slab is left; each face is
the vertices on one slab face, turned counter-clockwise about its outward normal and cut into a
fan. ``tests/test_polytope.py`` holds the result to qhull's on random slabs and on both legs.
"""

from __future__ import annotations

import itertools
import math

Vec = tuple[float, float, float]

ACTIVE_TOL = 1e-7  #: a vertex within this (relative to the bound) of a slab face lies on it
INSIDE_TOL = 1e-9  #: a candidate outside a slab by more than this (relative) is not a vertex
SINGULAR_TOL = 1e-9  #: three normals whose |det| / (|a||b||c|) is below this meet in no single point


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def slab_polytope(normals: list[Vec], bounds: list[float]) -> tuple[list[Vec], list[tuple[int, int, int]]] | None:
    """(vertices, outward triangles) of ``{f : |normals[i] · f| ≤ bounds[i]}``; None when it is unbounded.

    Unbounded: no three normals are independent. ``bounds`` must be > 0 (the origin inside).
    Coinciding vertices (more than three faces through a point) come out once.
    """
    m = len(normals)
    norms = [math.sqrt(_dot(n, n)) for n in normals]
    verts: list[Vec] = []
    size = 0.0
    for i, j, k in itertools.combinations(range(m), 3):
        ni, nj, nk = normals[i], normals[j], normals[k]
        cjk, cki, cij = _cross(nj, nk), _cross(nk, ni), _cross(ni, nj)
        det = _dot(ni, cjk)
        if abs(det) <= SINGULAR_TOL * norms[i] * norms[j] * norms[k]:
            continue
        bi, bj, bk = bounds[i] / det, bounds[j] / det, bounds[k] / det
        for si, sj, sk in itertools.product((1.0, -1.0), repeat=3):
            # on the faces s_i n_i . f = b_i (and j, k):
            # det f = s_i b_i (n_j x n_k) + s_j b_j (n_k x n_i) + s_k b_k (n_i x n_j)
            a, b, c = si * bi, sj * bj, sk * bk
            f = (a * cjk[0] + b * cki[0] + c * cij[0], a * cjk[1] + b * cki[1] + c * cij[1],
                 a * cjk[2] + b * cki[2] + c * cij[2])
            if all(abs(_dot(normals[l], f)) <= bounds[l] * (1.0 + INSIDE_TOL) for l in range(m)):
                verts.append(f)
                size = max(size, abs(f[0]), abs(f[1]), abs(f[2]))
    if not verts:
        return None
    tol = 1e-9 * max(size, 1.0)
    unique: list[Vec] = []
    for v in verts:
        if all(abs(v[0] - u[0]) > tol or abs(v[1] - u[1]) > tol or abs(v[2] - u[2]) > tol for u in unique):
            unique.append(v)
    tris: list[tuple[int, int, int]] = []
    seen: set[tuple[int, ...]] = set()
    for l, s in itertools.product(range(m), (1.0, -1.0)):
        n = (s * normals[l][0], s * normals[l][1], s * normals[l][2])  # outward normal of this face
        on = [i for i, v in enumerate(unique) if _dot(n, v) >= bounds[l] * (1.0 - ACTIVE_TOL)]
        if len(on) < 3 or tuple(on) in seen:  # no face here, or a face another slab already gave (same plane)
            continue
        seen.add(tuple(on))
        cx = sum(unique[i][0] for i in on) / len(on)
        cy = sum(unique[i][1] for i in on) / len(on)
        cz = sum(unique[i][2] for i in on) / len(on)
        u = (unique[on[0]][0] - cx, unique[on[0]][1] - cy, unique[on[0]][2] - cz)
        w = _cross(n, u)  # (u, w) span the face, counter-clockwise seen from outside (along n)
        ang = {i: math.atan2(_dot(w, (unique[i][0] - cx, unique[i][1] - cy, unique[i][2] - cz)),
                             _dot(u, (unique[i][0] - cx, unique[i][1] - cy, unique[i][2] - cz)) * norms[l])
               for i in on}
        ring = sorted(on, key=ang.__getitem__)
        tris.extend((ring[0], ring[t], ring[t + 1]) for t in range(1, len(ring) - 1))
    return unique, tris


__all__ = ["ACTIVE_TOL", "INSIDE_TOL", "SINGULAR_TOL", "slab_polytope"]
