"""``decart ik``: closed-form inverse kinematics of one sole target, checked by Pinocchio FK.

The target is the sole frame: x forward, y left [m], height below the hip-pitch
axis [m] (z = -height), and the foot's roll, pitch, yaw [rad]
(R = Rz(yaw) Rx(roll) Ry(pitch)). ``fk_error_m`` is the distance between the
target and where Pinocchio puts the sole frame of the URDF at the solution.
"""

from __future__ import annotations

import argparse

import numpy as np

from ..conventions import SOLE_FRAME
from ..kinematics import FORMS, inverse_kinematics, joint_dict
from ..rotations import rotation_rpy
from ._common import add_design_arg, design_of, finite_float, print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``ik`` subcommand to ``decart``'s subparsers."""
    p = sub.add_parser("ik", help="closed-form IK of a sole target", description=__doc__)
    p.add_argument("--x", type=finite_float, required=True, help="sole x, forward [m]")
    p.add_argument("--y", type=finite_float, required=True, help="sole y, left [m]")
    p.add_argument("--height", type=finite_float, required=True, help="sole depth below the hip-pitch axis [m]")
    p.add_argument("--roll", type=finite_float, default=0.0, help="foot roll [rad]")
    p.add_argument("--pitch", type=finite_float, default=0.0, help="foot pitch [rad]")
    p.add_argument("--yaw", type=finite_float, default=0.0, help="foot yaw [rad]")
    p.add_argument("--form", choices=FORMS, default="exact", help="exact (default) or the published equations")
    add_design_arg(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``decart ik`` with parsed arguments; returns the exit status."""
    from ..models import design_urdf_path, pinocchio_sole_pose
    design = design_of(args)
    pos = np.array([args.x, args.y, -args.height])
    rpy = np.array([args.roll, args.pitch, args.yaw])
    res = inverse_kinematics(design, pos, rpy, form=args.form)
    q = res.q
    path = design_urdf_path(design)
    p_fk, R_fk = pinocchio_sole_pose(design, q)
    err_m = float(np.linalg.norm(p_fk - pos))
    import pinocchio as pin

    err_rad = float(np.linalg.norm(pin.log3(rotation_rpy(rpy).T @ R_fk)))  # angle of the residual rotation
    out = {
        "joints": joint_dict(q),
        "urdf": str(path),
        "foot_frame": SOLE_FRAME,
        "fk_error_m": err_m,
        "fk_error_rad": err_rad,
        "form": args.form,
        "target": {
            "x": args.x,
            "y": args.y,
            "height": args.height,
            "roll": args.roll,
            "pitch": args.pitch,
            "yaw": args.yaw,
        },
    }
    if args.json:
        print_json(out)
    else:
        for name, v in out["joints"].items():
            print(f"{name:>12s} {v:+.6f} rad")
        print(f"Pinocchio FK of {out['foot_frame']} on {path}: error {err_m:.3g} m, {err_rad:.3g} rad")
    return 0
