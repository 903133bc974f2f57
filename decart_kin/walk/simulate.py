"""One walking simulation: the ALIP planner and the whole-body QP driving a biped in MuJoCo.

The plant is the robot's own MuJoCo model (every closed chain) on the ground of
:func:`decart_kin.walk.terrain.add_ground`, stepped at the model's own timestep. The controller
runs at :data:`CONTROL_HZ` (one QP per control period, the torques held between): it reads the
plant through ``robot.state`` (Pinocchio q, v of the independent joints), plans footsteps with
:mod:`decart_kin.walk.alip`, solves :class:`decart_kin.walk.wbc.WholeBodyQP`, and writes motor
torques through ``robot.ctrl`` (the ankle motors through the rods' ``motor_map``).

Gait (:class:`WalkController`): at speed 0 the robot stands on both feet, its CoM held over the
middle of the feet. Otherwise it stands for :data:`SETTLE_S` (swinging its CoM onto the ALIP's lateral
orbit in the last :data:`SHIFT_S`), then walks: single-support steps of
the planner's step time, each ending in a short double support (:data:`DOUBLE_SUPPORT_S`) in which
the leaving foot is unloaded; the swing foot lands where the deadbeat ALIP law places it (replanned
every control step until :data:`FREEZE_PHASE` of the swing); a foot that touches the ground after
:data:`EARLY_CONTACT_PHASE` of its swing ends the step early. The commanded speed ramps up at the
gait's ``accel_mps2``; a step-to-step integrator on the mean speed of each step biases the speed the
planner is given (the ALIP's small mismatch with the plant would otherwise leave the speed ~10 % low).

Departures from the paper (the authors' controller is ALIP + TSID in PyBullet): no MPC (the
deadbeat one-step law), fixed step time per speed, a horizontal CoM task that asks for the ALIP's
own acceleration (CoP at the foot centre) plus a weak sagittal speed term (an ankle strategy), gains
and weights of :class:`~decart_kin.walk.wbc.WbcParams` and :class:`~decart_kin.walk.alip.GaitParams`.

Fall: the torso below :data:`FALL_HEIGHT_FRACTION` of its standing height, or tilted more than
:data:`FALL_TILT_RAD`. A fall ends the run; it is a result (``walked`` false), not an error.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np

from ..errors import Cancelled, InvalidInput
from .alip import AlipModel, GaitParams, Side, plan_footstep, ramp_speed, swing_reference
from .config import STEADY_FRACTION, Push, WalkConfig, WalkResult
from .live import LiveInput
from .wbc import SIDES, WbcParams, WbcReference, WholeBodyQP

#: Controller rate [Hz] (one QP per period; the plant steps at its own timestep in between). 500 Hz, not
#: 1 kHz: at 1 kHz the controller's ~0.8-1.2 ms of CPU per step would hold the real-time factor below 1 on
#: this 2-core machine (bench/walk_bench.py); the gait is the same at either rate.
CONTROL_HZ: Final = 500.0
#: Standing time before the first step [s].
SETTLE_S: Final = 0.8
#: The last part of SETTLE_S in which the CoM is swung onto the lateral ALIP orbit (``_shift_reference``) [s].
SHIFT_S: Final = 0.5
#: Double support at the end of each step [s] (the leaving foot's normal force ramps to zero).
DOUBLE_SUPPORT_S: Final = 0.01
#: Swing phase after which the foot target is no longer replanned.
FREEZE_PHASE: Final = 0.8
#: Swing phase after which a ground contact of the swing foot ends the step.
EARLY_CONTACT_PHASE: Final = 0.95
#: Swing apex height [m].
SWING_APEX_M: Final = 0.07
#: The swing foot aims this far below the ground at touch-down [m] (it lands with a small downward speed).
TOUCHDOWN_DEPTH_M: Final = 0.0
#: Fall: torso height below this fraction of its standing height, or a tilt above FALL_TILT_RAD.
FALL_HEIGHT_FRACTION: Final = 0.6
FALL_TILT_RAD: Final = 0.8
#: Sagittal speed gain of the horizontal CoM task [1/s] (ankle strategy).
SPEED_GAIN: Final = 1.0
#: Weight of the centre-of-pressure task in single support [1/(N·m)²] (0: off; see WalkController._com_task).
COP_WEIGHT: Final = 1e-1
#: Weight of the horizontal CoM task in single support while the CoP task is on (the z weight stays 1).
COM_XY_WEIGHT: Final = 0.1
#: Step-to-step speed integrator: bias += SPEED_INTEGRAL (command - the step's mean speed),
#: |bias| <= SPEED_BIAS_MAX x command.
SPEED_INTEGRAL: Final = 0.5
SPEED_BIAS_MAX: Final = 0.5
#: Frames for on_frame / record: one every this many seconds of simulated time.
FRAME_PERIOD_S: Final = 1.0 / 30.0
#: Normal force on a swing foot that counts as a touch-down [N].
CONTACT_FORCE_N: Final = 20.0


@dataclass
class GaitState:
    """The walking state machine's memory (world frame).

    Attributes:
        stance: the stance foot (``"left"`` / ``"right"``), or None while standing on both feet.
        t_step: time since the current step started [s].
        step_s: duration of the current step [s].
        lift_pos: where the swing foot started (3,) [m].
        target: where the swing foot will land (3,) [m] (sole frame origin).
        contact_xy: the stance foot's contact point (2,) [m] (the middle of its corners).
        footsteps: touch-down positions (sole origin) so far.
        ds_left: remaining double support time [s] (> 0 in the double support of a step change).
        leaving: the foot being unloaded during double support.
        alip_c, alip_l: the ALIP state (CoM relative to the contact point (2,) [m], axis momentum (2,)).
        touchdowns: per touch-down (step time [s], stance 0 left / 1 right, alip_c (2), alip_l (2), target xy (2)).
    """

    stance: Side | None = None
    t_step: float = 0.0
    step_s: float = 0.35
    lift_pos: np.ndarray = field(default_factory=lambda: np.zeros(3))
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    contact_xy: np.ndarray = field(default_factory=lambda: np.zeros(2))
    footsteps: list[np.ndarray] = field(default_factory=list)
    ds_left: float = 0.0
    leaving: Side | None = None
    alip_c: np.ndarray = field(default_factory=lambda: np.zeros(2))
    alip_l: np.ndarray = field(default_factory=lambda: np.zeros(2))
    touchdowns: list[tuple[float, ...]] = field(default_factory=list)


class WalkController:
    """The footstep planner and the whole-body QP of one robot (one per simulation; not thread-safe)."""

    def __init__(self, robot: Any, speed_mps: float, *, gait: GaitParams | None = None,
                 params: WbcParams | None = None, control_dt: float = 1.0 / CONTROL_HZ):
        """Set up for ``robot`` (a :class:`decart_kin.biped.WalkingRobot`) walking at ``speed_mps``."""
        self.robot = robot
        self.speed = float(speed_mps)
        self.gait = gait or GaitParams()
        self.dt = control_dt
        self.wbc = WholeBodyQP(robot.pin_model, foot_frames=(robot.left_foot_frame, robot.right_foot_frame),
                               foot_contacts=robot.foot_contacts, friction=robot.friction,
                               motor_effort=robot.motor_effort, params=params)
        self.corner_mid = np.asarray(robot.foot_contacts, float).reshape(4, 3).mean(axis=0)
        q0 = np.asarray(robot.q_standing, float)
        self.q_post = q0[7:].copy()
        self.wbc.update(q0, np.zeros(robot.nv))
        self.height = float(self.wbc.com[2] - 0.5 * (self.wbc.feet["left"][0][2] + self.wbc.feet["right"][0][2]))
        self.model = AlipModel(self.wbc.mass, self.height)
        self.state = GaitState(step_s=self.gait.step_time(self.speed))
        self.home: np.ndarray | None = None
        self.steps = 0
        self.qp_failures = 0
        self.last_tau = np.zeros(robot.nv - 6)
        self.motor_map = np.eye(len(robot.motor_names), robot.nv - 6)
        self.t = 0.0
        self.speed_cmd = 0.0
        self.ramp_from: tuple[float, float] | None = None  # (time [s], commanded speed [m/s]) of a live change
        self.speed_bias = 0.0  # added to the planner's speed by the step-to-step speed integrator [m/s]
        self.last_td: tuple[float, float] | None = None

    # -------------------------------------------------------------- helpers
    def _contact_point(self, side: str) -> np.ndarray:
        p, R = self.wbc.feet[side]
        return p + R @ self.corner_mid

    def _sole_origin_for(self, contact: np.ndarray, R: np.ndarray) -> np.ndarray:
        return contact - R @ self.corner_mid

    def _yaw_R(self) -> np.ndarray:
        return np.eye(3)

    def _momentum_about(self, point: np.ndarray) -> np.ndarray:
        w = self.wbc
        r, u = w.com - point, w.vcom
        return w.hg_ang + w.mass * np.array([r[1] * u[2] - r[2] * u[1], r[2] * u[0] - r[0] * u[2],
                                             r[0] * u[1] - r[1] * u[0]])

    def set_speed(self, t: float, speed_mps: float) -> None:
        """A new commanded speed from time ``t`` on, reached through the speed ramp (a live change)."""
        self.ramp_from = (t, self.speed_cmd)
        self.speed = float(speed_mps)

    # -------------------------------------------------------------- one step
    def step(self, t: float, q: np.ndarray, v: np.ndarray, feet_force: dict[str, float]) -> tuple[np.ndarray, bool]:
        """Joint torques (n,) for the plant state (q, v) at time t; and whether the QP solved.

        ``feet_force``: the plant's normal force on each sole [N] (touch-down detection).
        """
        w, st, gait = self.wbc, self.state, self.gait
        w.update(q, v)
        if self.home is None:
            self.home = w.com.copy()  # stand where the CoM starts (over the feet)
        walking = (self.speed > 0 or st.stance is not None) and t >= SETTLE_S
        if self.ramp_from is None:
            speed = ramp_speed(t, self.speed, gait.accel_mps2, start_s=SETTLE_S) if walking else 0.0
        else:  # a live speed change: from the speed commanded then, at the gait's acceleration
            t0, v0 = self.ramp_from
            dv = self.speed - v0
            speed = v0 + math.copysign(min(abs(dv), gait.accel_mps2 * max(0.0, t - max(t0, SETTLE_S))), dv)
        self.t, self.speed_cmd = t, speed
        if walking and st.stance is None:
            self._start_step("left", t)
        ref = WbcReference(stance=(True, True), com_pos=self.home.copy(), com_vel=np.zeros(3),
                           com_acc=np.zeros(3), torso_R=self._yaw_R(), q_joints=self.q_post)
        if self.speed > 0 and st.stance is None and t >= SETTLE_S - SHIFT_S:
            self._shift_reference(ref, t - (SETTLE_S - SHIFT_S))
        if st.stance is not None:
            self._walk_reference(ref, speed, feet_force)
        self.motor_map = self.robot.motor_map(q)
        pb = w.build(q, v, ref, self.motor_map, updated=True)
        sol = w.solve(pb)
        if not sol.ok:
            self.qp_failures += 1
            return self.last_tau, False
        self.last_tau = sol.tau
        return sol.tau, True

    def _shift_reference(self, ref: WbcReference, t: float) -> None:
        """The lateral start: in double support, a quintic CoM path that ends on the ALIP's periodic orbit.

        The first step (left stance) starts from the middle of the feet; the orbit wants the CoM there moving
        toward the left foot at (W/2) ω tanh(ωT/2), accelerating away from it at ω² W/2 (W the feet's
        lateral distance, T the step time). Without it the first step starts at rest and falls outward.
        """
        home = self.home
        if home is None:  # pragma: no cover - set on the first step
            return
        pl = self._contact_point("left")[:2]
        pr = self._contact_point("right")[:2]
        half = 0.5 * abs(pl[1] - pr[1])
        w = self.model.omega
        T = self.gait.step_time(0.0)
        v1 = half * w * math.tanh(0.5 * w * T)
        a1 = -w * w * half
        y, dy, ddy = _quintic(t, SHIFT_S, 0.0, v1, a1)
        ref.com_pos = np.array([home[0], home[1] + y, home[2]])
        ref.com_vel = np.array([0.0, dy, 0.0])
        ref.com_acc = np.array([0.0, ddy, 0.0])

    def _start_step(self, stance: Side, t: float) -> None:
        st = self.state
        swing: Side = "right" if stance == "left" else "left"
        st.stance = stance
        st.t_step = 0.0
        st.step_s = self.gait.step_time(self.speed)
        st.lift_pos = self.wbc.feet[swing][0].copy()
        st.target = st.lift_pos.copy()
        st.contact_xy = self._contact_point(stance)[:2].copy()

    def _walk_reference(self, ref: WbcReference, speed: float, feet_force: dict[str, float]) -> None:
        w, st, gait = self.wbc, self.state, self.gait
        stance = st.stance
        if stance is None:  # pragma: no cover - called only while walking
            return
        swing: Side = "right" if stance == "left" else "left"
        st.t_step += self.dt
        if st.ds_left > 0:  # double support after a touch-down: unload the leaving foot
            st.ds_left -= self.dt
            frac = max(st.ds_left, 0.0) / DOUBLE_SUPPORT_S
            fz = w.mass * 9.81 * frac
            ref.fz_max = (fz, math.inf) if st.leaving == "left" else (math.inf, fz)
            self._com_task(ref, stance, speed)
            if st.ds_left <= 0:
                st.ds_left = 0.0
            return
        s = st.t_step / st.step_s
        contact = np.array([*st.contact_xy, w.feet[stance][0][2]])
        L = self._momentum_about(contact)
        st.alip_c = w.com[:2] - st.contact_xy
        st.alip_l = np.array([L[1], -L[0]])
        if s < FREEZE_PHASE:
            fp = plan_footstep(self.model, gait, stance=stance, stance_xy=st.contact_xy, com_xy=w.com[:2],
                               L_contact=L, t_left_s=st.step_s - st.t_step, next_step_s=gait.step_time(speed),
                               speed_mps=max(0.0, speed + self.speed_bias))
            R = self._yaw_R()
            origin = self._sole_origin_for(np.array([*fp.foot_xy, 0.0]), R)
            st.target = np.array([origin[0], origin[1], -TOUCHDOWN_DEPTH_M])
        touched = s >= EARLY_CONTACT_PHASE and feet_force.get(swing, 0.0) > CONTACT_FORCE_N
        if s >= 1.0 or touched:
            self._touchdown(stance, swing)
            return
        pos, vel, acc = swing_reference(st.lift_pos, st.target, s, st.step_s, SWING_APEX_M)
        ref.stance = (stance == "left", stance == "right")
        ref.swing_pos[swing], ref.swing_vel[swing], ref.swing_acc[swing] = pos, vel, acc
        ref.swing_R[swing] = self._yaw_R()
        self._com_task(ref, stance, speed)

    def _touchdown(self, stance: Side, swing: Side) -> None:
        st = self.state
        self.steps += 1
        # speed integrator: the step's mean CoM speed against the command biases the planner's speed
        x, t = float(self.wbc.com[0]), self.t
        steady = self.speed_cmd >= self.speed  # not while the command ramps (no wind-up)
        if self.last_td is not None and t > self.last_td[1] and self.speed_cmd > 0 and steady:
            v_step = (x - self.last_td[0]) / (t - self.last_td[1])
            lim = SPEED_BIAS_MAX * self.speed_cmd
            self.speed_bias = float(np.clip(self.speed_bias + SPEED_INTEGRAL * (self.speed_cmd - v_step), -lim, lim))
        self.last_td = (x, t)
        st.footsteps.append(self.wbc.feet[swing][0].copy())
        st.touchdowns.append((st.t_step, 0.0 if stance == "left" else 1.0, *st.alip_c, *st.alip_l, *st.target[:2]))
        st.leaving = stance
        st.ds_left = DOUBLE_SUPPORT_S
        self._start_step(swing, 0.0)

    def _com_task(self, ref: WbcReference, stance: Side, speed: float) -> None:
        """CoM reference: constant height; horizontally the ALIP's own acceleration plus a sagittal speed term.

        In single support the centre of pressure is also asked to stay at the contact point (``COP_WEIGHT``),
        which is what the ALIP's L̇ = m g c assumes; the horizontal CoM task is then weak (``COM_XY_WEIGHT``).
        """
        w = self.wbc
        st = self.state
        c = w.com[:2] - st.contact_xy
        acc = self.model.gravity / self.height * c
        acc[0] += SPEED_GAIN * (speed - w.vcom[0])
        ref.com_pos = np.array([w.com[0], w.com[1], self.home[2] if self.home is not None else w.com[2]])
        ref.com_vel = np.array([w.vcom[0], w.vcom[1], 0.0])
        ref.com_acc = np.array([acc[0], acc[1], 0.0])
        if COP_WEIGHT > 0 and ref.stance != (True, True):
            p, R = w.feet[stance]
            ref.cop_weight = COP_WEIGHT
            ref.cop_point = {stance: p + R @ self.corner_mid}
            ref.com_weight = (COM_XY_WEIGHT, COM_XY_WEIGHT, 1.0)


def _quintic(t: float, T: float, y1: float, v1: float, a1: float) -> tuple[float, float, float]:
    """A quintic from (0, 0, 0) at 0 to (y1, v1, a1) (position, velocity, acceleration) at T; its value at t."""
    t = min(max(t, 0.0), T)
    M = np.array([[T**3, T**4, T**5], [3 * T**2, 4 * T**3, 5 * T**4], [6 * T, 12 * T**2, 20 * T**3]])
    c3, c4, c5 = np.linalg.solve(M, np.array([y1, v1, a1]))
    return (float(c3 * t**3 + c4 * t**4 + c5 * t**5), float(3 * c3 * t**2 + 4 * c4 * t**3 + 5 * c5 * t**4),
            float(6 * c3 * t + 12 * c4 * t**2 + 20 * c5 * t**3))


def _ground_lift(model: Any, data: Any, skip_geom: int) -> float:
    """How far the lowest collision geom of the robot is below z = 0 [m] (spheres and boxes; others by bound)."""
    import mujoco

    low = math.inf
    for g in range(model.ngeom):
        if g == skip_geom or not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        z = data.geom_xpos[g][2]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
            low = min(low, z - model.geom_size[g][0])
        elif model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            R = data.geom_xmat[g].reshape(3, 3)
            low = min(low, z - float(np.abs(R[2]) @ model.geom_size[g]))
        else:
            low = min(low, z - model.geom_rbound[g])
    return -low


def build_plant(robot: Any, config: WalkConfig) -> tuple[Any, Any, int]:
    """Compile the robot's plant on the run's terrain; returns (MjModel, MjData, the torso body id)."""
    import mujoco

    from .terrain import add_ground

    spec = robot.spec()
    ground = add_ground(spec, config.terrain, config.seed, friction=robot.friction)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = robot.plant_qpos(model, np.asarray(robot.q_standing, float))
    mujoco.mj_forward(model, data)
    ix = robot.index(model)
    gid = model.geom(ground.name).id if ground.name else -1
    data.qpos[ix.root_q + 2] += _ground_lift(model, data, gid)
    mujoco.mj_forward(model, data)
    torso = int(model.jnt_bodyid[model.joint("root").id])
    return model, data, torso


def _foot_bodies(robot: Any, model: Any) -> dict[str, int]:
    """The MuJoCo body of each sole: the body of the plant joint the Pinocchio sole frame hangs from (same names)."""
    pm = robot.pin_model
    out = {}
    for side, frame in zip(SIDES, (robot.left_foot_frame, robot.right_foot_frame), strict=True):
        joint = pm.names[pm.frames[pm.getFrameId(frame)].parentJoint]
        out[side] = int(model.jnt_bodyid[model.joint(joint).id])
    return out


def simulate(robot: Any, config: WalkConfig, *, progress: Callable[[float], None] | None = None,
             cancel: Callable[[], bool] | None = None, on_frame: Callable[[dict[str, Any]], None] | None = None,
             record: bool = False, gait: GaitParams | None = None, params: WbcParams | None = None,
             live: Callable[[float], LiveInput | None] | None = None,
             frame_period_s: float = FRAME_PERIOD_S) -> WalkResult:
    """Walk ``robot`` as ``config`` asks; a fall is a result (``walked`` false).

    Args:
        robot: a :class:`decart_kin.biped.WalkingRobot`.
        config: speed, duration, seed, pushes, terrain.
        progress: called with the fraction done (0..1) about every 1 % of the run.
        cancel: polled about every 50 ms of simulated time; True raises :class:`~decart_kin.errors.Cancelled`.
        on_frame: called at ~30 Hz of simulated time with the state for drawing.
        record: keep the trajectory in ``result.extra["record"]`` (numpy arrays at ~30 Hz; ``ctrl``, the
            plant's control vector, at every control step, so the run can be replayed open-loop).
        gait: planner timing and limits (default :class:`GaitParams`).
        params: whole-body QP gains and weights (default :class:`WbcParams`).
        live: polled at every control step with the simulated time; a returned
            :class:`~decart_kin.walk.live.LiveInput` applies at once (a new speed through the ramp, a push
            starting now, or a stop: the run ends as "stopped by the user", not a fall).
        frame_period_s: simulated time between two ``on_frame`` calls [s] (at least one control step).
    """
    import mujoco

    if not isinstance(config, WalkConfig):
        raise InvalidInput(f"config: {type(config).__name__}; expected a WalkConfig")
    model, data, torso = build_plant(robot, config)
    ts = float(model.opt.timestep)
    n_sub = max(1, round((1.0 / CONTROL_HZ) / ts))
    control_dt = n_sub * ts
    ctl = WalkController(robot, config.speed_mps, gait=gait, params=params, control_dt=control_dt)
    ix = robot.index(model)
    feet_body = _foot_bodies(robot, model)
    effort = np.asarray(robot.motor_effort, float)
    peak = np.zeros(len(effort))
    peak_cmd = np.zeros(len(effort))
    residuals: list[float] = []
    n_ctrl = int(round(config.duration_s / control_dt))
    z0 = float(data.qpos[ix.root_q + 2])
    x0 = float(data.qpos[ix.root_q])
    xs = np.empty(n_ctrl + 1)
    xs[0] = x0
    frame_every = max(1, int(round(float(frame_period_s) / control_dt)))
    record_every = max(1, int(round(FRAME_PERIOD_S / control_dt)))
    live_pushes: list[tuple[float, Push]] = []  # (start [s], push) of the pushes given through live
    stopped = False  # a live stop ended the run before control step k
    progress_every = max(1, n_ctrl // 100)
    cancel_every = max(1, int(round(0.05 / control_dt)))
    rec: dict[str, list[Any]] = {k: [] for k in ("t", "qpos", "torso_pos", "com", "alip", "speed_cmd", "motor_tau")}
    fell_at: float | None = None
    limited_by = "ran the whole duration"
    force6 = np.zeros(6)
    ctrl = np.zeros(model.nu)
    t = 0.0
    k = 0
    ctrl_log: list[np.ndarray] = []
    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    for k in range(n_ctrl):
        t = k * control_dt
        if cancel is not None and k % cancel_every == 0 and cancel():
            raise Cancelled(f"walk cancelled at t = {t:.3f} s")
        q, v = robot.state(model, data)
        feet_force = {}
        for side, b in feet_body.items():
            fz = 0.0
            for c in range(data.ncon):
                con = data.contact[c]
                if model.geom_bodyid[con.geom1] == b or model.geom_bodyid[con.geom2] == b:
                    mujoco.mj_contactForce(model, data, c, force6)
                    fz += abs(force6[0])
            feet_force[side] = fz
        if live is not None:
            inp = live(t)
            if inp is not None:
                if inp.stop:
                    limited_by, stopped = "stopped by the user", True
                    break
                if inp.speed_mps is not None:
                    ctl.set_speed(t, inp.speed_mps)
                if inp.push is not None:
                    live_pushes.append((t, inp.push))
        tau, _ok = ctl.step(t, q, v, feet_force)
        # robot.ctrl's mapping (motor torques = motor_map(q) @ joint torques, in actuator order) with the
        # motor map the QP was bounded with at this very state, computed once per control step
        ctrl[ix.actuators] = ctl.motor_map @ tau
        data.ctrl[:] = ctrl
        if record:
            ctrl_log.append(ctrl.copy())
        np.maximum(peak_cmd, np.abs(data.ctrl[ix.actuators]) / effort, out=peak_cmd)
        data.xfrc_applied[torso, :3] = 0.0
        push_started = None
        for p in config.pushes:
            if p.at_s <= t < p.at_s + p.duration_s:
                data.xfrc_applied[torso, :3] += p.force_world()
                push_started = p.at_s
        for t0, p in live_pushes:
            if t0 <= t < t0 + p.duration_s:
                data.xfrc_applied[torso, :3] += p.force_world()
                push_started = t0
        for _ in range(n_sub):
            mujoco.mj_step(model, data)
            np.maximum(peak, np.abs(data.actuator_force[ix.actuators]) / effort, out=peak)
        residuals.append(robot.loop_residual(model, data))
        xs[k + 1] = data.qpos[ix.root_q]
        fall = _fallen(data, ix, z0)
        want_frame = on_frame is not None and (k % frame_every == 0 or bool(fall))
        if want_frame or (record and k % record_every == 0):
            frame = _frame(t + control_dt, model, data, ix, ctl, config)
            if want_frame and on_frame is not None:
                frame.update(_frame_extras(model, data, ix, torso, effort, residuals[-1], push_started,
                                           bool(fall), ctl))
                on_frame(frame)
            if record and k % record_every == 0:
                rec["t"].append(frame["t"])
                rec["qpos"].append(np.array(data.qpos))
                rec["torso_pos"].append(np.array(frame["torso_pos"]))
                rec["com"].append(np.array(frame["com"]))
                rec["alip"].append(np.concatenate([ctl.state.alip_c, ctl.state.alip_l]))
                rec["speed_cmd"].append(frame["speed_cmd"])
                rec["motor_tau"].append(np.array(data.actuator_force[ix.actuators]))
        if progress is not None and k % progress_every == 0:
            progress(k / n_ctrl)
        if fall:
            fell_at = t + control_dt
            limited_by = "fell: " + fall
            break
    wall = time.perf_counter() - wall0
    cpu = time.process_time() - cpu0
    n_done = k if stopped else k + 1
    t_end = n_done * control_dt
    xs = xs[: n_done + 1]
    distance = float(xs[-1] - x0)
    steady = None
    if fell_at is None:
        i0 = int(round((1.0 - STEADY_FRACTION) * n_done))
        span = (n_done - i0) * control_dt
        steady = float((xs[-1] - xs[i0]) / span) if span > 0 else None
    if progress is not None:
        progress(1.0)
    res = np.asarray(residuals) if residuals else np.zeros(1)
    names = tuple(robot.motor_names)
    result = WalkResult(
        walked=fell_at is None,
        fell_at_s=fell_at,
        distance_m=distance,
        mean_speed_mps=distance / t_end if t_end > 0 else 0.0,
        steps=ctl.steps,
        peak_torque_ratio={n: float(r) for n, r in zip(names, peak, strict=True)},
        max_loop_residual_m=float(res.max()),
        real_time_factor=t_end / wall if wall > 0 else math.inf,
        p99_loop_residual_m=float(np.percentile(res, 99)),
        seed=config.seed,
        timestep_s=ts,
        control_hz=1.0 / control_dt,
        duration_s=config.duration_s,
        commanded_speed_mps=config.speed_mps,
        limited_by=limited_by,
        robot=getattr(robot, "name", ""),
        terrain=str(config.terrain),
        steady_speed_mps=steady,
    )
    result.extra["qp_failures"] = ctl.qp_failures
    result.extra["cpu_real_time_factor"] = t_end / cpu if cpu > 0 else math.inf
    result.extra["wall_s"] = wall
    result.extra["qp_unpolished"] = ctl.wbc.unpolished
    result.extra["qp_relaxed"] = ctl.wbc.relaxed_steps
    result.extra["peak_command_ratio"] = {n: float(r) for n, r in zip(names, peak_cmd, strict=True)}
    result.extra["simulated_s"] = t_end
    result.extra["footsteps"] = [list(map(float, p)) for p in ctl.state.footsteps]
    if record:
        arrays = {k: np.asarray(v, dtype=float) for k, v in rec.items()}
        arrays["footsteps"] = np.asarray(ctl.state.footsteps, dtype=float).reshape(-1, 3)
        arrays["touchdowns"] = np.asarray(ctl.state.touchdowns, dtype=float).reshape(-1, 8)
        arrays["ctrl"] = np.asarray(ctrl_log, dtype=float).reshape(-1, model.nu)  # every control step
        result.extra["record"] = arrays
    return result


def _fallen(data: Any, ix: Any, z0: float) -> str:
    """Why the robot counts as fallen, or "" (torso height and tilt)."""
    z = float(data.qpos[ix.root_q + 2])
    if z < FALL_HEIGHT_FRACTION * z0:
        return f"torso height {z:.3f} m < {FALL_HEIGHT_FRACTION * z0:.3f} m"
    w, x, y, _ = (float(c) for c in data.qpos[ix.root_q + 3: ix.root_q + 7])
    # the torso's z axis against the world's: cos(tilt) = 1 - 2 (x² + y²)
    cos_tilt = 1.0 - 2.0 * (x * x + y * y)
    tilt = math.acos(max(-1.0, min(1.0, cos_tilt)))
    if tilt > FALL_TILT_RAD:
        return f"torso tilt {tilt:.2f} rad > {FALL_TILT_RAD:.2f} rad"
    return ""


def _frame(t: float, model: Any, data: Any, ix: Any, ctl: WalkController, config: WalkConfig) -> dict[str, Any]:
    """The state for drawing at time t (plain lists)."""
    st = ctl.state
    speed = float(ctl.speed_cmd)
    return {
        "t": t,
        "torso_pos": [float(c) for c in data.qpos[ix.root_q: ix.root_q + 3]],
        "torso_quat_wxyz": [float(c) for c in data.qpos[ix.root_q + 3: ix.root_q + 7]],
        "qpos": [float(c) for c in data.qpos],
        "com": [float(c) for c in ctl.wbc.com],
        "alip": {"c": [float(c) for c in st.alip_c], "l": [float(c) for c in st.alip_l]},
        "stance": st.stance or "both",
        "footsteps": [[float(c) for c in p] for p in st.footsteps[-8:]],
        "target": [float(c) for c in st.target],
        "speed_cmd": speed,
    }


def _frame_extras(model: Any, data: Any, ix: Any, torso: int, effort: np.ndarray, residual_m: float,
                  push_started_s: float | None, fell: bool, ctl: WalkController) -> dict[str, Any]:
    """What a live view draws beside the pose: contact forces, motor torques, loop residual, the push."""
    import mujoco

    force6 = np.zeros(6)
    contacts = []
    for c in range(data.ncon):
        con = data.contact[c]
        mujoco.mj_contactForce(model, data, c, force6)
        f_world = con.frame.reshape(3, 3).T @ force6[:3]  # on geom2 from geom1 (the normal points 1 -> 2)
        if model.geom_bodyid[con.geom2] == 0:
            f_world = -f_world  # the robot is geom1: the force on it is the opposite
        elif model.geom_bodyid[con.geom1] != 0:
            continue  # robot on robot
        contacts.append(([float(x) for x in con.pos], [float(x) for x in f_world]))
    return {
        "contact_forces": contacts,
        "speed": float(ctl.wbc.vcom[0]),
        "motor_tau": [float(x) for x in data.actuator_force[ix.actuators]],
        "motor_effort": [float(x) for x in effort],
        "loop_residual_m": float(residual_m),
        "push": [float(x) for x in data.xfrc_applied[torso, :3]],
        "push_started_s": push_started_s,
        "fell": fell,
    }
