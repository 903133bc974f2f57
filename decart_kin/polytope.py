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

from .vec3 import Vec, cross, dot

INSIDE_TOL = 1e-9  #: a candidate outside a slab by more than this (relative) is not a vertex
SINGULAR_TOL = 1e-9  #: three normals whose |det| / (|a||b||c|) is below this meet in no single point
MAX_SLABS = 8  #: more slabs than this: qhull (the triplets grow as m^3, the checks as m^4)




def slab_polytope(normals: list[Vec], bounds: list[float]) -> tuple[list[Vec], list[tuple[int, int, int]]] | None:
    """(vertices, outward triangles) of ``{f : |normals[i] · f| ≤ bounds[i]}``, or None to leave it to qhull.

    Args:
        normals: the slabs' normals (the foot-point Jacobian's columns of the joints that move it) [m/rad].
        bounds: each slab's half-width ``b_i > 0`` (the joint's torque limit) [N·m].

    Returns:
        The distinct vertices [N] and the triangles (vertex indices, wound outward); None when the set
        is unbounded (no three independent normals) or the faces do not close into one surface (nearly
        coinciding faces or ill-conditioned corners, where rounding decides): the caller then uses qhull.
    """
    m = len(normals)
    norms = [math.sqrt(dot(n, n)) for n in normals]
    verts: list[Vec] = []
    planes: list[set[int]] = []  #: per vertex, the faces (2 l for +n_l, 2 l + 1 for -n_l) it was built on
    size = 0.0
    for i, j, k in itertools.combinations(range(m), 3):
        ni, nj, nk = normals[i], normals[j], normals[k]
        cjk, cki, cij = cross(nj, nk), cross(nk, ni), cross(ni, nj)
        det = dot(ni, cjk)
        if abs(det) <= SINGULAR_TOL * norms[i] * norms[j] * norms[k]:
            continue
        bi, bj, bk = bounds[i] / det, bounds[j] / det, bounds[k] / det
        for si, sj, sk in itertools.product((1.0, -1.0), repeat=3):
            # on the faces s_i n_i . f = b_i (and j, k):
            # det f = s_i b_i (n_j x n_k) + s_j b_j (n_k x n_i) + s_k b_k (n_i x n_j)
            a, b, c = si * bi, sj * bj, sk * bk
            f = (a * cjk[0] + b * cki[0] + c * cij[0], a * cjk[1] + b * cki[1] + c * cij[1],
                 a * cjk[2] + b * cki[2] + c * cij[2])
            if all(abs(dot(normals[l], f)) <= bounds[l] * (1.0 + INSIDE_TOL) for l in range(m)):
                verts.append(f)
                planes.append({2 * i + (si < 0), 2 * j + (sj < 0), 2 * k + (sk < 0)})
                size = max(size, abs(f[0]), abs(f[1]), abs(f[2]))
    if not verts:
        return None
    tol = 1e-9 * max(size, 1.0)
    unique: list[Vec] = []
    on: list[set[int]] = []
    for v, p in zip(verts, planes, strict=True):
        for u, q in zip(unique, on, strict=True):
            if abs(v[0] - u[0]) <= tol and abs(v[1] - u[1]) <= tol and abs(v[2] - u[2]) <= tol:
                q |= p  # the same corner from another triple of faces (more than three faces meet there)
                break
        else:
            unique.append(v)
            on.append(set(p))
    tris: list[tuple[int, int, int]] = []
    seen: set[tuple[int, ...]] = set()
    for face in range(2 * m):
        l, s = face // 2, (-1.0 if face % 2 else 1.0)
        ids = tuple(i for i, p in enumerate(on) if face in p)
        if len(ids) < 3 or ids in seen:  # no face here, or a face another slab already gave (the same plane)
            continue
        seen.add(ids)
        n = (s * normals[l][0], s * normals[l][1], s * normals[l][2])  # outward normal of this face
        cx = sum(unique[i][0] for i in ids) / len(ids)
        cy = sum(unique[i][1] for i in ids) / len(ids)
        cz = sum(unique[i][2] for i in ids) / len(ids)
        u = (unique[ids[0]][0] - cx, unique[ids[0]][1] - cy, unique[ids[0]][2] - cz)
        w = cross(n, u)  # (u, w) span the face, counter-clockwise seen from outside (along n)
        ang = {i: math.atan2(dot(w, (unique[i][0] - cx, unique[i][1] - cy, unique[i][2] - cz)),
                             dot(u, (unique[i][0] - cx, unique[i][1] - cy, unique[i][2] - cz)) * norms[l])
               for i in ids}
        ring = sorted(ids, key=ang.__getitem__)
        tris.extend((ring[0], ring[t], ring[t + 1]) for t in range(1, len(ring) - 1))
    edges = [(a, b) for t in tris for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))]
    directed = set(edges)
    if not tris or len(directed) != len(edges) or any((b, a) not in directed for a, b in directed):
        return None  # not one closed surface: rounding decided a corner or a face
    return unique, tris


__all__ = ["INSIDE_TOL", "MAX_SLABS", "SINGULAR_TOL", "slab_polytope"]
