"""Statics of the linkage: every rod's end points, transmission angles, load shares and forces at a pose.

Static model for load shares: every rod is an axial spring of the same stiffness k. A
front/rear pair carries its channel's torque T in the stiffness-weighted least-squares
way (rod i with signed moment arm s_i takes force -s_i T / sum(s^2)); the two pushrods
are statically determinate. See :mod:`decart_kin.rods`.
"""

from __future__ import annotations

import math

import numpy as np

from ._geometry import SIGNS, LeverSolution, LinkageCore, angle_between, det_inv, margins, pair_angles, unit_dir
from ._results import N_RODS, RodState


def rod_state(
    core: LinkageCore, j3: np.ndarray, roll: np.ndarray, pitch: np.ndarray, raw: LeverSolution, tau: np.ndarray
) -> RodState:
    """Every rod's end points, angles and loads at joint states (...,) [rad] with the lever solution ``raw``.

    ``tau`` (..., 2) is the (roll, pitch) torque [N·m] the rods deliver to the foot.
    """
    g = core.g
    shape = j3.shape
    c3, s3 = np.cos(j3), np.sin(j3)
    zero = np.zeros(shape)
    L = np.stack([zero, zero, zero - core.l1], -1)
    K1 = L + core.l2 * np.stack([-s3, zero, -c3], -1)
    K2 = K1 - np.array([0.0, 0.0, core.l3])
    A = K2 + core.l2 * np.stack([s3, zero, -c3], -1)
    t_dir = unit_dir(j3 + 0.5 * math.pi)
    k_dir = unit_dir(np.full(shape, core.kappa))

    # pushrods: statics and the shin-frame loop
    Jp, F, T, d, dFr, dFp, dT = core.pushrod_jacobian(roll, pitch, raw.alpha)
    n = d / np.linalg.norm(d, axis=-1, keepdims=True)
    G = np.stack([(n * dFr).sum(-1), (n * dFp).sum(-1)], axis=-1)  # (..., 2 rods, 2 q): d length / d q
    Ginv, _ = det_inv(G)
    push_force = -np.einsum("...ji,...j->...i", Ginv, tau)  # t = -G^-T tau (tension > 0)
    Jinv, _ = det_inv(Jp)
    motor_torque = np.einsum("...ji,...j->...i", Jinv, tau)  # tau_m = J^-T tau
    lever_mu = angle_between(T * np.array([1.0, 0.0, 1.0]), d)  # lever arm: pivot (0, y, 0) to tip
    foot_arm = F - np.array([0.0, 0.0, -core.l2])
    foot_mu = angle_between(foot_arm, d)
    _, lever_margin = margins(lever_mu)
    _, foot_margin = margins(foot_mu)

    # shin frame -> hip_link frame: rotate by Ry(-j3) about y, origin at K2
    def shin_to_hip(p: np.ndarray) -> np.ndarray:
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        c, s = c3[..., None], s3[..., None]  # Ry(-j3): x' = c x - s z, z' = s x + c z
        return np.stack([c * x - s * z, y, s * x + c * z], -1) + K2[..., None, :]

    T_h, F_h = shin_to_hip(T), shin_to_hip(F)

    delta = pair_angles(core, j3, raw.motor)  # (..., 2, 4)
    mu, margin = margins(delta)
    s_arm = np.sin(delta) * np.array([g.thigh_crank_radius] * 2 + [g.knee_crank_radius] * 2)
    sq = s_arm * s_arm
    share_pairs = np.concatenate(
        [sq[..., 0:2] / sq[..., 0:2].sum(-1, keepdims=True), sq[..., 2:4] / sq[..., 2:4].sum(-1, keepdims=True)], -1
    )
    force_pairs = np.concatenate(
        [
            -s_arm[..., 0:2] * motor_torque[..., :, None] / sq[..., 0:2].sum(-1, keepdims=True),
            -s_arm[..., 2:4] * motor_torque[..., :, None] / sq[..., 2:4].sum(-1, keepdims=True),
        ],
        -1,
    )
    af = np.abs(push_force)
    push_share = af / np.where(af.sum(-1, keepdims=True) > 0, af.sum(-1, keepdims=True), 1.0)

    ends = np.empty(shape + (N_RODS, 2, 3))
    trans = np.empty(shape + (N_RODS,))
    marg = np.empty(shape + (N_RODS,))
    share = np.empty(shape + (N_RODS,))
    force = np.empty(shape + (N_RODS,))
    active = np.empty(shape + (N_RODS,), dtype=bool)
    pivots: dict[str, np.ndarray] = {
        "hip_pitch_axis": np.zeros(shape + (3,)),
        "leg_length_axis": L,
        "knee_upper_axis": K1,
        "knee_lower_axis": K2,
        "ankle": A,
    }
    phases = np.array([g.thigh_front_phase, g.thigh_rear_phase, g.knee_front_phase, g.knee_rear_phase])
    radii = np.array([g.thigh_crank_radius] * 2 + [g.knee_crank_radius] * 2)
    nominal = np.array([core.l2] * 2 + [core.knee_rod_len] * 2)
    # the 8 pair rods at once: (..., channel, rod k, 3); rod k runs motor -> idler (k < 2) or idler -> lever
    arm = radii[:, None] * unit_dir(raw.motor[..., :, None] + phases)
    lateral = np.array([[0.0, sgn * g.lateral_offset, 0.0] for sgn in SIGNS])  # (channel, 3)
    M = L[..., None, :] + core.o + lateral
    Q = K1[..., None, :] + core.o + lateral
    Kl = K2[..., None, :] + lateral
    p0 = np.stack([M, M, Q, Q], axis=-2)
    p1 = np.stack([Q, Q, Kl, Kl], axis=-2)
    e0, e1 = p0 + arm, p1 + arm
    rod = e1 - e0
    length_err = np.abs(np.linalg.norm(rod, axis=-1) - nominal)  # (..., 2, 4)
    # the thigh and knee rods must also stay parallel to their links (the parallelogram condition)
    ref = np.stack([t_dir, t_dir, k_dir, k_dir], axis=-2)[..., None, :, :]
    parallel_err = np.linalg.norm(rod - nominal[:, None] * ref, axis=-1)
    # in each pair the rod with the larger share is active (the front one on a tie)
    active_pairs = np.stack(
        [
            share_pairs[..., 0] >= share_pairs[..., 1],
            share_pairs[..., 1] > share_pairs[..., 0],
            share_pairs[..., 2] >= share_pairs[..., 3],
            share_pairs[..., 3] > share_pairs[..., 2],
        ],
        axis=-1,
    )
    push_err = np.abs(np.linalg.norm(F_h - T_h, axis=-1) - core.rho)  # (..., 2)
    for c in range(2):
        ch = "ab"[c]
        pivots[f"motor_{ch}"], pivots[f"idler_{ch}"], pivots[f"lever_{ch}"] = M[..., c, :], Q[..., c, :], Kl[..., c, :]
        pivots[f"ball_{ch}"] = F_h[..., c, :]
        pair, i = slice(5 * c, 5 * c + 4), 5 * c + 4
        ends[..., pair, 0, :], ends[..., pair, 1, :] = e0[..., c, :, :], e1[..., c, :, :]
        trans[..., pair], marg[..., pair] = mu[..., c, :], margin[..., c, :]
        share[..., pair], force[..., pair] = share_pairs[..., c, :], force_pairs[..., c, :]
        active[..., pair] = active_pairs[..., c, :]
        ends[..., i, 0, :], ends[..., i, 1, :] = T_h[..., c, :], F_h[..., c, :]
        trans[..., i] = lever_mu[..., c]
        marg[..., i] = np.minimum(lever_margin[..., c], foot_margin[..., c])
        share[..., i], force[..., i], active[..., i] = push_share[..., c], push_force[..., c], True
    residual = np.max(np.concatenate([length_err, parallel_err, push_err[..., None]], axis=-1), axis=(-2, -1))
    del dT, A
    return RodState(
        leg_length_angle=j3,
        ankle_roll=roll,
        ankle_pitch=pitch,
        motor_angles=raw.motor,
        lever_angles=raw.alpha,
        endpoints=ends,
        transmission_angle=trans,
        dead_centre_margin=marg,
        foot_transmission_angle=foot_mu,
        load_share=share,
        active=active,
        axial_force=force,
        ankle_torque=np.array(tau),
        motor_torque=motor_torque,
        residual=residual,
        pivots=pivots,
    )
