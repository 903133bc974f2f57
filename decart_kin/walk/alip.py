"""ALIP footstep planning: the angular-momentum linear inverted pendulum about the stance contact point.

The model (Gibson, Gong, Grizzle et al., 2021-2022): the centre of mass at a constant height ``H``
above the contact point, ``c`` its horizontal position relative to the contact point, ``L`` the
robot's angular momentum about the contact point (centroidal angular momentum included). Per axis,

    sagittal:  ċx = Ly / (m H),   L̇y = m g cx
    lateral:   ċy = -Lx / (m H),  L̇x = -m g cy

Here both axes are written the same way with the *axis momentum* ``l = (Ly, -Lx)`` [kg·m²/s]
(``l ≈ m H v`` for a point mass at height H moving at v): ``ċ = l / (m H)``, ``l̇ = m g c``. Its
closed form over a time t, with ``ω = sqrt(g / H)``:

    c(t) = cosh(ωt) c0 + sinh(ωt) / (m H ω) l0
    l(t) = m H ω sinh(ωt) c0 + cosh(ωt) l0

L about the contact point is continuous across an instantaneous foot change on level ground (the
impact forces pass through the new contact point), which is what makes it the state to predict.

Foot placement (one-step-ahead prediction, deadbeat): at time t of a step of length T, predict
``c(T)``, ``l(T)`` with the closed form; choose the next contact so that the *next* step, of
length T', ends with the momentum wanted for the commanded gait, ``l_des``:

    c⁺ = (l_des - cosh(ωT') l(T)) / (m H ω sinh(ωT')),   next contact = CoM(T) - c⁺

``l_des`` of a periodic gait at speed v with step length S = v T' and step width W
(:func:`periodic_end_momentum`): sagittal ``m H ω S sinh(ωT') / (2 (cosh(ωT') - 1))`` (→ m H v for
short steps), lateral ``∓ m H ω (W/2) tanh(ωT'/2)`` at the end of a left (−) / right (+) stance.

Departures from the papers (documented in docs/walk.md): the step time is fixed per speed (it
shortens when the step length would exceed ``stride_m``; no step-time adaptation), the foot target
is frozen for the last part of the swing, the placement is clipped to the leg's reach, and there is
no MPC horizon (the planner is the deadbeat one-step law).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

Side = Literal["left", "right"]
#: Standard gravity [m/s²].
GRAVITY: float = 9.81


@dataclass(frozen=True)
class AlipModel:
    """The pendulum: mass [kg], CoM height above the contact point [m], gravity [m/s²]."""

    mass_kg: float
    height_m: float
    gravity: float = GRAVITY

    @property
    def omega(self) -> float:
        """Natural frequency sqrt(g / H) [1/s]."""
        return math.sqrt(self.gravity / self.height_m)

    @property
    def mh(self) -> float:
        """The product m H [kg·m]."""
        return self.mass_kg * self.height_m

    def transition(self, t: float) -> np.ndarray:
        """The (2, 2) matrix taking (c, l) at 0 to (c, l) at t (same for both axes)."""
        w, mh = self.omega, self.mh
        ch, sh = math.cosh(w * t), math.sinh(w * t)
        return np.array([[ch, sh / (mh * w)], [mh * w * sh, ch]])

    def evolve(self, c: np.ndarray, l: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Closed-form (c, l) after time t [s]; c [m] and l [kg·m²/s] of the same shape (per axis)."""
        A = self.transition(t)
        c = np.asarray(c, dtype=float)
        l = np.asarray(l, dtype=float)
        return A[0, 0] * c + A[0, 1] * l, A[1, 0] * c + A[1, 1] * l

    def derivative(self, c: np.ndarray, l: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The ODE's right-hand side (ċ, l̇)."""
        return np.asarray(l) / self.mh, self.mass_kg * self.gravity * np.asarray(c)


def axis_momentum(L_contact: np.ndarray) -> np.ndarray:
    """World angular momentum about the contact point (3,) -> the axis momentum l = (Ly, -Lx) (2,)."""
    L = np.asarray(L_contact, dtype=float)
    return np.array([L[1], -L[0]])


def momentum_about(point: np.ndarray, com: np.ndarray, com_vel: np.ndarray, mass_kg: float,
                   L_com: np.ndarray) -> np.ndarray:
    """Angular momentum about ``point`` (3,) = centroidal momentum + (com - point) × m v_com [kg·m²/s]."""
    r = np.asarray(com, float) - np.asarray(point, float)
    return np.asarray(L_com, float) + mass_kg * np.cross(r, np.asarray(com_vel, float))


def periodic_end_momentum(model: AlipModel, speed_mps: float, width_m: float, step_s: float,
                          stance: Side) -> np.ndarray:
    """Axis momentum (2,) at the end of a ``stance`` step of a periodic gait at ``speed_mps``.

    Step length ``speed * step_s``; step width ``width_m`` (distance between the feet, lateral); the
    lateral momentum at the end of a left stance points right (the CoM is heading for the right foot).
    """
    w, mh, T = model.omega, model.mh, step_s
    S = speed_mps * T
    sagittal = mh * w * S * math.sinh(w * T) / (2.0 * (math.cosh(w * T) - 1.0))
    lateral = mh * w * 0.5 * width_m * math.tanh(0.5 * w * T)
    return np.array([sagittal, -lateral if stance == "left" else lateral])


def next_contact_offset(model: AlipModel, l_end: np.ndarray, next_step_s: float,
                        l_des: np.ndarray) -> np.ndarray:
    """CoM relative to the next contact at its start, c⁺ (2,) [m], for the next step to end at ``l_des``."""
    w, mh, T = model.omega, model.mh, next_step_s
    return (np.asarray(l_des, float) - math.cosh(w * T) * np.asarray(l_end, float)) / (mh * w * math.sinh(w * T))


@dataclass(frozen=True)
class FootPlacement:
    """One planning result (world horizontal coordinates [m], axis momenta [kg·m²/s]).

    Attributes:
        foot_xy: where the swing foot should land (2,), clipped to the reach limits.
        foot_xy_unclipped: the deadbeat law's placement before clipping (2,).
        com_end_xy: predicted CoM at the end of the current step (2,).
        l_end: predicted axis momentum at the end of the current step (2,).
        l_des: momentum wanted at the end of the next step (2,).
    """

    foot_xy: np.ndarray
    foot_xy_unclipped: np.ndarray
    com_end_xy: np.ndarray
    l_end: np.ndarray
    l_des: np.ndarray


@dataclass(frozen=True)
class GaitParams:
    """Step timing and placement limits of the planner.

    Attributes:
        step_s: nominal step time [s] (single support; switching is instantaneous).
        min_step_s: shortest step time [s] at high speed.
        max_step_m: longest step (next contact ahead of / behind the stance contact) [m] (push recovery).
        stride_m: the step length the timing aims for at speed (below ``max_step_m``, leaving room to recover) [m].
        width_m: nominal step width (distance between the feet) [m].
        min_width_m, max_width_m: lateral distance range between the feet [m] (no leg crossing).
        accel_mps2: commanded-speed ramp [m/s²].
    """

    step_s: float = 0.35
    min_step_s: float = 0.25
    max_step_m: float = 0.6
    stride_m: float = 0.36
    width_m: float = 0.2
    min_width_m: float = 0.12
    max_width_m: float = 0.6
    accel_mps2: float = 0.5

    def step_time(self, speed_mps: float) -> float:
        """Step time at a commanded speed: nominal, shortened (down to ``min_step_s``) so that S <= ``stride_m``."""
        if speed_mps <= 0:
            return self.step_s
        return float(np.clip(self.stride_m / speed_mps, self.min_step_s, self.step_s))


def ramp_speed(t_s: float, target_mps: float, accel_mps2: float, start_s: float = 0.0) -> float:
    """Commanded speed at time t: 0 until ``start_s``, then rising at ``accel_mps2`` to ``target_mps``."""
    return float(min(target_mps, max(0.0, (t_s - start_s) * accel_mps2)))


def plan_footstep(model: AlipModel, gait: GaitParams, *, stance: Side, stance_xy: np.ndarray,
                  com_xy: np.ndarray, L_contact: np.ndarray, t_left_s: float, next_step_s: float,
                  speed_mps: float) -> FootPlacement:
    """Deadbeat one-step-ahead ALIP foot placement for the swing foot of the current step.

    Args:
        model: the pendulum.
        gait: timing and limits.
        stance: the current stance foot.
        stance_xy: its contact point (2,) [m].
        com_xy: CoM now (2,) [m].
        L_contact: angular momentum about the stance contact point now (3,) [kg·m²/s].
        t_left_s: time until the end of the current step [s].
        next_step_s: duration of the next step [s].
        speed_mps: commanded forward speed for the next step [m/s].
    """
    stance_xy = np.asarray(stance_xy, float)
    c0 = np.asarray(com_xy, float) - stance_xy
    c_end, l_end = model.evolve(c0, axis_momentum(L_contact), max(t_left_s, 0.0))
    next_stance: Side = "right" if stance == "left" else "left"
    l_des = periodic_end_momentum(model, speed_mps, gait.width_m, next_step_s, next_stance)
    c_plus = next_contact_offset(model, l_end, next_step_s, l_des)
    com_end = stance_xy + c_end
    raw = com_end - c_plus
    d = raw - stance_xy
    dx = float(np.clip(d[0], -gait.max_step_m, gait.max_step_m))
    sign = -1.0 if stance == "left" else 1.0  # the swing (right) foot lands to the right of a left stance
    dy = sign * float(np.clip(sign * d[1], gait.min_width_m, gait.max_width_m))
    return FootPlacement(stance_xy + np.array([dx, dy]), raw, com_end, l_end, l_des)


def swing_profile(s: float, duration_s: float) -> tuple[float, float, float]:
    """Minimum-jerk blend b(s) from 0 to 1 over phase s in [0, 1]: (b, db/dt [1/s], d²b/dt² [1/s²])."""
    s = min(max(s, 0.0), 1.0)
    b = s**3 * (10 - 15 * s + 6 * s * s)
    db = 30 * s * s * (1 - s) ** 2 / duration_s
    ddb = 60 * s * (1 - s) * (1 - 2 * s) / duration_s**2
    return b, db, ddb


def swing_height(s: float, duration_s: float, apex_m: float) -> tuple[float, float, float]:
    """Swing foot rise over phase s: apex_m 64 s³ (1-s)³ (apex mid-swing; zero velocity, acceleration at the ends)."""
    s = min(max(s, 0.0), 1.0)
    z = 64 * apex_m * s**3 * (1 - s) ** 3
    dz = 64 * apex_m * (3 * s * s * (1 - s) ** 3 - 3 * s**3 * (1 - s) ** 2) / duration_s
    ddz = 64 * apex_m * (6 * s * (1 - s) ** 3 - 18 * s * s * (1 - s) ** 2 + 6 * s**3 * (1 - s)) / duration_s**2
    return z, dz, ddz


def swing_reference(p0: np.ndarray, p1: np.ndarray, s: float, duration_s: float,
                    apex_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Swing foot position, velocity, acceleration (3,) each from ``p0`` to ``p1`` at phase s."""
    p0 = np.asarray(p0, float)
    p1 = np.asarray(p1, float)
    b, db, ddb = swing_profile(s, duration_s)
    z, dz, ddz = swing_height(s, duration_s, apex_m)
    d = p1 - p0
    pos = p0 + b * d
    vel = db * d
    acc = ddb * d
    pos[2] += z
    vel[2] += dz
    acc[2] += ddz
    return pos, vel, acc
