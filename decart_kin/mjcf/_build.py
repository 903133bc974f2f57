"""Design -> MuJoCo model (``mujoco.MjSpec``) of the DecARt leg or of DecARt-S, and its MJCF text.

The model is built with MuJoCo's own model-editing API and written by its XML writer
(``MjSpec.to_xml``); no XML is assembled by hand. It records the design it was made
from like the URDF does: the design TOML is the XML comment at the top of the file
(``decart-design``), so :func:`design_from_mjcf` reads it back.

Structure (``docs/mjcf.md``): the URDF's links with their masses and inertias
(:mod:`decart_kin.mjcf._tree`), the closed chains of DecARt (:mod:`decart_kin.mjcf._linkage`),
one ``<motor>`` per motor with the design's effort as its force range (and control
range), and each motor's velocity limit as a ``<numeric>`` named like the design key
(``leg_pitch_motor.velocity``) [rad/s].
"""

from __future__ import annotations

import functools
from typing import Final, Literal

import mujoco

from ..conventions import ACTUATED_JOINTS, JOINT_MOTOR, MOTORS
from ..design import Design, design_comment_text, design_from_comment
from ..errors import InvalidDesign, InvalidInput
from ._linkage import add_knee, add_rods
from ._tree import add_tree

Variant = Literal["decart", "serial"]
#: Integration step [s]; the loops' time constant is 2 steps (MuJoCo's stiffest stable choice).
TIMESTEP_S: Final = 0.00025
#: solref (time constant [s], damping ratio) of every loop-closing equality.
LOOP_SOLREF: Final = (2 * TIMESTEP_S, 1.0)
#: solimp of every loop-closing equality: impedance 0.9999 at zero violation.
LOOP_SOLIMP: Final = (0.9999, 0.99999, 0.0001, 0.5, 2.0)
#: Newton solver iterations and tolerance.
SOLVER_ITERATIONS: Final = 100
SOLVER_TOLERANCE: Final = 1e-12
#: The joints each motor drives in the DecARt model (the ankle motors drive their cranks).
DECART_MOTOR_JOINTS: Final = {
    "hip_yaw_motor": "hip_yaw",
    "hip_roll_motor": "hip_roll",
    "leg_pitch_motor": "leg_pitch",
    "leg_length_motor": "leg_length",
    "ankle_motor_a": "ankle_motor_a",
    "ankle_motor_b": "ankle_motor_b",
}


def motor_joints(variant: Variant) -> dict[str, str]:
    """Motor name -> the joint its ``<motor>`` actuator drives, for ``variant``.

    DecARt: the ankle motors turn their cranks on the hip link. DecARt-S has no rods
    (DECART.md §5): its ankle motors act on the ankle joints as in its URDF, and the
    leg-length motor drives the knee.
    """
    if variant == "decart":
        return dict(DECART_MOTOR_JOINTS)
    from ..conventions import SERIAL_ACTUATED_JOINTS

    joints = dict(zip(ACTUATED_JOINTS, SERIAL_ACTUATED_JOINTS, strict=True))
    return {JOINT_MOTOR[j]: joints[j] for j in ACTUATED_JOINTS}


def _options(spec: mujoco.MjSpec) -> None:
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.compiler.saveinertial = True
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    o = spec.option
    o.timestep = TIMESTEP_S
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.solver = mujoco.mjtSolver.mjSOL_NEWTON
    o.iterations = SOLVER_ITERATIONS
    o.tolerance = SOLVER_TOLERANCE
    o.ls_iterations = 50
    o.gravity = [0.0, 0.0, -9.81]


def _actuators(spec: mujoco.MjSpec, design: Design, joints: dict[str, str]) -> None:
    for motor in MOTORS:
        m = design.motors[motor]
        act = spec.add_actuator(name=motor, target=joints[motor])
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_motor()
        act.gear[0] = 1.0
        act.ctrlrange = [-m.effort, m.effort]
        act.forcerange = [-m.effort, m.effort]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        spec.add_numeric(name=f"{motor}.velocity", data=[m.velocity])


def build_spec(design: Design, variant: Variant = "decart") -> mujoco.MjSpec:
    """The ``MjSpec`` of ``design``: DecARt with its closed chains, or DecARt-S (``variant="serial"``)."""
    spec = mujoco.MjSpec()
    _options(spec)
    spec.comment = design_comment_text(design)
    if variant == "decart":
        from ..models import design_urdf

        robot = design_urdf(design).robot  # the numbers of the URDF file (decart_kin.xml_numbers); only read
        spec.modelname = robot.name
        tree = add_tree(spec, robot)
        add_knee(spec, tree, design, LOOP_SOLREF, LOOP_SOLIMP)
        if design.rods is None:
            raise InvalidDesign(["rods: the MJCF model needs the [rods] section (the ankle linkage)"])
        add_rods(spec, tree, design, LOOP_SOLREF, LOOP_SOLIMP)
    elif variant == "serial":
        from ..models import serial_urdf

        robot = serial_urdf(design).robot  # shared and cached: add_tree only reads it
        spec.modelname = robot.name
        add_tree(spec, robot)
    else:
        raise InvalidInput(f"variant: {variant!r}; expected 'decart' or 'serial'")
    _actuators(spec, design, motor_joints(variant))
    return spec


@functools.lru_cache(maxsize=16)
def mjcf_bytes(design: Design, variant: Variant = "decart") -> bytes:
    """The MJCF (UTF-8 XML written by ``MjSpec.to_xml``) of ``design``; cached per design."""
    spec = build_spec(design, variant)
    spec.compile()
    return spec.to_xml().encode("utf-8")


def compile_model(design: Design, variant: Variant = "decart") -> mujoco.MjModel:
    """The compiled ``MjModel`` of the exported MJCF (parsed back from its XML, as a user would load it)."""
    return mujoco.MjModel.from_xml_string(mjcf_bytes(design, variant).decode("utf-8"))


def design_from_mjcf(data: bytes | str) -> Design:
    """Reload the design recorded in an MJCF written by :func:`mjcf_bytes`."""
    return design_from_comment(data.encode() if isinstance(data, str) else data, "mjcf")
