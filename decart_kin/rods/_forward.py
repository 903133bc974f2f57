"""Forward solve of the linkage: (leg-length joint, motor angles) -> ankle roll and pitch (batch Newton)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import UnreachableTarget
from ._geometry import det_inv, wrap_angle
from ._inputs import angle_arrays, check_range
from ._linkage import HasLinkage, linkage_of
from ._results import RESIDUAL_TOL_M, RodForward


def forward_rods(
    design: HasLinkage,
    leg_length_angle: ArrayLike,
    motor_a: ArrayLike,
    motor_b: ArrayLike,
    *,
    tol: float = 1e-14,
    max_iter: int = 30,
) -> RodForward:
    """Forward: (leg-length joint, motor a, motor b) [rad] -> ankle roll and pitch [rad] (batch Newton).

    The thigh and knee pairs turn 1:1, so the lever angles follow in closed form; the two
    pushrod loops are coupled and are solved together by Newton from the planar (zero-roll)
    solution.

    Raises:
        UnreachableTarget: motor angles with no ankle pose in the rods' working range (naming the first).
        InvalidInput: a leg length out of range, or non-finite values.
    """
    linkage = linkage_of(design)
    core = linkage.core
    wr = linkage.working_range()
    j3, ma, mb = angle_arrays(leg_length_angle=leg_length_angle, motor_a=motor_a, motor_b=motor_b)
    check_range("leg_length_angle", j3, *wr["leg_length"])
    alpha = np.stack([ma, mb], -1) + np.asarray(core.alpha0) + j3[..., None]
    alpha = wrap_angle(alpha)
    # start: zero roll, the pitch whose lever angles match best (one Newton step on the mean)
    roll = np.zeros(j3.shape)
    pitch = np.full(j3.shape, 0.5 * sum(wr["ankle_pitch"]))
    T = core.lever_tip(alpha)
    it = 0
    for _ in range(max_iter):
        it += 1
        F, dFr, dFp = core.foot_points(roll, pitch)
        d = F - T
        dist = np.linalg.norm(d, axis=-1)
        e = dist - core.rho  # (..., 2)
        n = d / dist[..., None]
        G = np.stack([(n * dFr).sum(-1), (n * dFp).sum(-1)], axis=-1)
        Ginv, det = det_inv(G)
        step = -np.einsum("...ij,...j->...i", Ginv, e)
        size = np.abs(step).max(-1, keepdims=True)
        step = step * np.minimum(1.0, 0.3 / np.maximum(size, 1e-300))  # damped far from the solution
        roll, pitch = roll + step[..., 0], pitch + step[..., 1]
        if np.all(np.abs(e) <= tol) and np.all(size <= 1e-12):
            break
    F, _, _ = core.foot_points(roll, pitch)
    res = np.abs(np.linalg.norm(F - T, axis=-1) - core.rho).max(-1)
    # the solution must be the inverse's assembly mode and lie in the working range
    alpha_back, _ = core.lever_angle(roll, pitch)
    bad = (
        ~np.isfinite(res)
        | (res > RESIDUAL_TOL_M)
        | (np.abs(wrap_angle(alpha_back - alpha)).max(-1) > 1e-7)
        | (roll < wr["ankle_roll"][0] - 1e-9)
        | (roll > wr["ankle_roll"][1] + 1e-9)
        | (pitch < wr["ankle_pitch"][0] - 1e-9)
        | (pitch > wr["ankle_pitch"][1] + 1e-9)
    )
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        a_, b_ = float(np.asarray(ma)[idx]), float(np.asarray(mb)[idx])
        where = f" (batch index {idx}, {int(bad.sum())} in all)" if idx else ""
        raise UnreachableTarget(
            f"motor angles ankle_motor_a = {a_:.6g}, ankle_motor_b = {b_:.6g} rad at leg_length = "
            f"{float(j3[idx]):.6g} rad give no ankle pose within the range the rods serve: ankle_roll "
            f"[{wr['ankle_roll'][0]:.4g}, {wr['ankle_roll'][1]:.4g}], ankle_pitch "
            f"[{wr['ankle_pitch'][0]:.4g}, {wr['ankle_pitch'][1]:.4g}] rad{where}",
            index=idx,
            count=int(bad.sum()),
        )
    return RodForward(ankle_roll=roll, ankle_pitch=pitch, residual=res, iterations=it)
