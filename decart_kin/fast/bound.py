"""The controller-free bound on FAST: inverse dynamics of the time-scaled reference swing (``fast_bound_s``).

The cubic swing (:mod:`~decart_kin.fast._swing`) is one path ``p(τ)``, τ = t / T ∈ [0, 1], run at any duration
T: ``ṗ = p'/T``, ``p̈ = p''/T²``. The **reference motion** is the leg's joint path along it:

* the hip pitch and the knee (and, on a leg with loops, the passive joints, which keep every loop closed)
  put the foot point on ``p(τ)`` (Gauss-Newton from the previous sample, residual < 1e-12 m);
* every other joint follows the posture target of the controller (:class:`~decart_kin.fast._simulate.PostureTarget`):
  under ``start_foot=leg_tilt`` it stays at its neutral value, under ``flat`` it moves from its start to
  its end value with ``s(τ) = 3τ² − 2τ³``.

Every leg here has more joints than the 3-D foot point constrains (six actuated, Cassie five plus its
passive loop joints), so it is redundant. The *path* (q, q') is the reference the controller is asked to
follow (its posture task pulls the other joints to exactly these values); its derivatives are exact:
``q' = A⁺ (p' − J_pres q'_pres)``, ``q'' = A⁺ (p'' − J̇q' − J_pres q''_pres)`` with A the foot (and loop)
Jacobian of the solved joints and J̇q' the classical drift (Pinocchio, at velocity q').

Inverse dynamics at duration T (``u = 1/T²``): ``τ(T) = M(q) q'' u + C(q, q') q' u + g(q) = b u + g``
(``crba``, ``nle`` and ``computeGeneralizedGravity``; they work on mimic models). With loops the actuated
torques and the loop forces solve ``S_aᵀ τ_a + J_rᵀ λ = M a + h`` (passive torques zero). With
``ankle_limits=rods`` the limited torques are the motors' ``T(q) τ`` and the ankle motor speeds
``J_m(q) q' √u`` (:class:`~decart_kin.fast.rod_limits.RodTaskSpaceQP`'s map). The limits are the
controller's (``tau_max``, ``v_max``, the rod rows).

**Minimum effort where the leg is redundant**: at each sample the state (q, q'√u) is the path's, but any
joint acceleration that gives the foot the reference acceleration (and keeps the loops closed) is
allowed. The largest u such that some acceleration keeps every limited torque in range is the LP
:func:`lp_max_u` over x = (y, λ, u), y = q̈ (scaled by u): ``J y = J q'' u``, ``J_r y + γ_r u = 0``,
``S_p(E x + g) = 0``, ``|E x + g| <= τ_max``, ``0 <= u <= u_speed`` (``E x = M y − J_rᵀ λ + c u``,
``u_speed = min (v_max/|q'|)²``). Its feasible u form an interval [0, u_k] (monotone in T), so the bound is
``T_bound = max_k 1/√u_k`` over the samples. At the path's own accelerations each limit is a closed form,

    |b_i u + g_i| <= τ_max,i   ⇔   u <= (τ_max,i − sign(b_i) g_i) / |b_i|     (needs |g_i| <= τ_max,i)
    |q'_i| √u <= v_max,i      ⇔   u <= (v_max,i / |q'_i|)²

which gives ``reference_accel_bound_s`` (no use of the redundancy) and, being a feasible point of the LP,
an upper bound of each sample's T: the LP runs only where such bounds exceed the best T found. When
gravity alone exceeds a limit somewhere on the path no duration satisfies it: the bound is None.

This is what exact tracking needs. The FAST controller tracks within the acceptance tolerances
(0.1 m/s, 3 % of L), so it can saturate the binding limit for a few ms and pass below the bound (T1,
Cassie): FAST ≥ T_bound is measured, not proven (docs/fast.md). The samples are ``N_SAMPLES`` uniform
values of τ (ends included); lift-off (τ = 0), where the torque bounds bind, is one of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, cast

import numpy as np

from ..errors import InvalidInput
from ._controller import BIG
from ._geometry import SwingGeometry
from ._leg_spec import LegSpec
from ._swing import CubicSwing

#: Samples of τ ∈ [0, 1] of the reference path (ends included; Δτ = 1/50; vs 401 samples the bound moves by < 0.1 %).
N_SAMPLES = 51
#: The bound is reported to this many decimals [s] (1 µs: a precision every platform reproduces).
BOUND_DECIMALS = 6

BoundKind = Literal["torque", "velocity", "motor_torque", "motor_velocity", "none"]


@dataclass(frozen=True)
class ReferencePath:
    """The reference joint path of a swing at unit duration (τ = t/T).

    Attributes:
        tau: (N,) sample values of τ. q (N, nq), dq (N, nv), ddq (N, nv): joint path and its τ-derivatives.
        ik_residual_m: largest foot (and loop) residual of the solved path [m].
        J (N, 3, nv): foot Jacobians. M (N, nv, nv), g (N, nv), c (N, nv): mass matrix, gravity and
            ``C(q, q') q'`` at each sample. Jr, gr: the rank-reduced loop rows ``J_r q'' + γ_r = 0`` per sample.
    """

    tau: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    ik_residual_m: float
    J: np.ndarray | None = None
    M: np.ndarray | None = None
    g: np.ndarray | None = None
    c: np.ndarray | None = None
    Jr: tuple[np.ndarray, ...] = ()
    gr: tuple[np.ndarray, ...] = ()


@dataclass(frozen=True)
class FastBound:
    """The controller-free bound of one leg under one set of parameters.

    Attributes:
        fast_bound_s: the shortest duration whose reference motion keeps every torque and speed within
            its limit [s] (rounded to ``BOUND_DECIMALS``); None when gravity alone exceeds a torque limit.
        kind: the limit that sets it (``torque``, ``velocity``, ``motor_torque``, ``motor_velocity``;
            ``none`` when no limit binds, bound 0).
        joint: the joint (or motor) of that limit. at_tau: where along the swing (τ = t/T) it binds.
        samples: number of τ samples. ik_residual_m: largest residual of the reference path [m].
        reference: what the reference motion is (one sentence).
        model: ``leg`` or ``rigid_twin`` (``springs=compliant``: the springs-locked twin's reference).
        reference_accel_bound_s: the same closed form with the reference path's own joint accelerations
            (no use of the redundancy) [s]; >= fast_bound_s.
        lp_samples: samples at which the LP was solved (the others cannot raise the bound).
        active: every limit active at the optimum of the binding sample (the leg's redundancy spreads
            the effort until several limits bind at once; ``joint`` is the first of them).
    """

    fast_bound_s: float | None
    kind: BoundKind
    joint: str | None
    at_tau: float | None
    samples: int
    ik_residual_m: float
    reference: str
    model: str = "leg"
    reference_accel_bound_s: float | None = None
    lp_samples: int = 0
    active: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"fast_bound_s": self.fast_bound_s, "kind": self.kind, "joint": self.joint, "at_tau": self.at_tau,
                "samples": self.samples, "ik_residual_m": self.ik_residual_m, "reference": self.reference,
                "model": self.model, "reference_accel_bound_s": self.reference_accel_bound_s,
                "lp_samples": self.lp_samples, "active": list(self.active)}


REFERENCE_TEXT = ("hip pitch and knee (and the passive joints closing the loops) put the foot on the cubic swing; "
                  "every other joint follows the controller's posture target")


def _solved_v(leg: LegSpec) -> list[int]:
    m = leg.model
    iv = [m.joints[leg.hip_pitch_id].idx_v, m.joints[leg.knee_id].idx_v]
    iv += [i for i, a in enumerate(leg.actuated_v) if not a and i not in iv]
    return iv


def reference_path(leg: LegSpec, geometry: SwingGeometry, moving_posture: bool,
                   n: int = N_SAMPLES, rank: int | None = None) -> ReferencePath:
    """The reference joint path and its exact τ-derivatives at ``n`` uniform samples (module docstring).

    ``rank``: the number of independent loop rows kept (the controller's; default: their rank at the start).
    """
    import pinocchio as pin

    from .loops import loop_terms

    m = leg.model
    d = m.createData()
    nv = m.nv
    fid = leg.foot_frame_id
    G = geometry
    solved = _solved_v(leg)
    pres = [i for i in range(nv) if i not in solved]
    pres_q = []
    for i in pres:  # a prescribed joint must be 1-DoF: its q index then follows from its v index
        j = next(j for j in range(1, m.njoints) if m.joints[j].idx_v <= i < m.joints[j].idx_v + m.joints[j].nv)
        if m.joints[j].nq != 1 or m.joints[j].nv != 1:
            raise InvalidInput(f"FAST bound: joint {m.names[j]!r} is neither solved nor 1-DoF")
        pres_q.append(m.joints[j].idx_q)
    qs, qe = np.asarray(G.q_start, float), np.asarray(G.q_end, float)
    dpres = (qe[pres_q] - qs[pres_q]) if moving_posture else np.zeros(len(pres))
    tau = np.linspace(0.0, 1.0, n)
    sw = CubicSwing(G.p_start, G.p_end, G.up, G.apex_m, 1.0)
    P, dP, ddP = sw.evaluate(tau)
    s = 3 * tau**2 - 2 * tau**3
    ds = 6 * tau - 6 * tau**2
    dds = 6 - 12 * tau
    loops = bool(leg.loops)
    if loops and rank is None:
        _, Jc0, _ = loop_terms(leg, d, qs)
        sv = np.linalg.svd(Jc0, compute_uv=False)
        rank = int(np.sum(sv > 1e-8 * max(1.0, float(sv.max()))))
    Q = np.empty((n, m.nq))
    DQ = np.zeros((n, nv))
    DDQ = np.zeros((n, nv))
    q = qs.copy()
    zero = np.zeros(nv)
    lwa = pin.LOCAL_WORLD_ALIGNED
    worst = 0.0
    n_loop = 3 * len(leg.loops)
    zl = np.zeros(n_loop)

    def rows(q, v):
        pin.forwardKinematics(m, d, q, v, zero)
        pin.computeJointJacobians(m, d)
        pin.updateFramePlacement(m, d, fid)
        J = pin.getFrameJacobian(m, d, fid, lwa)[:3]
        drift = pin.getFrameClassicalAcceleration(m, d, fid, lwa).linear
        p = d.oMf[fid].translation.copy()
        if loops:
            e, Jc, gam = loop_terms(leg, d, q, v, kinematics=False)
            return p, np.vstack([J, Jc]), np.concatenate([drift, gam]), e
        return p, J, drift, zl

    def lsq(A, b):  # minimum-norm least squares on the solved joints (tree legs: a 2-column normal equation)
        As = A[:, solved]
        if loops:  # a ball joint on a rod may spin freely about the rod: rank-deficient columns
            return np.linalg.lstsq(As, b, rcond=None)[0]
        return np.linalg.solve(As.T @ As, As.T @ b)

    v = np.zeros(nv)
    a = np.zeros(nv)
    JJ = np.empty((n, 3, nv))
    MM = np.empty((n, nv, nv))
    GG = np.empty((n, nv))
    CC = np.empty((n, nv))
    JR: list[np.ndarray] = []
    GR: list[np.ndarray] = []
    world = pin.Convention.WORLD
    for k in range(n):
        if k:  # predictor: the previous sample's Taylor step
            h = tau[k] - tau[k - 1]
            q = pin.integrate(m, q, v * h + 0.5 * a * h * h)
        q[pres_q] = qs[pres_q] + s[k] * dpres
        target = np.concatenate([P[k], zl])
        for _ in range(30):
            p, A, _, e = rows(q, zero)
            err = target - np.concatenate([p, e])
            if float(np.abs(err).max()) < 1e-12:
                break
            dv = np.zeros(nv)
            dv[solved] = lsq(A, err)
            q = pin.integrate(m, q, dv)
        worst = max(worst, float(np.abs(err).max()))
        v = np.zeros(nv)
        v[pres] = ds[k] * dpres
        rhs_v = np.concatenate([dP[k], zl])
        v[solved] = lsq(A, rhs_v - A[:, pres] @ v[pres])
        _, A2, drift, _ = rows(q, v)
        a = np.zeros(nv)
        a[pres] = dds[k] * dpres
        rhs_a = np.concatenate([ddP[k], zl]) - drift
        a[solved] = lsq(A2, rhs_a - A2[:, pres] @ a[pres])
        # the velocity and acceleration rows must hold exactly (the solved joints span the foot path)
        worst = max(worst, float(np.abs(A @ v - rhs_v).max()) / max(1.0, float(np.abs(rhs_v).max())),
                    float(np.abs(A2 @ a - rhs_a).max()) / max(1.0, float(np.abs(rhs_a).max())))
        Q[k], DQ[k], DDQ[k] = q, v, a
        JJ[k] = A2[:3]
        MM[k] = pin.crba(m, d, q, world)
        GG[k] = pin.computeGeneralizedGravity(m, d, q)
        CC[k] = pin.nle(m, d, q, v) - GG[k]
        if loops:
            Jc, gam = A2[3:], drift[3:]
            U = np.linalg.svd(Jc, full_matrices=False)[0][:, :rank]
            JR.append(U.T @ Jc)
            GR.append(U.T @ gam)
    if worst > 1e-6:
        raise InvalidInput(f"FAST bound: the reference path of {leg.name} cannot follow the swing with its hip pitch "
                           f"and knee (residual {worst:.3g})")
    return ReferencePath(tau, Q, DQ, DDQ, worst, JJ, MM, GG, CC, tuple(JR), tuple(GR))


def _sample_terms(leg: LegSpec, ctrl, path: ReferencePath, k: int, names: list[str]):
    """The inverse dynamics of sample k as an LP over x = (y, λ, u), y = q̈ T⁻²-scaled accelerations.

    Returns (Aeq, beq, E, g_t, names, lim, speed_u) with: the equalities ``Aeq x = beq`` (foot
    acceleration along the path, loop rows, zero passive torques), the limited torques ``E x + g_t``
    (|·| <= lim), and the largest u the path's joint (and ankle motor) speeds allow. At the path's own
    accelerations, x_ref = (q'' u, λ_ref u..., u) is feasible (the reference's closed form).
    """
    m = leg.model
    nv = m.nv
    q, v, a = path.q[k], path.dq[k], path.ddq[k]
    J, M, g, c = path.J[k], path.M[k], path.g[k], path.c[k]  # type: ignore[index]
    act = np.array(leg.actuated_v, dtype=bool)
    if leg.loops:
        Jr, gr = path.Jr[k], path.gr[k]
    else:
        Jr, gr = np.zeros((0, nv)), np.zeros(0)
    r = Jr.shape[0]
    # torque of every joint: M y - J_rᵀ λ + c u + g
    E = np.hstack([M, -Jr.T, c[:, None]])
    rows_eq = [np.hstack([J, np.zeros((3, r)), -(J @ a)[:, None]])]  # J y + drift u = p'' u = (J q'' + drift) u
    beq = [np.zeros(3)]
    if r:
        rows_eq.append(np.hstack([Jr, np.zeros((r, r)), gr[:, None]]))
        beq.append(np.zeros(r))
    pas = np.nonzero(~act)[0]
    if len(pas):
        rows_eq.append(E[pas])
        beq.append(-g[pas])
    Aeq = np.vstack(rows_eq)
    tau_max = np.asarray(ctrl.tau_max, float)
    v_max = np.asarray(ctrl.v_max, float)
    lim_rows = [(E[i], g[i], float(tau_max[i]), "torque", names[i]) for i in np.nonzero(act)[0]]
    speeds = [(abs(float(v[i])), float(v_max[i]), "velocity", names[i]) for i in range(nv)]
    if hasattr(ctrl, "motor_map"):  # ankle_limits=rods: the leg-length and ankle motors' torques and speeds
        from .rod_limits import ANKLE_MOTORS, LEG_LENGTH_MOTOR

        Tm, Jm = ctrl.motor_map(q)
        idx = [ctrl.i_ll, ctrl.i_r, ctrl.i_p]
        lim_rows = [row for i, row in zip(np.nonzero(act)[0], lim_rows, strict=True) if i not in idx]
        for i, nm in zip(idx, (LEG_LENGTH_MOTOR, *ANKLE_MOTORS), strict=True):
            lim_rows.append((Tm[i] @ E, float(Tm[i] @ g), float(np.asarray(ctrl.lim)[i]), "motor_torque", nm))
        w = Jm @ v
        speeds += [(abs(float(w[j])), float(ctrl.mv_max[j]), "motor_velocity", ANKLE_MOTORS[j]) for j in range(2)]
    lim_rows = [row for row in lim_rows if row[2] < BIG]
    speeds = [s for s in speeds if s[1] < BIG]
    return Aeq, np.concatenate(beq), lim_rows, speeds, a, Jr


def _speed_cap(speeds) -> tuple[float, str | None, str | None]:
    """(largest u the speeds allow, kind, name of the binding one)."""
    best, kind, name = math.inf, None, None
    for w, vm, k, nm in speeds:
        if w > 0 and (vm / w) ** 2 < best:
            best, kind, name = (vm / w) ** 2, k, nm
    return best, kind, name


def _ref_u(lim_rows, x_dir: np.ndarray, x_g: np.ndarray) -> float:
    """Closed form along one direction: the largest u with |row·(x_dir u + x_g) + g| <= lim for every row.

    ``lim_rows`` as packed by :func:`_pack` (R, g, lim); -1 when gravity alone breaks a row.
    """
    R, g, lim = lim_rows[0], lim_rows[1], lim_rows[2]
    bb = R @ x_dir
    gg = R @ x_g + g
    if np.any(np.abs(gg) > lim * (1 + 1e-12)):
        return -1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(bb != 0, (lim - np.sign(bb) * gg) / np.abs(bb), np.inf)
    return float(u.min()) if len(u) else math.inf


def _pack(rows, n: int) -> tuple:
    """(R (k, n), g (k,), lim (k,), tags) of a list of (row, g, lim, kind, name)."""
    if not rows:
        return np.zeros((0, n)), np.zeros(0), np.zeros(0), []
    return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]), np.array([r[2] for r in rows]),
            [(r[3], r[4]) for r in rows])


#: Largest u = 1/T² the LP considers (T >= 1 ms).
U_CAP = 1e6


def lp_max_u(Aeq: np.ndarray, beq: np.ndarray, lim_rows, u_cap: float):
    """Max u over x = (y, λ, u) with Aeq x = beq, |row·x + g| <= lim, 0 <= u <= u_cap (exact, by vertex enumeration).

    The equalities are eliminated (x = x_p + N w, N an orthonormal null-space basis); the LP in w (a few
    dimensions: the leg's redundancy plus u) has its optimum at a vertex, so every choice of dim(w) active
    constraints is solved at once (batched), the feasible vertices kept and the largest u taken.
    Returns (u, x, active) — u < 0 and x None when no u >= 0 is feasible (gravity alone exceeds a limit);
    ``active``: the (kind, name) of the limit rows active at the optimum.
    """
    import itertools

    x_p = np.linalg.lstsq(Aeq, beq, rcond=None)[0]
    _, sv, Vt = np.linalg.svd(Aeq)
    rk = int(np.sum(sv > 1e-10 * max(1.0, float(sv.max()))))
    N = Vt[rk:].T  # (n, k)
    k = N.shape[1]
    R, g, lim, tg = lim_rows
    a = R @ N
    base = R @ x_p + g
    e_u = N[-1]
    G = np.vstack([a, -a, -e_u[None], e_u[None]])
    h = np.concatenate([lim - base, lim + base, [float(x_p[-1]), u_cap - float(x_p[-1])]])
    tags = list(tg) + list(tg) + [("u", None), ("cap", None)]
    tol = 1e-9 * (1.0 + np.abs(h))
    if k == 0:
        return (float(x_p[-1]), x_p, []) if bool(np.all(h >= -tol)) else (-1.0, None, [])
    key = (len(G), k)
    combos = _COMBOS.get(key)
    if combos is None:
        combos = _COMBOS[key] = np.array(list(itertools.combinations(range(len(G)), k)))
    A = G[combos]  # (c, k, k)
    det = np.linalg.det(A)
    scale = np.prod(np.linalg.norm(A, axis=2), axis=1)
    good = np.abs(det) > 1e-10 * scale
    A, cb = A[good], combos[good]
    W = np.linalg.solve(A, h[cb][..., None])[..., 0]  # (c, k)
    feas = np.all(W @ G.T - h <= tol, axis=1)
    if not feas.any():
        return -1.0, None, []
    u = x_p[-1] + W[feas] @ e_u
    i = int(np.argmax(u))
    w = W[feas][i]
    x = x_p + N @ w
    # the dual of the optimal vertex: du/dh_j = μ_j (G_activeᵀ μ = e_u); rank the limits by μ_j h_j, the
    # gain in u per relative increase of that limit (the "most limiting" first)
    act = cb[feas][i]
    try:
        mu = np.linalg.solve(G[act].T, e_u)
    except np.linalg.LinAlgError:
        mu = np.ones(len(act))
    lims = np.concatenate([lim, lim, [0.0, 0.0]])
    order = sorted(range(len(act)), key=lambda j: -mu[j] * lims[act[j]])
    active = [tags[act[j]] for j in order if tags[act[j]][0] not in ("u", "cap") and mu[j] > 1e-12]
    return float(u[i]), x, active


_COMBOS: dict[tuple[int, int], np.ndarray] = {}


def fast_bound(runner) -> FastBound:
    """The :class:`FastBound` of a trial runner's leg, with the limits its controller applies."""
    leg, geom, ctrl = runner.leg, runner.geometry, runner.ctrl
    model = "leg"
    if getattr(leg, "rigid_twin", None) is not None and hasattr(ctrl, "inner"):  # springs=compliant
        leg, geom, ctrl, model = leg.rigid_twin, runner.twin_geometry, ctrl.inner, "rigid_twin"
    moving = bool(getattr(runner.posture, "moving", False))
    key = (id(leg), id(geom), moving, _limits_key(ctrl))
    hit = _MEMO.get(key)
    if hit is not None and hit[0] is leg and hit[1] is geom:  # the same objects (an id is reused after a free)
        return hit[2]
    path = _path(leg, geom, moving, getattr(ctrl, "rank", None))
    res = _bound_of_path(leg, ctrl, path, model)
    if len(_MEMO) >= _MEMO_MAX:
        _MEMO.clear()
    _MEMO[key] = (leg, geom, res)
    return res


def _limits_key(ctrl) -> tuple:
    parts: list = [np.asarray(ctrl.tau_max, float).tobytes(), np.asarray(ctrl.v_max, float).tobytes()]
    if hasattr(ctrl, "motor_map"):
        parts += [np.asarray(ctrl.lim, float).tobytes(), np.asarray(ctrl.mv_max, float).tobytes(), "rods"]
    return tuple(parts)


#: Bounds and reference paths per (leg, geometry, ...): a study asks again for every trial runner it builds.
_MEMO: dict[tuple, tuple[LegSpec, SwingGeometry, FastBound]] = {}
_PATHS: dict[tuple, tuple[LegSpec, SwingGeometry, ReferencePath]] = {}
_MEMO_MAX = 64


def _path(leg: LegSpec, geom: SwingGeometry, moving: bool, rank: int | None) -> ReferencePath:
    key = (id(leg), id(geom), moving, rank)
    hit = _PATHS.get(key)
    if hit is not None and hit[0] is leg and hit[1] is geom:
        return hit[2]
    path = reference_path(leg, geom, moving, rank=rank)
    if len(_PATHS) >= _MEMO_MAX:
        _PATHS.clear()
    _PATHS[key] = (leg, geom, path)
    return path


def _bound_of_path(leg: LegSpec, ctrl, path: ReferencePath, model: str) -> FastBound:
    """The bound over the path's samples: the LP at the samples that can set it (exact pruning).

    Any feasible point of a sample's LP gives a lower bound of its u (an upper bound of its T): the
    reference's own accelerations (``reference_accel_bound_s``), and the best LP solution found so far moved
    into this sample's feasible directions. The LP is solved at the samples in decreasing order of that
    estimate, while the estimate exceeds the largest T found; no other sample can raise the bound.
    """
    n = len(path.tau)
    nvv = leg.model.nv
    names = list(leg.joint_names)
    terms: dict[int, tuple] = {}

    def term(k: int) -> tuple:
        """(Aeq, beq, packed rows, u_v, speed kind, speed name, x0, dx) of sample k, and its t_ref."""
        if k in terms:
            return terms[k]
        Aeq, beq, lim_rows, speeds, a, Jr = _sample_terms(leg, ctrl, path, k, names)
        u_v, kv, nv_ = _speed_cap(speeds)
        r = Jr.shape[0]
        # the reference's own point x(u) = x0 + u dx: y = q'' u, λ from the passive rows (gravity part in x0)
        x1 = np.concatenate([a, np.zeros(r), [1.0]])
        x0 = np.zeros(nvv + r + 1)
        if r:
            lam_cols = Aeq[:, nvv:nvv + r]
            for x in (x1, x0):
                x[nvv:nvv + r] = np.linalg.lstsq(lam_cols, beq - Aeq @ x, rcond=None)[0]
        dx = x1 - x0
        packed = _pack(lim_rows, len(dx))
        u_r = min(_ref_u(packed, dx, x0), u_v)
        t = math.inf if u_r < 0 else (1 / math.sqrt(u_r) if u_r > 0 else 0.0)
        terms[k] = (Aeq, beq, packed, u_v, kv, nv_, x0, dx, t)
        return terms[k]

    if not leg.loops and all(leg.actuated_v) and not hasattr(ctrl, "motor_map"):
        t_ref = _tree_reference_T(ctrl, path)  # the same closed form, all samples at once
    else:
        t_ref = np.array([term(k)[8] for k in range(n)])
    best_T = 0.0
    arg: tuple[BoundKind, str | None, float | None] = ("none", None, None)
    active_best: list = []
    lps = 0

    def solve(k: int) -> tuple[float, np.ndarray | None] | FastBound:
        nonlocal best_T, arg, active_best, lps
        Aeq, beq, lim_rows, u_v, kv, nv_, x0, dx, _ = term(k)
        u, x, active = lp_max_u(Aeq, beq, lim_rows, min(u_v, U_CAP))
        lps += 1
        if u < 0 or x is None:
            R, g, lim, tg = lim_rows
            over = np.nonzero(np.abs(R @ x0 + g) > lim)[0]
            bad = tg[int(over[0])] if len(over) else ("torque", None)
            return FastBound(None, cast(BoundKind, bad[0]), bad[1], round(float(path.tau[k]), 6), n, path.ik_residual_m,
                             REFERENCE_TEXT, model, _r(float(np.max(t_ref))), lps)
        T = 1 / math.sqrt(u) if 0 < u < U_CAP * (1 - 1e-9) else 0.0  # at the cap: no limit binds
        if T > best_T:
            if u >= u_v * (1 - 1e-9):
                kind, name, active = kv, nv_, [(kv, nv_)]
            else:
                kind, name = active[0] if active else ("none", None)
            best_T, arg, active_best = T, (cast(BoundKind, kind or "none"), name, float(path.tau[k])), active
        return T, (None if u <= 0 else (x - x0) / u)

    # In decreasing order of the reference's T: a sample can raise the bound only if a feasible point of its
    # LP says so — its reference point (t_ref), or the LP direction of the nearest solved sample moved into
    # its feasible directions; the LP is solved only where both exceed the best T so far.
    dirs: dict[int, np.ndarray] = {}
    for k in (int(i) for i in np.argsort(-t_ref, kind="stable")):
        if t_ref[k] <= best_T:
            break
        if dirs:
            near = min(dirs, key=lambda j: abs(j - k))
            Aeq, beq, lim_rows, u_v, _, _, x0, dx, _ = term(k)
            _, sv, Vt = np.linalg.svd(Aeq)
            N = Vt[int(np.sum(sv > 1e-10 * max(1.0, float(sv.max())))):].T
            cand = dx + N @ (N.T @ (dirs[near] - dx))
            u_c = min(_ref_u(lim_rows, cand, x0), u_v)
            if u_c > 0 and 1 / math.sqrt(u_c) <= best_T:
                continue
        out = solve(k)
        if isinstance(out, FastBound):
            return out
        if out[1] is not None:
            dirs[k] = out[1]
    return FastBound(_r(best_T), arg[0], arg[1], None if arg[2] is None else round(arg[2], 6), n,
                     path.ik_residual_m, REFERENCE_TEXT, model, _r(float(np.max(t_ref))), lps,
                     tuple(dict.fromkeys(nm for _, nm in active_best if nm)))


def _tree_reference_T(ctrl, path: ReferencePath) -> np.ndarray:
    """(N,) T of the reference's own accelerations at each sample of a tree leg (the closed form, batched)."""
    lim = np.where(np.asarray(ctrl.tau_max, float) >= BIG, np.inf, ctrl.tau_max)
    vmax = np.where(np.asarray(ctrl.v_max, float) >= BIG, np.inf, ctrl.v_max)
    b = np.einsum("kij,kj->ki", path.M, path.ddq) + path.c  # type: ignore[arg-type]
    g = path.g
    with np.errstate(divide="ignore", invalid="ignore"):
        u_t = np.where((b != 0) & np.isfinite(lim), (lim - np.sign(b) * g) / np.abs(b), np.inf).min(axis=1)
        u_v = np.where((path.dq != 0) & np.isfinite(vmax), (vmax / np.abs(path.dq)) ** 2, np.inf).min(axis=1)
    u = np.minimum(u_t, u_v)
    bad = np.any(np.abs(g) > lim * (1 + 1e-12), axis=1)  # type: ignore[arg-type]
    with np.errstate(divide="ignore"):
        T = np.where(u > 0, 1 / np.sqrt(u), 0.0)
    return np.where(bad, np.inf, T)


def _r(T: float) -> float | None:
    return round(T, BOUND_DECIMALS) if math.isfinite(T) else None
