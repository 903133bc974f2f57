"""The exported MJCF in MuJoCo against the closed forms (DECART.md §2, docs/rods.md) and Pinocchio.

Each simulation reads the model back from its XML and steps it with MuJoCo; the
figures are those of docs/mjcf.md (``python -m decart_kin.mjcf.validate``).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.design import default_design
from decart_kin.mjcf import compile_model
from decart_kin.mjcf._linkage import ROD_BODIES
from decart_kin.mjcf.sim import assembled_qpos
from decart_kin.mjcf.validate import ankle_drive, free_swing, leg_length_sweep, mimic_urdf_swing
from decart_kin.models import design_urdf_bytes, pinocchio_model

MODIFIED = {"thigh_length": 0.33, "knee_link_length": 0.1, "hip_link_mass": 3.0}


@pytest.fixture(scope="module", params=["default", "modified"])
def design(request):
    d = default_design()
    return d if request.param == "default" else d.with_values(MODIFIED)


def test_leg_length_motor_keeps_the_ankle_on_the_leg_axis(design):
    r = leg_length_sweep(design)
    lo, hi = design.joints["leg_length"].lower, design.joints["leg_length"].upper
    assert r.leg_length_range[0] > hi - 0.06 and r.leg_length_range[1] < lo + 0.1  # most of the range was swept
    assert r.axis_distance_m < 1e-3
    assert r.gear_error_rad < 1e-3 and r.four_bar_error_rad < 1e-3
    assert r.loop_residual_m < 1e-4


def test_ankle_motors_move_the_ankle_as_the_rod_solver_says(design):
    r = ankle_drive(design)
    assert r.samples >= 100
    assert r.roll_error_rad < 1e-3 and r.pitch_error_rad < 1e-3
    assert r.loop_residual_m < 1e-4


def test_free_swing_holds_the_loops_and_conserves_energy(design):
    r = free_swing(design)
    assert r.loop_residual_m < 1e-4 and r.gear_error_rad < 1e-3
    assert r.max_kinetic_j > 0.5  # it did swing
    # without joint limits (which absorb energy on impact) the energy stays within 2 % of the kinetic energy
    r = free_swing(design, joint_limits=False)
    assert r.limit_steps == 0 and r.loop_residual_m < 1e-4
    assert r.max_energy_error_j < 0.02 * r.max_kinetic_j


def test_mimic_urdf_in_mujoco_drifts_where_the_closed_chains_hold():
    d = default_design()
    urdf = design_urdf_bytes(d)
    mimic = mimic_urdf_swing(urdf)
    closed = free_swing(d)
    assert mimic.max_kinetic_j > 0.5
    assert mimic.gear_error_rad > 1e-2 > 1e-3 > closed.gear_error_rad


def _rods_massless(m: mujoco.MjModel) -> None:
    for i in range(m.nbody):
        name = m.body(i).name
        if name in ROD_BODIES or name.startswith(("ankle_crank", "ankle_idler", "ankle_lever")):
            m.body_mass[i] *= 1e-3
            m.body_inertia[i] *= 1e-3


def _pin_accel(pmodel, pdata, q, v):
    # WORLD convention: Pinocchio 4.1's LOCAL crba accumulates across calls with mimic joints
    M = pin.crba(pmodel, pdata, q, pin.Convention.WORLD)
    return np.linalg.solve(M, -pin.nle(pmodel, pdata, q, v))


def test_dynamics_equal_pinocchios_mimic_model():
    """At rest, the hard-constraint accelerations from MuJoCo's own M and J equal Pinocchio's M^-1 (-h) of the URDF.

    The rods are made (almost) massless, since the URDF has none. This checks every mass,
    inertia and the loops' geometry of the MJCF against an independent model.
    """
    d = default_design()
    m = compile_model(d)
    _rods_massless(m)
    data = mujoco.MjData(m)
    mujoco.mj_setConst(m, data)
    pmodel = pinocchio_model(d)
    pdata = pmodel.createData()
    idx = [m.jnt_dofadr[m.joint(j).id] for j in ACTUATED_JOINTS]
    rng = np.random.default_rng(11)
    lo = np.array([-0.7, -0.5, -1.6, -1.45, -0.6, -1.6])
    hi = np.array([0.7, 0.5, 1.6, 0.0, 0.6, 0.6])
    for q in rng.uniform(lo, hi, size=(8, 6)):
        data.qpos[:] = assembled_qpos(m, d, q)
        data.qvel[:] = 0.0
        mujoco.mj_forward(m, data)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, data, M)
        J = np.array(data.efc_J).reshape(data.nefc, m.nv)
        # the rigid mechanism: M a - J^T f = -h, J a = 0 (v = 0); the redundant loop rows make it rank-deficient
        K = np.block([[M, -J.T], [J, np.zeros((len(J), len(J)))]])
        sol = np.linalg.lstsq(K, np.concatenate([-data.qfrc_bias, np.zeros(len(J))]), rcond=1e-12)[0]
        hard = sol[: m.nv][idx]
        ref = _pin_accel(pmodel, pdata, q, np.zeros(6))
        np.testing.assert_allclose(hard, ref, rtol=1e-4, atol=1e-4 * np.abs(ref).max())


def test_free_swing_follows_pinocchios_mimic_dynamics():
    """0.15 s of free swing (no limits): MuJoCo on the MJCF (rods ~massless) against RK4 on Pinocchio's model."""
    d = default_design()
    m = compile_model(d)
    _rods_massless(m)
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_LIMIT)
    data = mujoco.MjData(m)
    mujoco.mj_setConst(m, data)
    q0 = np.array([0.2, 0.1, 0.5, -0.7, 0.2, -0.3])
    data.qpos[:] = assembled_qpos(m, d, q0)
    idx = [m.jnt_qposadr[m.joint(j).id] for j in ACTUATED_JOINTS]
    pmodel = pinocchio_model(d)
    pdata = pmodel.createData()

    def f(x):
        return np.concatenate([x[6:], _pin_accel(pmodel, pdata, x[:6], x[6:])])

    x, h = np.concatenate([q0, np.zeros(6)]), m.opt.timestep
    for _ in range(round(0.15 / h)):
        mujoco.mj_step(m, data)
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    moved = np.abs(x[:6] - q0).max()
    assert moved > 0.1  # the leg did swing
    np.testing.assert_allclose(data.qpos[idx], x[:6], atol=0.02 * moved)
