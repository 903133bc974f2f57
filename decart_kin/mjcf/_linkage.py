"""The DecARt closed chains in an MjSpec: the knee's gear pair and 4-bar, and the ankle rods.

Knee (DECART.md §2): the 4-bar's parallel bar is a body (``parallel_bar``, hinged on the
knee link by ``four_bar``) whose upper end is held on the hip link by a ``connect``
constraint, so the knee link translates without turning (``knee_upper = -leg_length``
follows from the loop, it is not imposed). The gear pair of the knee link is a joint
equality ``knee_lower = GEAR_RATIO * knee_upper``: the shin turns against the knee link as
much as the thigh does, in the mirrored sense (two equal gears in mesh).

Ankle (docs/rods.md), per channel ``a``/``b``: the motor crank (joint ``ankle_motor_a``)
on the hip link, the idler and the lever on the knee link (joints ``ankle_idler_a``,
``ankle_lever_a``), the front and rear thigh rods (hinged on the crank, their lower end
held on the idler by a ``connect``), the front and rear knee rods (hinged on the idler,
held on the lever) and the pushrod (a universal joint at the lever tip, two hinges, its
lower end held on the foot's ball joint by a ``connect``). All positions come from the
rod solver's reference pose (:func:`decart_kin.rods.solve_rods` at leg_length = ankle = 0,
where both motor angles are 0), so the model is assembled at q = 0.

Every ``connect`` is named after its loop (:data:`LOOPS`) and has a pair of sites,
``<loop>:1`` on the first body and ``<loop>:2`` on the second, at the points it holds
together: their distance is the loop residual (:func:`decart_kin.mjcf.sim.loop_residuals`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TypeAlias

import mujoco
import numpy as np

from ..conventions import MIMIC_JOINTS
from ..design import Design
from ..rods import MOTOR_NAMES, ROD_NAMES, solve_rods
from ._tree import VISUAL_GROUP, Tree

#: knee_lower / knee_upper: the gear pair's ratio in joint coordinates (equal gears in mesh).
GEAR_RATIO: float = MIMIC_JOINTS["knee_lower"][1] / MIMIC_JOINTS["knee_upper"][1]
#: Name of the 4-bar's closing constraint.
FOUR_BAR_LOOP = "four_bar_loop"
#: Name of the gear-pair joint equality.
GEAR_EQUALITY = "knee_gear"
#: Rod names that are bodies, in :data:`decart_kin.rods.ROD_NAMES` order.
ROD_BODIES: tuple[str, ...] = ROD_NAMES
#: Rod bodies' mass [kg] each (the design has no rod masses; a small figure keeps the solver well conditioned).
ROD_MASS_KG = 0.005
#: Crank, idler and lever bodies' mass [kg] each.
PIVOT_MASS_KG = 0.005
Vec: TypeAlias = Sequence[float] | np.ndarray
_ROD_RADIUS = 0.004
_ROD_RGBA = {"front": [0.20, 0.40, 0.90, 1.0], "rear": [0.85, 0.20, 0.20, 1.0]}


def loop_names() -> tuple[str, ...]:
    """Every ``connect`` constraint of the DecARt model: the 4-bar, then one per rod (its lower end)."""
    return (FOUR_BAR_LOOP, *(f"{r}_loop" for r in ROD_NAMES))


#: Every loop-closing ``connect`` of the DecARt model.
LOOPS: tuple[str, ...] = loop_names()


def _rod_inertia(m: float, length: float, axis: np.ndarray) -> list[float]:
    """Full inertia [ixx, iyy, izz, ixy, ixz, iyz] of a thin uniform rod of ``length`` along unit ``axis``."""
    i_perp = m * (length**2 / 12 + _ROD_RADIUS**2 / 4)
    i_ax = m * _ROD_RADIUS**2 / 2
    a = axis / np.linalg.norm(axis)
    inertia = i_perp * np.eye(3) + (i_ax - i_perp) * np.outer(a, a)
    return [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]


def _local(tree: Tree, body: str, p_world: Vec) -> list[float]:
    """A world point at q = 0 in the frame of ``body``."""
    T = tree.world[body]
    return [float(v) for v in T[:3, :3].T @ (np.asarray(p_world, dtype=float) - T[:3, 3])]


def _connect(
    spec: mujoco.MjSpec,
    name: str,
    body1: mujoco.MjsBody,
    anchor1: Vec,
    body2: mujoco.MjsBody,
    anchor2: Vec,
    solref: Vec,
    solimp: Vec,
) -> mujoco.MjsEquality:
    """A site-based ``connect`` holding site ``<name>:1`` (``anchor1``, body1 frame) on ``<name>:2`` (``anchor2``)."""
    body1.add_site(name=f"{name}:1", pos=list(anchor1), size=[0.003, 0, 0], group=VISUAL_GROUP + 3)
    body2.add_site(name=f"{name}:2", pos=list(anchor2), size=[0.003, 0, 0], group=VISUAL_GROUP + 3)
    eq = spec.add_equality(name=name)
    eq.type = mujoco.mjtEq.mjEQ_CONNECT
    eq.objtype = mujoco.mjtObj.mjOBJ_SITE
    eq.name1, eq.name2 = f"{name}:1", f"{name}:2"
    eq.solref, eq.solimp = list(solref), list(solimp)
    return eq


def _moving_body(
    parent: mujoco.MjsBody, name: str, pos: Vec, mass: float, com: Vec, inertia: list[float]
) -> mujoco.MjsBody:
    body = parent.add_body(name=name, pos=[float(v) for v in pos])
    body.explicitinertial = True
    body.mass = mass
    body.ipos = [float(v) for v in com]
    body.fullinertia = inertia
    return body


def _hinge(body: mujoco.MjsBody, name: str, axis: Vec = (0.0, 1.0, 0.0)) -> mujoco.MjsJoint:
    return body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(axis))


def _capsule(body: mujoco.MjsBody, name: str, p0: Vec, p1: Vec, radius: float, rgba: Vec) -> None:
    g = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[radius, 0, 0], group=VISUAL_GROUP)
    g.fromto = [*map(float, p0), *map(float, p1)]
    g.contype, g.conaffinity, g.mass = 0, 0, 0.0
    g.rgba = rgba


def add_knee(spec: mujoco.MjSpec, tree: Tree, design: Design, solref: Vec, solimp: Vec) -> None:
    """Close the 4-bar with a ``connect`` and couple the knee joints by the gear pair's joint equality."""
    l2 = design.l2
    bar = tree.bodies["parallel_bar"]
    top = np.array([0.0, 0.0, l2])  # the bar's upper pivot, bar frame (the URDF bar runs up l2)
    top_world = tree.world["parallel_bar"][:3, :3] @ top + tree.world["parallel_bar"][:3, 3]
    _connect(
        spec, FOUR_BAR_LOOP, bar, top, tree.bodies["hip_link"], _local(tree, "hip_link", top_world), solref, solimp
    )
    eq = spec.add_equality(name=GEAR_EQUALITY)
    eq.type = mujoco.mjtEq.mjEQ_JOINT
    eq.objtype = mujoco.mjtObj.mjOBJ_JOINT
    eq.name1, eq.name2 = "knee_lower", "knee_upper"
    eq.data[0:5] = [0.0, GEAR_RATIO, 0.0, 0.0, 0.0]
    eq.solref, eq.solimp = list(solref), list(solimp)


def add_rods(spec: mujoco.MjSpec, tree: Tree, design: Design, solref: Vec, solimp: Vec) -> dict[str, str]:
    """Add the ankle rod linkage of ``design`` (its ``[rods]`` section); returns motor name -> crank joint name."""
    st = solve_rods(design, 0.0, 0.0, 0.0)
    if np.abs(st.motor_angles).max() > 1e-9:  # pragma: no cover - the solver's reference pose defines motor 0
        raise RuntimeError(f"rod solver: reference motor angles {st.motor_angles} are not 0")
    ends = np.asarray(st.endpoints)  # (10, 2, 3), hip_link frame == world at q = 0 up to the hip's pose
    T_hip = tree.world["hip_link"]

    def world(p: Vec) -> np.ndarray:
        return T_hip[:3, :3] @ np.asarray(p, dtype=float) + T_hip[:3, 3]

    motors: dict[str, str] = {}
    for c, ch in enumerate("ab"):
        piv = {k: world(st.pivots[f"{k}_{ch}"]) for k in ("motor", "idler", "lever", "ball")}
        i0 = 5 * c
        # the three pivots: crank on the hip link, idler and lever on the knee link
        small = [1e-6, 1e-6, 1e-6, 0.0, 0.0, 0.0]
        crank = _moving_body(
            tree.bodies["hip_link"],
            f"ankle_crank_{ch}",
            _local(tree, "hip_link", piv["motor"]),
            PIVOT_MASS_KG,
            (0, 0, 0),
            small,
        )
        idler = _moving_body(
            tree.bodies["knee_link"],
            f"ankle_idler_{ch}",
            _local(tree, "knee_link", piv["idler"]),
            PIVOT_MASS_KG,
            (0, 0, 0),
            small,
        )
        lever = _moving_body(
            tree.bodies["knee_link"],
            f"ankle_lever_{ch}",
            _local(tree, "knee_link", piv["lever"]),
            PIVOT_MASS_KG,
            (0, 0, 0),
            small,
        )
        motor_joint = MOTOR_NAMES[c]
        _hinge(crank, motor_joint)
        _hinge(idler, f"ankle_idler_{ch}")
        _hinge(lever, f"ankle_lever_{ch}")
        motors[motor_joint] = motor_joint
        # pivot bodies' frames are world-aligned at q = 0, origins at the pivots
        pivot_of = {"crank": (crank, piv["motor"]), "idler": (idler, piv["idler"]), "lever": (lever, piv["lever"])}
        stages = (
            (ROD_NAMES[i0 + 0], "crank", "idler"),
            (ROD_NAMES[i0 + 1], "crank", "idler"),
            (ROD_NAMES[i0 + 2], "idler", "lever"),
            (ROD_NAMES[i0 + 3], "idler", "lever"),
        )
        for k, (rod, src, dst) in enumerate(stages):
            e0, e1 = world(ends[i0 + k, 0]), world(ends[i0 + k, 1])
            b0, o0 = pivot_of[src]
            b1, o1 = pivot_of[dst]
            _capsule(b0, f"{rod}_arm0", (0, 0, 0), e0 - o0, 0.006, [0.3, 0.3, 0.3, 1.0])
            _capsule(b1, f"{rod}_arm1", (0, 0, 0), e1 - o1, 0.006, [0.3, 0.3, 0.3, 1.0])
            d = e1 - e0
            body = _moving_body(
                b0, rod, e0 - o0, ROD_MASS_KG, d / 2, _rod_inertia(ROD_MASS_KG, float(np.linalg.norm(d)), d)
            )
            _hinge(body, f"{rod}_hinge")
            _capsule(body, f"{rod}_body", (0, 0, 0), d, _ROD_RADIUS, _ROD_RGBA["front" if k % 2 == 0 else "rear"])
            _connect(spec, f"{rod}_loop", body, d, b1, e1 - o1, solref, solimp)
        # the pushrod: a universal joint at the lever tip, the ball joint on the foot closed by a connect
        rod = ROD_NAMES[i0 + 4]
        t0, f0 = world(ends[i0 + 4, 0]), world(ends[i0 + 4, 1])
        d = f0 - t0
        _capsule(lever, f"{rod}_lever_arm", (0, 0, 0), t0 - piv["lever"], 0.006, [0.3, 0.3, 0.3, 1.0])
        body = _moving_body(
            lever, rod, t0 - piv["lever"], ROD_MASS_KG, d / 2, _rod_inertia(ROD_MASS_KG, float(np.linalg.norm(d)), d)
        )
        y = np.array([0.0, 1.0, 0.0])
        n = np.cross(y, d)
        n /= np.linalg.norm(n)
        _hinge(body, f"{rod}_u1", y)
        _hinge(body, f"{rod}_u2", n)
        _capsule(body, f"{rod}_body", (0, 0, 0), d, _ROD_RADIUS, _ROD_RGBA["front"])
        foot = tree.bodies["foot"]
        _capsule(
            foot,
            f"{rod}_foot_arm",
            _local(tree, "foot", tree.world["foot"][:3, 3]),
            _local(tree, "foot", f0),
            0.005,
            [0.3, 0.3, 0.3, 1.0],
        )
        _connect(spec, f"{rod}_loop", body, d, foot, _local(tree, "foot", f0), solref, solimp)
    return motors
