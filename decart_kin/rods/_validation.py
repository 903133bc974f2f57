"""Validation of a linkage over its working range: loops close, no dead centres (design loading calls it)."""

from __future__ import annotations

import math

import numpy as np

from ._geometry import LinkageCore, inverse_lever, margins, pair_angles, wrap_angle
from ._results import DEAD_CENTRE_LIMIT_RAD, PUSHROD_MIN_MARGIN_RAD
from ._statics import rod_state

#: Ranges [rad] the rods serve, by joint: ``leg_length``, ``ankle_roll``, ``ankle_pitch`` -> (lower, upper).
WorkingRange = dict[str, tuple[float, float]]


def check_linkage(
    core: LinkageCore, wr: WorkingRange, n_knee: int = 61, n_pitch: int = 41, n_roll: int = 13
) -> list[str]:
    """Every problem of the rod geometry over the knee range and the ankle range the rods serve.

    Checks, on a grid (knee x pitch x roll, ends included): the pushrod loops close; each
    pushrod keeps a transmission margin of at least ``PUSHROD_MIN_MARGIN_RAD`` at both ends; the
    front and rear sets are never both within ``DEAD_CENTRE_LIMIT_RAD`` of a dead centre. Each
    message names the loop and the pose (leg_length, ankle_roll, ankle_pitch).
    """
    problems: list[str] = []
    g = core.g
    if wr["ankle_roll"][0] > wr["ankle_roll"][1] or wr["ankle_pitch"][0] >= wr["ankle_pitch"][1]:
        return [
            f"rods.ankle_pitch_lower: the ranges the rods serve (pitch [{g.ankle_pitch_lower:g}, "
            f"{g.ankle_pitch_upper:g}], roll +/-{g.ankle_roll_limit:g} rad) "
            "miss the ankle joint ranges"
        ]
    # the pushrod loop lies in the shin: it does not depend on the knee
    roll, pitch = np.meshgrid(np.linspace(*wr["ankle_roll"], n_roll), np.linspace(*wr["ankle_pitch"], n_pitch))
    alpha, ratio = core.lever_angle(roll, pitch)
    for c, ch in enumerate("ab"):
        bad = ratio[..., c] > 1.0
        if bad.any():
            i = np.unravel_index(np.argmax(ratio[..., c]), bad.shape)
            problems.append(
                f"rods.pushrod_length_over_shin: pushrod loop {ch} does not close at ankle_roll = {roll[i]:.4f}, "
                f"ankle_pitch = {pitch[i]:.4f} rad (at every leg_length: the loop lies in the shin); "
                f"pushrod {core.rho:.4f} m, {int(bad.sum())} of {bad.size} grid poses open"
            )
    if problems:
        return problems
    zero = np.zeros(roll.shape)
    tau = np.broadcast_to([0.0, 1.0], roll.shape + (2,))
    st = rod_state(core, zero, roll, pitch, inverse_lever(core, zero, roll, pitch), tau)
    for c, ch in enumerate("ab"):
        m = st.dead_centre_margin[..., 5 * c + 4]
        if (m < PUSHROD_MIN_MARGIN_RAD).any():
            i = np.unravel_index(np.argmin(m), m.shape)
            problems.append(
                f"rods.lever_radius: pushrod loop {ch} comes within {math.degrees(m[i]):.2f} deg of a dead centre "
                f"at ankle_roll = {roll[i]:.4f}, ankle_pitch = {pitch[i]:.4f} rad (any leg_length); it must keep "
                f"{math.degrees(PUSHROD_MIN_MARGIN_RAD):g} deg (move rods.foot_x/foot_z, rods.lever_radius or narrow "
                "rods.ankle_pitch_lower/upper, rods.ankle_roll_limit)"
            )
    # front and rear sets never both near a dead centre, over knee x ankle
    j3 = np.linspace(*wr["leg_length"], n_knee)
    motor = wrap_angle(alpha - np.asarray(core.alpha0))  # at the stretched knee; the knee subtracts j3
    motor = motor[None] - j3[:, None, None, None]
    delta = pair_angles(core, np.broadcast_to(j3[:, None, None], motor.shape[:-1]), motor)
    _, margin = margins(delta)  # (knee, pitch, roll, channel, 4)
    push = st.dead_centre_margin[..., [4, 9]]  # (pitch, roll, channel) -- front set
    front = np.minimum(margin[..., [0, 2]].min(-1).min(-1), push.min(-1)[None])
    rear = margin[..., [1, 3]].min(-1).min(-1)
    both = (front < DEAD_CENTRE_LIMIT_RAD) & (rear < DEAD_CENTRE_LIMIT_RAD)
    if both.any():
        k, i2, j = (int(x) for x in np.unravel_index(np.argmin(np.maximum(front, rear)), both.shape))
        problems.append(
            f"rods.knee_front_phase: front and rear rods are both within "
            f"{math.degrees(DEAD_CENTRE_LIMIT_RAD):g} deg of a dead centre at leg_length = {j3[k]:.4f}, "
            f"ankle_roll = {roll[i2, j]:.4f}, ankle_pitch = {pitch[i2, j]:.4f} rad "
            f"(front {math.degrees(front[k, i2, j]):.2f}, rear {math.degrees(rear[k, i2, j]):.2f} deg; "
            f"{int(both.sum())} grid poses); change the thigh/knee phases"
        )
    return problems
