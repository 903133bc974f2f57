"""How far the published IK equations (1)-(7) are off on our URDF, and which equation costs what.

Runs the published form over a workspace grid of sole targets that the exact
form reaches, puts the result through forward kinematics (analytic FK, itself
held to Pinocchio FK by the tests) and reports the worst and median position
and orientation errors. Then it corrects the equations one at a time, to
attribute the error:

    A  as printed
    B  A with the exact hip pitch  j2 = atan(-x_r cos(j1) / h)        (DECART.md)
    C  B with (7) rotating by -psi, as a +z yaw axis needs
    D  C with (6) adding, not subtracting, the leg-length angle (forward knee)
    E  D with (4) measured to the ankle (l4 along the foot's z, not the leg's)

Writes docs/ik_published_error.md with --write.
"""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np

from decart_kin.design import default_design
from decart_kin.kinematics import forward_kinematics, inverse_kinematics
from decart_kin.rotations import rotation_rpy


def published_variant(design, p, rpy, level: str) -> np.ndarray:
    """The published IK with one of its simplifications undone (``level``), for targets p, rpy."""
    l1, l2, l3, l4 = design.l1, design.l2, design.l3, design.l4
    x, y, h = p[:, 0], p[:, 1], -p[:, 2]
    roll, pitch, psi = rpy.T
    sgn = -1.0 if level >= "C" else 1.0
    xr = x * np.cos(psi) - sgn * y * np.sin(psi)
    yr = y * np.cos(psi) + sgn * x * np.sin(psi)
    if level >= "E":  # the ankle target: l4 along the foot's z axis
        tz = rotation_rpy(rpy)[:, :, 2]
        pa = p + l4 * tz
        x, y, h = pa[:, 0], pa[:, 1], -pa[:, 2]
        xr = x * np.cos(psi) + y * np.sin(psi)
        yr = y * np.cos(psi) - x * np.sin(psi)
        l4_axis = 0.0
    else:
        l4_axis = l4
    j1 = np.arctan(yr / h)
    j2 = np.arctan(-xr * np.cos(j1) / h) if level >= "B" else np.arctan(-xr / h)
    arg = (h / (np.cos(j1) * np.cos(j2)) - l1 - l3 - l4_axis) / (2 * l2)
    j3 = -np.arccos(np.clip(arg, -1, 1))
    j5 = pitch - j2 + j3 if level >= "D" else pitch - j2 - j3
    return np.stack([psi, j1, j2, j3, roll - j1, j5], axis=-1)


def errors(design, q, p, rpy):
    """(position error [m], orientation error [rad]) of joint vectors q against targets p, rpy."""
    fk = forward_kinematics(design, q)
    pos_err = np.linalg.norm(fk.position_m - p, axis=-1)
    # rotation angle between target and reached: ||Ra - Rb||_F = 2 sqrt(2) sin(angle / 2), exact near 0
    diff = np.linalg.norm(rotation_rpy(rpy) - fk.rotation, axis=(-2, -1))
    ang = 2.0 * np.arcsin(np.clip(diff / (2.0 * np.sqrt(2.0)), 0.0, 1.0))
    return pos_err, ang


def main() -> None:
    """Measure how far the published IK is off; print the table (or write the doc with --write)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write docs/ik_published_error.md")
    args = ap.parse_args()
    design = default_design()
    grid = list(
        itertools.product(
            np.linspace(-0.25, 0.25, 11),
            np.linspace(-0.12, 0.12, 7),
            np.linspace(0.30, 0.68, 9),
            (-0.2, 0.0, 0.2),
            (-0.3, 0.0, 0.3),
            (-0.3, 0.0, 0.3),
        )
    )
    g = np.array(grid)
    p = np.column_stack([g[:, 0], g[:, 1], -g[:, 2]])
    rpy = g[:, 3:]
    exact = inverse_kinematics(design, p, rpy, on_unreachable="mask")
    keep = exact.reachable
    p, rpy = p[keep], rpy[keep]
    pub = inverse_kinematics(design, p, rpy, form="published", on_unreachable="mask", clip=False)
    has = np.isfinite(pub.q).all(-1)
    lines = [
        "# How far the published IK equations are off",
        "",
        f"Made by `python examples/published_error.py --write` on the default design: {len(grid)} grid targets "
        f"(x in [-0.25, 0.25] m, y in [-0.12, 0.12] m, height in [0.30, 0.68] m, foot roll in +-0.2, pitch in "
        f"+-0.3, yaw in +-0.3 rad), {int(keep.sum())} of them reachable by the exact form. Errors are those of "
        "the sole frame after forward kinematics of the returned joints (joint limits not applied).",
        "",
        "| variant | worst position error (m) | median (m) | worst orientation error (rad) | median (rad) |",
        "|---|---|---|---|---|",
    ]
    descr = {
        "A": "A: equations (1)-(7) as printed",
        "B": "B: A + exact hip pitch atan(-x_r cos j1 / h)",
        "C": "C: B + (7) rotating by -psi (yaw axis +z)",
        "D": "D: C + (6) with +j3 (forward knee)",
        "E": "E: D + (4) to the ankle (l4 along the foot)",
    }
    results = {}
    for level in "ABCDE":
        q = pub.q if level == "A" else published_variant(design, p, rpy, level)
        pe, ae = errors(design, q, p, rpy)
        results[level] = (pe.max(), np.median(pe), ae.max(), np.median(ae))
        lines.append(
            f"| {descr[level]} | {pe.max():.4f} | {np.median(pe):.4f} | {ae.max():.4f} | {np.median(ae):.4f} |"
        )
    pe, ae = errors(design, exact.q[keep], p, rpy)
    lines.append(f"| exact form (ours) | {pe.max():.1e} | {np.median(pe):.1e} | {ae.max():.1e} | {np.median(ae):.1e} |")
    lines += [
        "",
        "What remains in E is the coupling the published (5)-(6) ignore: the ankle roll axis sits on the tilted",
        "shin, so with hip roll and a bent knee the foot needs a little hip yaw; the exact form solves for it.",
        f"(published form: {int(has.sum())} of {len(p)} targets had a real solution of (4)).",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.write:
        out = Path(__file__).resolve().parents[1] / "docs" / "ik_published_error.md"
        out.write_text(text)
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
