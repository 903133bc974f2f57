"""The DecARt / DecARt-S biped (decart_kin.biped): plant, Pinocchio model and the maps between them.

Every figure is checked against an independent computation: Pinocchio FK of the soles against
MuJoCo's site positions, Pinocchio frame velocities against MuJoCo's, the motor map against the
plant's own loop-constraint Jacobian and against finite differences of assembled plant poses, the
loop residuals of the assembled chains, and a standing test closing the loop through the plant.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from decart_kin.biped import (
    ROD_LINKAGE_MASS_KG,
    BipedOptions,
    biped_mjcf_bytes,
    biped_spec,
    biped_urdf_bytes,
    decart_robot,
    mj_free_to_pin,
    pin_free_to_mj,
)
from decart_kin.biped._g1 import g1_robot
from decart_kin.biped._robot import ankle_jacobian
from decart_kin.errors import InvalidInput
from decart_kin.fast.peers import peer_path
from decart_kin.rods import linkage_core, rod_jacobian, working_range

VARIANTS = ("decart", "serial")


def _g1_path():
    path = peer_path("G1")
    if path is None:
        pytest.skip("the G1 URDF (../shared/peers/g1) is not here")
    return path


@pytest.fixture(scope="module")
def g1():
    return g1_robot(_g1_path())


@pytest.fixture(scope="module", params=VARIANTS)
def leg_robot(request, design):
    """The DecARt and DecARt-S bipeds."""
    return decart_robot(design, request.param)


@pytest.fixture(scope="module", params=(*VARIANTS, "g1"))
def robot(request, design):
    """Every walking robot: DecARt, DecARt-S and (when its URDF is here) the G1."""
    if request.param == "g1":
        return g1_robot(_g1_path())
    return decart_robot(design, request.param)


@pytest.fixture(scope="module")
def decart(design):
    return decart_robot(design, "decart")


def _plant(robot, floor: bool = False):
    spec = robot.spec()
    if floor:
        g = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
        g.contype = g.conaffinity = 1
    m = spec.compile()
    return m, mujoco.MjData(m)


def _random_q(robot, design, rng, base: bool = True) -> np.ndarray:
    """A random controller q: joints inside their ranges (the ankles inside the rods' range), random base."""
    model = robot.pin_model
    q = robot.q_standing.copy()
    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    q[7:] = rng.uniform(lo, hi)
    if getattr(robot, "variant", None) == "decart":
        wr = working_range(design)
        for s in range(2):
            o = 7 + 6 * s
            q[o + 4] = rng.uniform(*wr["ankle_roll"]) * 0.9
            q[o + 5] = rng.uniform(*wr["ankle_pitch"]) * 0.9
    if base:
        q[:3] = rng.uniform(-1, 1, 3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
    return q


def test_masses_add_up_to_about_35_kg(leg_robot, design):
    robot = leg_robot
    m, _ = _plant(robot)
    opts = BipedOptions()
    pin_mass = sum(i.mass for i in robot.pin_model.inertias)
    parts = 2 * design.leg_mass_kg + opts.torso_mass_kg + 2 * opts.arm_mass_kg
    assert pin_mass == pytest.approx(parts, abs=1e-9)
    rods = 2 * ROD_LINKAGE_MASS_KG if robot.variant == "decart" else 0.0
    assert float(m.body_mass.sum()) == pytest.approx(pin_mass + rods, abs=1e-9)
    # DecARt: 34.96 kg in the plant; DecARt-S has no rods: 34.80 kg (0.16 kg lighter, 0.5 %)
    assert float(m.body_mass.sum()) == pytest.approx(35.0 - 0.16 + rods, abs=0.05)


def test_plant_structure(leg_robot):
    robot = leg_robot
    m, _ = _plant(robot)
    assert m.joint(0).name == "root" and m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    names = [m.actuator(i).name for i in range(m.nu)]
    assert names == list(robot.motor_names)
    assert np.allclose(m.actuator_forcerange[:, 1], robot.motor_effort)
    assert np.allclose(m.actuator_ctrlrange[:, 1], robot.motor_effort)
    eqs = [m.equality(i).name for i in range(m.neq)]
    if robot.variant == "decart":
        # each leg: the gear equality, the 4-bar connect and ten rod loops
        for side in ("left_", "right_"):
            assert f"{side}knee_gear" in eqs and f"{side}four_bar_loop" in eqs
            assert sum(e.startswith(side) and e.endswith("_loop") for e in eqs) == 11
        assert len(eqs) == 24
    else:
        assert eqs == []
    contacts = [m.geom(i).name for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]]
    assert sorted(contacts) == sorted(f"{s}foot_contact_{k}" for s in ("left_", "right_") for k in range(4))


def test_pinocchio_fk_of_the_soles_matches_mujoco_sites(robot, design):
    m, d = _plant(robot)
    pdata = robot.pin_model.createData()
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(20):
        q = _random_q(robot, design, rng)
        d.qpos[:] = robot.plant_qpos(m, q)
        mujoco.mj_forward(m, d)
        pin.framesForwardKinematics(robot.pin_model, pdata, q)
        frames = [robot.left_foot_frame, robot.right_foot_frame]
        frames += ["left_ankle", "right_hip_pitch_axis"] if robot.name != "g1" else []
        for frame in frames:
            M = pdata.oMf[robot.pin_model.getFrameId(frame)]
            worst = max(worst, float(np.abs(M.translation - d.site(frame).xpos).max()))
            worst = max(worst, float(np.abs(M.rotation - d.site(frame).xmat.reshape(3, 3)).max()))
        assert robot.loop_residual(m, d) < 1e-9
    assert worst < 1e-9


def test_state_round_trip_and_velocity_convention(robot, design):
    """plant_qpos/state invert each other; v agrees with MuJoCo's body and site velocities."""
    m, d = _plant(robot)
    model = robot.pin_model
    pdata = model.createData()
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = _random_q(robot, design, rng)
        v = np.zeros(robot.nv)
        v[:6] = rng.normal(size=6)
        # hip joints only: they are in no loop, so the passive joints stay at rest consistently
        for o in (6, 12):
            v[o : o + 3] = rng.normal(size=3)
        d.qpos[:] = robot.plant_qpos(m, q)
        _, qvel_base = pin_free_to_mj(q[:7], v[:6])
        d.qvel[:] = 0.0
        d.qvel[:6] = qvel_base
        ix = robot.index(m)
        d.qvel[ix.vadr] = v[6:]
        mujoco.mj_forward(m, d)
        q2, v2 = robot.state(m, d)
        assert np.allclose(q2, q, atol=1e-12) and np.allclose(v2, v, atol=1e-12)
        pin.forwardKinematics(model, pdata, q, v)
        pin.updateFramePlacements(model, pdata)
        vel = np.zeros(6)
        for name in (robot.left_foot_frame, robot.right_foot_frame):
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, m.site(name).id, vel, 0)  # world frame
            tw = pin.getFrameVelocity(model, pdata, model.getFrameId(name), pin.LOCAL_WORLD_ALIGNED)
            assert np.allclose(vel[3:], tw.linear, atol=1e-10) and np.allclose(vel[:3], tw.angular, atol=1e-10)
        root_body = int(m.jnt_bodyid[m.joint("root").id])
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, root_body, vel, 1)  # body frame
        assert np.allclose(vel[3:], v[:3], atol=1e-10) and np.allclose(vel[:3], v[3:6], atol=1e-10)


def test_free_joint_conversion_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(20):
        quat = rng.normal(size=4)
        qpos = np.concatenate([rng.normal(size=3), quat / np.linalg.norm(quat)])
        qvel = rng.normal(size=6)
        q, v = mj_free_to_pin(qpos, qvel)
        R = pin.Quaternion(q[3:7]).toRotationMatrix()  # Pinocchio reads (x, y, z, w) itself
        Rm = np.empty(9)
        mujoco.mju_quat2Mat(Rm, qpos[3:7])
        assert np.allclose(R, Rm.reshape(3, 3), atol=1e-12)
        assert np.allclose(R @ v[:3], qvel[:3], atol=1e-12)
        back = pin_free_to_mj(q, v)
        assert np.allclose(back[0], qpos, atol=1e-12) and np.allclose(back[1], qvel, atol=1e-12)


def test_fast_ankle_jacobian_equals_the_rod_solvers(design):
    core = linkage_core(design)
    wr = working_range(design)
    rng = np.random.default_rng(4)
    for _ in range(50):
        r, p = rng.uniform(*wr["ankle_roll"]), rng.uniform(*wr["ankle_pitch"])
        ref = rod_jacobian(design, -0.5, r, p)
        assert np.allclose(ankle_jacobian(core, r, p), ref.motor_per_ankle, atol=1e-12)
        assert np.allclose(ref.motor_per_knee, -1.0)


def _independent_velocity_map(m, d, robot) -> np.ndarray:
    """P (plant nv, controller nv): plant qvel = P v for velocities that keep every loop closed.

    From the plant's own equality-constraint Jacobian (MuJoCo, dense): P = N (S N)^-1, N its null
    space, S the selection of the controller's coordinates (base and leg joints) in the plant's qvel.
    """
    m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    mujoco.mj_forward(m, d)
    eq = d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    J = d.efc_J[: d.nefc * m.nv].reshape(d.nefc, m.nv)[eq]
    _, sv, Vt = np.linalg.svd(J)
    rank = int((sv > 1e-9 * sv[0]).sum())
    N = Vt[rank:].T
    ix = robot.index(m)
    cols = np.concatenate([np.arange(6), ix.vadr])
    assert N.shape[1] == robot.nv  # the loops leave exactly the controller's coordinates free
    return N @ np.linalg.inv(N[cols])


def test_motor_map_against_the_plants_loop_jacobian(decart, design):
    """ctrl(τ) applied to the plant produces exactly the joint torques τ on the independent coordinates.

    The generalised force of the actuators on the closed chains, projected onto the loop-consistent
    velocities (virtual power: τ_ind = Pᵀ qfrc_actuator), must be τ, with nothing on the base.
    """
    m, d = _plant(decart)
    rng = np.random.default_rng(5)
    for _ in range(8):
        q = _random_q(decart, design, rng)
        d.qpos[:] = decart.plant_qpos(m, q)
        P = _independent_velocity_map(m, d, decart)
        tau = rng.normal(scale=20.0, size=12)
        A = decart.motor_map(q)
        u = decart.ctrl(m, d, tau)
        assert np.allclose(u, A @ tau)  # actuator order = motor_names
        d.ctrl[:] = u
        m.actuator_ctrllimited[:] = 0  # no clamping in this check
        m.actuator_forcelimited[:] = 0
        mujoco.mj_forward(m, d)
        tau_ind = P.T @ d.qfrc_actuator
        assert np.allclose(tau_ind[:6], 0.0, atol=1e-7)
        assert np.allclose(tau_ind[6:], tau, rtol=1e-6, atol=1e-6)
        # the motor map is not the identity here: the ankle motors differ from the ankle torques
        assert np.abs(A[4:6, 4:6] - np.eye(2)).max() > 0.05


def test_motor_map_against_finite_differences_of_assembled_plant_poses(decart, design):
    """d(crank angles)/d(ankle, leg length) from assembled plant poses (loops closed) vs the map's Jacobian."""
    m, d = _plant(decart)
    rng = np.random.default_rng(6)
    eps = 1e-6
    ix = {n: m.jnt_qposadr[m.joint(n).id] for n in ("left_ankle_motor_a", "left_ankle_motor_b")}
    for _ in range(6):
        q = _random_q(decart, design, rng)
        q[7 + 3] = min(q[7 + 3], -0.05)  # keep leg_length + eps inside its range
        A = decart.motor_map(q)
        cols = []
        for i in (10, 11, 12):  # left leg_length, ankle_roll, ankle_pitch
            motors = []
            for s in (1, -1):
                dq = q.copy()
                dq[i] += s * eps
                qpos = decart.plant_qpos(m, dq)
                d.qpos[:] = qpos
                mujoco.mj_forward(m, d)
                assert decart.loop_residual(m, d) < 1e-9  # an assembled plant pose
                motors.append([qpos[ix["left_ankle_motor_a"]], qpos[ix["left_ankle_motor_b"]]])
            cols.append((np.array(motors[0]) - np.array(motors[1])) / (2 * eps))
        G = np.array(cols).T  # (2 motors, (leg_length, roll, pitch)): motor velocities per joint velocity
        # virtual power: joint torques = Gᵀ τ_m (+ the leg-length motor on leg_length)
        tau = rng.normal(size=12)
        tm = A @ tau
        back = G.T @ tm[4:6]
        back[0] += tm[3]
        assert np.allclose(back, tau[3:6], rtol=1e-5, atol=1e-5)


def test_serial_motor_map_is_the_identity(design):
    r = decart_robot(design, "serial")
    assert np.array_equal(r.motor_map(r.q_standing), np.eye(12))


def test_standing_pose_has_the_soles_flat_on_the_ground(robot):
    model = robot.pin_model
    data = model.createData()
    pin.framesForwardKinematics(model, data, robot.q_standing)
    for frame, side in ((robot.left_foot_frame, 1), (robot.right_foot_frame, -1)):
        M = data.oMf[model.getFrameId(frame)]
        assert M.translation[2] == pytest.approx(0.0, abs=1e-9) and side * M.translation[1] > 0.05
        assert np.allclose(M.rotation, np.eye(3), atol=1e-9)
    m, d = _plant(robot, floor=True)
    d.qpos[:] = robot.plant_qpos(m, robot.q_standing)
    d.qpos[2] -= 1e-6  # 1 µm into the floor: a contact at distance exactly 0 is a rounding coin toss
    mujoco.mj_forward(m, d)
    assert d.ncon == 8  # four corner spheres a foot touch the floor
    assert np.allclose(d.contact.dist[: d.ncon], -1e-6, atol=1e-9)
    assert set(np.round(d.contact.friction[: d.ncon, 0], 9)) == {robot.friction}


def _static_torques(robot, q) -> np.ndarray:
    """Joint torques holding q still with the weight shared by the 8 sole corners (least-norm vertical forces)."""
    model = robot.pin_model
    data = model.createData()
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    rows = []
    for frame in (robot.left_foot_frame, robot.right_foot_frame):
        fid = model.getFrameId(frame)
        J6 = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        R = data.oMf[fid].rotation
        for c in robot.foot_contacts:
            r = R @ c
            Jp = J6[:3] - pin.skew(r) @ J6[3:]
            rows.append(Jp[2])
    Jz = np.array(rows)  # (8, nv)
    f = np.linalg.lstsq(Jz[:, :6].T, g[:6], rcond=None)[0]
    assert np.all(f > 0) and np.allclose(Jz[:, :6].T @ f, g[:6])
    return g[6:] - Jz[:, 6:].T @ f


def test_stands_still_under_static_torques_and_a_light_pd(robot):
    """Feed-forward static torques (Pinocchio) mapped to motors by ctrl(): the plant stands, loops closed."""
    m, d = _plant(robot, floor=True)
    d.qpos[:] = robot.plant_qpos(m, robot.q_standing)
    mujoco.mj_forward(m, d)
    tau0 = _static_torques(robot, robot.q_standing)
    com0 = d.subtree_com[0].copy()
    res = 0.0
    for _ in range(round(1.0 / m.opt.timestep)):
        q, v = robot.state(m, d)
        tau = tau0 + 100.0 * (robot.q_standing[7:] - q[7:]) - 4.0 * v[6:]
        d.ctrl[:] = robot.ctrl(m, d, tau)
        mujoco.mj_step(m, d)
        res = max(res, robot.loop_residual(m, d))
    assert np.linalg.norm(d.subtree_com[0] - com0) < 0.01
    q, _ = robot.state(m, d)
    assert np.abs(q[7:] - robot.q_standing[7:]).max() < 0.02
    if getattr(robot, "variant", None) == "decart":
        assert res < 1e-4


def test_exports_compile_and_carry_the_design(design):
    for variant in VARIANTS:
        xml = biped_mjcf_bytes(design, variant).decode()
        m = mujoco.MjModel.from_xml_string(xml)
        assert m.nu == 12 and "decart-design" in xml
        urdf = biped_urdf_bytes(design, variant).decode()
        model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer(), mimic=True)
        assert model.nq == 19 and "decart-design" in urdf
    assert b"<mimic" in biped_urdf_bytes(design, "decart") and b"<mimic" not in biped_urdf_bytes(design, "serial")


def test_floor_option(design):
    assert biped_spec(design, floor=True).geom("floor") is not None
    assert biped_spec(design, floor=False).geom("floor") is None


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [
        ({"torso_mass_kg": -1.0}, "torso_mass_kg"),
        ({"hip_width_m": 0.05}, "hip_width_m"),
        ({"friction": float("nan")}, "friction"),
        ({"timestep_s": 0.1}, "timestep_s"),
    ],
)
def test_bad_options_are_clear_errors(kwargs, word):
    with pytest.raises(InvalidInput, match=word):
        BipedOptions(**kwargs)


def test_bad_variant_and_bad_torques(design, decart):
    with pytest.raises(InvalidInput, match="variant"):
        decart_robot(design, "cassie")
    m, d = _plant(decart)
    with pytest.raises(InvalidInput, match="tau_joints"):
        decart.ctrl(m, d, np.zeros(5))


def test_g1_masses_joints_and_limits_are_the_urdfs(g1):
    full = pin.buildModelFromUrdf(str(_g1_path()))
    m, _ = _plant(g1)
    mass = sum(i.mass for i in full.inertias)
    assert float(m.body_mass.sum()) == pytest.approx(mass, abs=1e-9)
    assert sum(i.mass for i in g1.pin_model.inertias) == pytest.approx(mass, abs=1e-9)
    assert mass == pytest.approx(33.34, abs=0.01)
    for k, j in enumerate(g1.joint_names):
        i = full.joints[full.getJointId(j)].idx_v
        assert g1.motor_effort[k] == full.effortLimit[i] and g1.motor_velocity[k] == full.velocityLimit[i]
    assert np.allclose(m.actuator_forcerange[:, 1], g1.motor_effort)
    assert m.nv == 18 and m.nu == 12  # arms and waist welded
    assert np.array_equal(g1.motor_map(g1.q_standing), np.eye(12))


def test_g1_contacts_are_the_urdfs_four_spheres_a_foot(g1):
    m, _ = _plant(g1)
    feet = [i for i in range(m.ngeom) if m.geom_contype[i]]
    assert len(feet) == 8 and all(m.geom_type[i] == mujoco.mjtGeom.mjGEOM_SPHERE for i in feet)
    assert np.allclose(m.geom_size[feet, 0], 0.005)
    assert np.allclose(sorted(g1.foot_contacts[:, 0]), [-0.05, -0.05, 0.12, 0.12])


def test_standing_problems_name_a_motor_too_weak_to_hold_the_pose(design):
    from decart_kin.biped import standing_problems, static_torques

    robot = decart_robot(design)
    assert standing_problems(robot) == []
    tau, f = static_torques(robot)
    assert np.all(f > 0) and f.sum() == pytest.approx(sum(i.mass for i in robot.pin_model.inertias) * 9.81)
    weak = decart_robot(design.with_values({"leg_length_motor.effort": 20.0}))
    problems = standing_problems(weak)
    assert problems and all("leg_length_motor" in p and "20 N·m" in p for p in problems)


def test_torso_and_arm_figures_are_the_g1s_upper_body():
    """The defaults of BipedOptions recomputed from the G1 URDF (pelvis + waist + torso; each arm)."""
    from decart_kin.biped import _options as o

    model = pin.buildModelFromUrdf(str(_g1_path()))
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    hips = [data.oMi[model.getJointId(f"{s}_hip_pitch_joint")].translation for s in ("left", "right")]
    mid = (hips[0] + hips[1]) / 2

    def composite(names):
        total = pin.Inertia.Zero()
        for n in names:
            j = 0 if n == "universe" else model.getJointId(n)
            total += data.oMi[j].act(model.inertias[j])
        return total

    torso = composite(["universe", "waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint"])
    assert torso.mass == pytest.approx(o.G1_TORSO_MASS_KG, abs=1e-3)
    assert np.allclose(torso.lever - mid, o.G1_TORSO_COM_M, atol=1e-3)
    assert np.allclose(np.diag(torso.inertia), o.G1_TORSO_INERTIA_KGM2, atol=1e-3)
    arm = composite([n for n in model.names if n.startswith(("left_shoulder", "left_elbow", "left_wrist"))])
    assert arm.mass == pytest.approx(o.G1_ARM_MASS_KG, abs=1e-3)
    assert np.allclose(arm.lever - mid, o.G1_ARM_COM_M, atol=1e-3)
    I = arm.inertia
    assert np.allclose([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]], o.G1_ARM_INERTIA_KGM2, atol=1e-3)


def test_robots_pickle_and_rebuild_the_same_plant(robot):
    """A robot crosses process boundaries (search workers): pickled, it builds the same plant."""
    import pickle

    back = pickle.loads(pickle.dumps(robot))
    a, b = robot.spec().compile(), back.spec().compile()
    assert (a.nq, a.nv, a.nu, a.neq) == (b.nq, b.nv, b.nu, b.neq)
    assert np.array_equal(a.body_mass, b.body_mass) and np.array_equal(back.q_standing, robot.q_standing)
    assert np.array_equal(back.motor_map(robot.q_standing), robot.motor_map(robot.q_standing))
    assert back.joint_names == robot.joint_names and back.motor_names == robot.motor_names


def _mirror_name(name: str) -> str:
    """The right-leg body that mirrors left-leg body ``name``: the rod channels a and b swap sides."""
    base = name.removeprefix("left_")
    for a, b in (("_a", "_b"), ("_b", "_a")):
        if base.endswith(a):
            base = base[: -len(a)] + b
            break
    return "right_" + base


@pytest.mark.parametrize("variant", VARIANTS)
def test_the_right_leg_is_the_mirror_image_of_the_left(design, variant):
    """At a mirror-symmetric pose every right-leg body's mass, CoM and inertia mirror the left's (y -> -y).

    Symmetric pose: the pitch-type joints equal, hip yaw, hip roll and ankle roll opposite (both legs keep
    the same joint axes); the rods' channel a of one leg mirrors channel b of the other.
    """
    robot = decart_robot(design, variant)
    m, d = _plant(robot)
    rng = np.random.default_rng(7)
    M = np.diag([1.0, -1.0, 1.0])
    checked = 0
    for _ in range(4):
        q = _random_q(robot, design, rng, base=False)
        left = q[7:13]
        q[13:19] = left * np.array([-1, -1, 1, 1, -1, 1])
        d.qpos[:] = robot.plant_qpos(m, q)
        mujoco.mj_forward(m, d)
        for b in range(m.nbody):
            name = m.body(b).name
            if not name.startswith("left_") or m.body_mass[b] == 0.0:
                continue
            r = m.body(_mirror_name(name)).id
            assert m.body_mass[r] == m.body_mass[b]
            assert np.allclose(d.xipos[r], M @ d.xipos[b], atol=1e-9), name
            Il = d.ximat[b].reshape(3, 3) @ np.diag(m.body_inertia[b]) @ d.ximat[b].reshape(3, 3).T
            Ir = d.ximat[r].reshape(3, 3) @ np.diag(m.body_inertia[r]) @ d.ximat[r].reshape(3, 3).T
            assert np.allclose(Ir, M @ Il @ M, atol=1e-12), name
            checked += 1
    assert checked >= 4 * (24 if variant == "decart" else 6)


def test_plant_timestep_keeps_the_rod_loops_closed_in_a_fast_leg_swing(decart):
    """Default timestep: a 2 Hz, ±0.6 rad leg-pitch and leg-length swing (ankle at 3 Hz) keeps p99 < 1e-5 m.

    Gravity off, torso floating, PD through ctrl(); 1 s. The walking issue asks p99 <= 1e-4 m while walking.
    """
    m, d = _plant(decart)
    m.opt.gravity[:] = 0.0
    d.qpos[:] = decart.plant_qpos(m, decart.q_standing)
    mujoco.mj_forward(m, d)
    kp = np.array([300.0, 300, 300, 600, 60, 60] * 2)
    kd = np.array([10.0, 10, 10, 20, 2, 2] * 2)
    ts = m.opt.timestep
    res = []
    for k in range(round(1.0 / ts)):
        t = k * ts
        q, v = decart.state(m, d)
        target = decart.q_standing[7:].copy()
        s2 = np.sin(2 * np.pi * 2 * t)
        target[2], target[3] = 0.6 * s2, -0.75 + 0.6 * s2
        target[4], target[5] = 0.3 * np.sin(2 * np.pi * 1.5 * t), target[3] - target[2] + 0.3 * np.sin(6 * np.pi * t)
        d.ctrl[:] = decart.ctrl(m, d, kp * (target - q[7:]) - kd * v[6:])
        mujoco.mj_step(m, d)
        res.append(decart.loop_residual(m, d))
    q, v = decart.state(m, d)
    assert np.abs(v[6:]).max() > 3.0  # it really swung
    assert np.percentile(res, 99) < 1e-5


def test_a_design_without_rods_has_no_decart_biped_but_a_serial_one(design):
    import dataclasses

    from decart_kin.errors import InvalidDesign

    bare = dataclasses.replace(design, rods=None)
    with pytest.raises(InvalidDesign, match="rods"):
        decart_robot(bare)
    with pytest.raises(InvalidDesign, match="rods"):
        biped_spec(bare)
    assert decart_robot(bare, "serial").spec().compile().nu == 12
