"""The exported MJCF against the closed forms, in MuJoCo (figures of ``docs/mjcf.md``).

Each check simulates the model read back from its XML (as a user loads it) with
MuJoCo's own stepping and the model's ``<motor>`` actuators, the joints driven by a PD
law on the motor torques (clipped to the force ranges):

* :func:`leg_length_sweep`: the leg-length motor goes through its range, the other
  motors hold; the ankle stays on the leg axis, the knee joints follow the 4-bar and
  the gear pair.
* :func:`ankle_drive`: the two ankle motors move the ankle through the rods; the ankle
  joints equal the rod solver's forward solution at the simulated motor angles.
* :func:`free_swing`: no actuation, gravity only, 1 s; loop residuals and energy.
* :func:`mimic_urdf_swing`: the same free swing of the mimic-only URDF loaded in
  MuJoCo (its ``<mimic>`` becomes a soft joint equality), for comparison.

``python -m decart_kin.mjcf.validate`` prints every figure as one JSON object.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from ..conventions import ACTUATED_JOINTS
from ..design import Design, default_design
from ..rods import forward_rods, inverse_motor_angles
from ._build import compile_model
from .sim import LoopProbe, assembled_qpos, qpos_index

#: PD gains on the six motors (hip yaw, hip roll, leg pitch, leg length, ankle a, ankle b) [N·m/rad], [N·m·s/rad].
KP = np.array([400.0, 400.0, 400.0, 2000.0, 60.0, 60.0])
KD = np.array([10.0, 10.0, 10.0, 40.0, 1.0, 1.0])
#: A start pose [rad] (ACTUATED_JOINTS order) of the free swing: pitched, half-bent, ankle rolled and pitched.
SWING_START = (0.0, 0.0, 0.5, -0.7, 0.2, -0.3)


@dataclass(frozen=True)
class SweepResult:
    """Leg-length sweep: worst figures over the run.

    Attributes:
        leg_length_range: (start, end) leg-length angles reached [rad].
        axis_distance_m: largest distance of the ankle from the leg axis (the line through the
            hip-pitch axis along the hip link's -z) [m].
        gear_error_rad: largest |knee_lower - ratio * knee_upper| [rad].
        four_bar_error_rad: largest |knee_upper + leg_length| (the knee link turning against the hip link) [rad].
        loop_residual_m: largest connect residual [m].
    """

    leg_length_range: tuple[float, float]
    axis_distance_m: float
    gear_error_rad: float
    four_bar_error_rad: float
    loop_residual_m: float


@dataclass(frozen=True)
class AnkleResult:
    """Ankle-motor drive: the simulated ankle against the rod solver's forward solution.

    Attributes:
        roll_error_rad: largest |ankle_roll - forward_rods(...).ankle_roll| [rad].
        pitch_error_rad: the same for the pitch [rad].
        samples: poses compared.
        loop_residual_m: largest connect residual [m].
    """

    roll_error_rad: float
    pitch_error_rad: float
    samples: int
    loop_residual_m: float


@dataclass(frozen=True)
class SwingResult:
    """Free swing under gravity.

    Attributes:
        duration_s: simulated time [s].
        loop_residual_m: largest connect residual [m] (None for a model without connects).
        gear_error_rad: largest gear / mimic equality error [rad].
        energy_drift_j: total energy at the end minus at the start [J].
        max_energy_error_j: largest |E(t) - E(0)| [J].
        max_kinetic_j: largest kinetic energy [J] (the scale of the drift).
        limit_steps: steps with an active joint-limit constraint (which absorbs energy).
    """

    duration_s: float
    loop_residual_m: float | None
    gear_error_rad: float
    energy_drift_j: float
    max_energy_error_j: float
    max_kinetic_j: float
    limit_steps: int


class _Driver:
    """PD on the model's motors toward joint targets, with MuJoCo stepping."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.m, self.d = model, data
        jid = model.actuator_trnid[:, 0]
        self.qadr = model.jnt_qposadr[jid]
        self.vadr = model.jnt_dofadr[jid]

    def step(self, target: np.ndarray) -> None:
        d = self.d
        d.ctrl[:] = KP * (target - d.qpos[self.qadr]) - KD * d.qvel[self.vadr]
        mujoco.mj_step(self.m, d)


def _motor_targets(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    jid = model.actuator_trnid[:, 0]
    return np.array(qpos[model.jnt_qposadr[jid]], dtype=float)


def leg_length_sweep(design: Design, duration_s: float = 2.0, leg_pitch: float = 0.3) -> SweepResult:
    """Drive the leg-length motor from near-stretched to near-compacted (cosine ramp), the others held."""
    m = compile_model(design)
    d = mujoco.MjData(m)
    lo, hi = design.joints["leg_length"].lower, design.joints["leg_length"].upper
    start, end = hi - 0.05, lo + 0.05
    q = dict.fromkeys(ACTUATED_JOINTS, 0.0) | {"leg_pitch": leg_pitch, "leg_length": start}
    d.qpos[:] = assembled_qpos(m, design, q)
    mujoco.mj_forward(m, d)
    drv, target = _Driver(m, d), _motor_targets(m, d.qpos)
    i3, iu = qpos_index(m, "leg_length"), qpos_index(m, "knee_upper")
    probe = LoopProbe(m)
    n = round(duration_s / m.opt.timestep)
    axis = gear = bar = res = 0.0
    reached = [math.inf, -math.inf]
    for k in range(n + round(0.2 / m.opt.timestep)):
        s = min(k / n, 1.0)
        target[3] = start + (end - start) * 0.5 * (1.0 - math.cos(math.pi * s))
        drv.step(target)
        R = d.body("hip_link").xmat.reshape(3, 3)
        p = d.site("ankle").xpos - d.site("hip_pitch_axis").xpos
        a = -R[:, 2]
        axis = max(axis, float(np.linalg.norm(p - (p @ a) * a)))
        gear, res = max(gear, probe.gear(d)), max(res, float(probe.distances(d).max()))
        bar = max(bar, abs(d.qpos[iu] + d.qpos[i3]))
        reached = [min(reached[0], d.qpos[i3]), max(reached[1], d.qpos[i3])]
    return SweepResult((reached[1], reached[0]), axis, gear, bar, res)


def ankle_drive(design: Design, leg_length: float = -0.7, duration_s: float = 2.0) -> AnkleResult:
    """Drive both ankle motors along a roll-and-pitch figure (targets from the rod inverse), knee held."""
    m = compile_model(design)
    d = mujoco.MjData(m)
    d.qpos[:] = assembled_qpos(m, design, {"leg_length": leg_length})
    mujoco.mj_forward(m, d)
    drv, target = _Driver(m, d), _motor_targets(m, d.qpos)
    ir, ip, i3 = (qpos_index(m, j) for j in ("ankle_roll", "ankle_pitch", "leg_length"))
    ia, ib = (qpos_index(m, j) for j in ("ankle_motor_a", "ankle_motor_b"))
    probe = LoopProbe(m)
    n = round(duration_s / m.opt.timestep)
    t = np.arange(n) / n
    roll, pitch = 0.4 * np.sin(2 * np.pi * t), -0.5 + 0.8 * np.sin(np.pi * t) - 0.4 * t
    motors = inverse_motor_angles(design, np.full(n, leg_length), roll, pitch)
    samples = []
    res = 0.0
    for k in range(n):
        target[4:6] = motors[k]
        drv.step(target)
        if k % 20 == 0:
            samples.append((d.qpos[i3], d.qpos[ia], d.qpos[ib], d.qpos[ir], d.qpos[ip]))
            res = max(res, float(probe.distances(d).max()))
    s = np.array(samples)
    fw = forward_rods(design, s[:, 0], s[:, 1], s[:, 2])
    return AnkleResult(
        roll_error_rad=float(np.abs(fw.ankle_roll - s[:, 3]).max()),
        pitch_error_rad=float(np.abs(fw.ankle_pitch - s[:, 4]).max()),
        samples=len(s),
        loop_residual_m=res,
    )


def _swing(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    duration_s: float,
    residual: Callable[[], float] | None,
    gear: Callable[[], float],
) -> SwingResult:
    """Step ``m`` unactuated for ``duration_s``; ``residual``/``gear`` () -> float are read after every step."""
    m.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    mujoco.mj_forward(m, d)
    e0 = float(d.energy.sum())
    res = g = e_err = ke = 0.0
    limits = 0
    for _ in range(round(duration_s / m.opt.timestep)):
        mujoco.mj_step(m, d)
        res, g = (res if residual is None else max(res, residual())), max(g, gear())
        e_err = max(e_err, abs(float(d.energy.sum()) - e0))
        ke = max(ke, float(d.energy[1]))
        limits += int(np.any(d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT))
    return SwingResult(duration_s, None if residual is None else res, g, float(d.energy.sum()) - e0, e_err, ke, limits)


def free_swing(
    design: Design, duration_s: float = 1.0, start: tuple[float, ...] = SWING_START, joint_limits: bool = True
) -> SwingResult:
    """No actuation, gravity only, from ``start`` (assembled); ``joint_limits=False`` turns MuJoCo's limits off."""
    m = compile_model(design)
    if not joint_limits:
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_LIMIT)
    d = mujoco.MjData(m)
    d.qpos[:] = assembled_qpos(m, design, start)
    probe = LoopProbe(m)
    return _swing(m, d, duration_s, lambda: float(probe.distances(d).max()), lambda: probe.gear(d))


def mimic_urdf_swing(
    urdf: bytes,
    duration_s: float = 1.0,
    start: tuple[float, ...] = SWING_START,
    joint_limits: bool = True,
    mjcf_options: bool = False,
    contacts: bool = False,
) -> SwingResult:
    """The mimic-only URDF in MuJoCo (its mimics become soft joint equalities), same free swing.

    ``gear_error_rad`` is the largest error of any mimic joint against its leader.
    ``mjcf_options``: step it with the exported MJCF's timestep, integrator, solver and
    equality solref/solimp instead of MuJoCo's defaults for a URDF. Contacts are off: the
    URDF's collision shapes of non-adjacent links overlap (the knee plate, the parallel bar,
    the thigh and the shin), which MuJoCo resolves as self-collisions (``contacts=True``:
    as loaded); the MJCF export makes only the foot collidable.
    """
    from ..conventions import MIMIC_JOINTS
    from ._build import LOOP_SOLIMP, LOOP_SOLREF, TIMESTEP_S

    m = mujoco.MjModel.from_xml_string(urdf.decode("utf-8"))
    if not contacts:
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    if mjcf_options:
        m.opt.timestep, m.opt.integrator = TIMESTEP_S, mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        m.opt.solver, m.opt.iterations, m.opt.tolerance = mujoco.mjtSolver.mjSOL_NEWTON, 100, 1e-12
        m.eq_solref[:], m.eq_solimp[:] = LOOP_SOLREF, LOOP_SOLIMP
    if not joint_limits:
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_LIMIT)
    d = mujoco.MjData(m)
    q = dict(zip(ACTUATED_JOINTS, start, strict=True))
    for j, v in q.items():
        d.qpos[qpos_index(m, j)] = v
    pairs = [(qpos_index(m, f), qpos_index(m, lead), k) for f, (lead, k) in MIMIC_JOINTS.items()]
    for f, lead, k in pairs:
        d.qpos[f] = k * d.qpos[lead]

    def err() -> float:
        return max(abs(d.qpos[f] - k * d.qpos[lead]) for f, lead, k in pairs)

    return _swing(m, d, duration_s, None, err)


def main() -> None:  # pragma: no cover - prints the figures of docs/mjcf.md
    """Print every validation figure of the default design as one JSON object."""
    from ..models import design_urdf_bytes

    design = default_design()
    out = {
        "leg_length_sweep": asdict(leg_length_sweep(design)),
        "ankle_drive": asdict(ankle_drive(design)),
        "free_swing": asdict(free_swing(design)),
        "free_swing_no_limits": asdict(free_swing(design, joint_limits=False)),
        "mimic_urdf_swing": asdict(mimic_urdf_swing(design_urdf_bytes(design))),
        "mimic_urdf_swing_no_limits": asdict(mimic_urdf_swing(design_urdf_bytes(design), joint_limits=False)),
        "mimic_urdf_swing_as_loaded": asdict(mimic_urdf_swing(design_urdf_bytes(design), contacts=True)),
        "mimic_urdf_swing_mjcf_options": asdict(mimic_urdf_swing(design_urdf_bytes(design), mjcf_options=True)),
    }
    print(json.dumps(out))


if __name__ == "__main__":  # pragma: no cover
    main()
