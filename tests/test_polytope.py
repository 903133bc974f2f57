"""The plain-float slab polytope against qhull: the same vertices, a closed outward surface of the same volume."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull, HalfspaceIntersection

from decart_kin.capability import force_polytope, joint_limits, point_jacobian
from decart_kin.design import default_design
from decart_kin.polytope import slab_polytope

RNG = np.random.default_rng(21)


def _qhull_vertices(cols: np.ndarray, tau: np.ndarray) -> np.ndarray:
    rows = np.vstack([np.hstack([cols, -tau[:, None]]), np.hstack([-cols, -tau[:, None]])])
    pts = HalfspaceIntersection(rows, np.zeros(3)).intersections
    return pts[ConvexHull(pts).vertices]


def _same_points(P: np.ndarray, Q: np.ndarray, tol: float) -> bool:
    d = np.linalg.norm(P[:, None, :] - Q[None, :, :], axis=-1)
    return len(P) == len(Q) and d.min(axis=1).max() < tol and d.min(axis=0).max() < tol


def _check(cols: np.ndarray, tau: np.ndarray, V: np.ndarray, F: np.ndarray) -> None:
    ref = _qhull_vertices(cols, tau)
    size = float(np.abs(ref).max())
    assert _same_points(V, ref, 1e-9 * size), (len(V), len(ref))
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    volume = float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)  # > 0 only when wound outward
    assert volume == pytest.approx(ConvexHull(ref).volume, rel=1e-9)
    edges = {(int(t[i]), int(t[(i + 1) % 3])) for t in F for i in range(3)}
    assert len(edges) == 3 * len(F) and all((j, i) in edges for i, j in edges)  # closed, each edge once each way
    for t in F:  # every triangle lies on a slab face and faces out of it
        p = V[t]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        for sign in (1.0, -1.0):
            on = np.all(np.abs(sign * p @ cols.T - tau) <= 1e-7 * tau, axis=0)
            if on.any():
                assert sign * cols[np.flatnonzero(on)[0]] @ n > 0
                break
        else:
            raise AssertionError("a triangle on no slab face")


def _slabs(cols: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    out = slab_polytope([tuple(c) for c in cols.tolist()], tau.tolist())
    assert out is not None
    return np.array(out[0]), np.array(out[1])


def test_random_slab_polytopes_match_qhull():
    """3 to 7 slabs of random directions and widths."""
    checked = 0
    for _ in range(80):
        m = int(RNG.integers(3, 8))
        cols = RNG.normal(size=(m, 3))
        tau = RNG.uniform(0.5, 3.0, m)
        if np.linalg.svd(cols, compute_uv=False)[2] < 1e-2:
            continue
        _check(cols, tau, *_slabs(cols, tau))
        checked += 1
    assert checked >= 60


def test_degenerate_vertices_come_out_once_and_parallel_normals_are_skipped():
    """A cube cut by a slab through its corners: four faces meet at two corners; a repeated normal adds nothing."""
    cols = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1.0, 1.0], [2.0, 0, 0]])
    tau = np.array([1.0, 1.0, 1.0, 3.0, 2.0])  # |x + y + z| <= 3 touches the cube at (1,1,1) and (-1,-1,-1)
    V, F = _slabs(cols, tau)
    assert len(V) == 8  # the cube's corners, each once
    _check(cols, tau, V, F)


def test_an_unbounded_set_is_none():
    cols = np.array([[1.0, 0, 0], [0, 1.0, 0], [1.0, 1.0, 0]])  # no normal out of the x-y plane
    assert slab_polytope([tuple(c) for c in cols.tolist()], [1.0, 1.0, 1.0]) is None


@pytest.mark.parametrize("leg", ["decart", "serial"])
def test_force_polytopes_of_both_legs_match_qhull(leg):
    """The explorer's force polytopes at random poses: qhull's vertex set and volume, outward faces."""
    d = default_design()
    lo, hi, _, tau = joint_limits(d, leg)
    checked = 0
    for _ in range(30):
        q = RNG.uniform(lo + 0.15 * (hi - lo), hi - 0.15 * (hi - lo))
        _, J = point_jacobian(d, q, leg=leg)
        P = force_polytope(J, tau)
        if P.capped:
            continue
        keep = np.linalg.norm(J, axis=0) > 1e-9
        _check(J[:, keep].T, tau[keep], P.vertices_n, P.faces)
        checked += 1
    assert checked >= 25


def _closed_volume(V: np.ndarray, F: np.ndarray) -> float:
    edges = [(int(t[i]), int(t[(i + 1) % 3])) for t in F for i in range(3)]
    directed = set(edges)
    assert len(directed) == len(edges) and all((j, i) in directed for i, j in directed), "not a closed surface"
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def test_nearly_coinciding_or_ill_conditioned_slabs_still_give_qhulls_polytope():
    """Faces 1e-7 apart, or corners from nearly parallel normals: a closed surface of qhull's volume (found in review).

    Before: face membership used a looser tolerance than the vertices, so two nearly coinciding faces took
    each other's corners (24 overlapping triangles, volume 8.667 for a cube of 8).
    """
    J = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1e-7]], float).T
    P = force_polytope(J, np.array([1.0, 1.0, 1.0, 1.0 + 5e-8]))
    assert _closed_volume(P.vertices_n, P.faces) == pytest.approx(ConvexHull(P.vertices_n).volume, rel=1e-9)
    assert _closed_volume(P.vertices_n, P.faces) == pytest.approx(8.0, rel=1e-6)
    checked = 0
    for _ in range(100):
        cols = RNG.normal(size=(4, 3))
        cols[3] = cols[2] + 1e-7 * RNG.normal(size=3)  # nearly the same slab twice
        tau = RNG.uniform(0.5, 3.0, 4) * (1e-4 if checked % 2 else 1.0)
        P = force_polytope(cols.T, tau, cap_n=1e12)
        ref = _qhull_vertices(cols, tau)
        assert _closed_volume(P.vertices_n, P.faces) == pytest.approx(ConvexHull(ref).volume, rel=1e-6)
        checked += 1
    assert checked == 100


def test_many_slabs_go_to_qhull_and_bad_limits_are_refused():
    cols = RNG.normal(size=(40, 3))
    tau = RNG.uniform(0.5, 3.0, 40)
    P = force_polytope(cols.T, tau)
    assert _closed_volume(P.vertices_n, P.faces) == pytest.approx(ConvexHull(_qhull_vertices(cols, tau)).volume,
                                                                    rel=1e-9)
    from decart_kin.errors import InvalidInput

    for bad in (0.0, -1.0, float("nan"), float("inf")):
        t = tau[:4].copy()
        t[2] = bad
        with pytest.raises(InvalidInput, match=r"torque_limits_nm\[2\].*> 0"):
            force_polytope(cols[:4].T, t)
