"""``decart biped``: write the walking biped of a design, as a MuJoCo plant (MJCF) or a floating-base URDF.

Two legs of the design (DecARt with its closed chains, or ``--serial`` DecARt-S) on a floating
torso with the arms as lumped masses, about 35 kg in all with the defaults (docs/walk.md; the
torso and arm figures are the Unitree G1's upper body, :mod:`decart_kin.biped._options`).

``--format mjcf`` (default): the MuJoCo model built with ``mujoco.MjSpec``: a free joint ``root``
on the torso, legs prefixed ``left_``/``right_`` with their gear equality, 4-bar and rod loops,
twelve ``<motor>`` actuators (force range = the design's effort), four corner spheres per foot
and a floor plane. ``--format urdf``: the same robot for Pinocchio, knees as ``<mimic>`` joints
(load with ``pin.buildModelFromXML(text, pin.JointModelFreeFlyer(), mimic=True)``). Both record
the design in a ``decart-design`` comment. ``--info`` prints the biped's figures as JSON instead.

Examples:
  decart biped -o biped.xml
  decart biped --format urdf --serial -o biped_s.urdf
  decart biped --set thigh_length=0.31 --torso-mass 16 --info
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InvalidInput
from ._common import finite_float, print_json

FORMATS: tuple[str, ...] = ("mjcf", "urdf")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``biped`` subcommand to ``decart``'s subparsers."""
    p = sub.add_parser(
        "biped",
        help="write the walking biped of a design (MJCF plant or floating-base URDF)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--format", choices=FORMATS, default="mjcf", help="mjcf (MuJoCo plant, default) or urdf")
    p.add_argument("-o", "--output", metavar="FILE", help="output file (default: stdout)")
    p.add_argument("--serial", action="store_true", help="DecARt-S legs (the serial twin) instead of DecARt")
    p.add_argument(
        "--design", metavar="FILE", help="design to start from: a TOML design file or a URDF/MJCF exported by decart"
    )
    p.add_argument(
        "--set",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        dest="changes",
        help="change one design key (SI units; repeatable); keys: decart export --list",
    )
    p.add_argument("--torso-mass", type=finite_float, metavar="KG", help="torso mass without the arms [kg] (14.2)")
    p.add_argument("--hip-width", type=finite_float, metavar="M", help="distance of the hip yaw axes [m] (0.2)")
    p.add_argument("--friction", type=finite_float, metavar="MU", help="sliding friction of the soles (0.8)")
    p.add_argument("--info", action="store_true", help="print the biped's masses and contact figures as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``decart biped`` with parsed arguments; returns the exit status."""
    from ..biped import BipedOptions, biped_info, biped_mjcf_bytes, biped_urdf_bytes
    from ..biped._build import Variant
    from ..design import default_design
    from .export import load_design_file, parse_changes

    design = load_design_file(args.design, args.serial) if args.design else default_design()
    changes = parse_changes(args.changes)
    if changes:
        design = design.with_values(changes)
    given = {"torso_mass_kg": args.torso_mass, "hip_width_m": args.hip_width, "friction": args.friction}
    options = BipedOptions(**{k: v for k, v in given.items() if v is not None})
    variant: Variant = "serial" if args.serial else "decart"
    if args.info:
        print_json(biped_info(design, variant, options))
        return 0
    fmt = args.format
    data = biped_mjcf_bytes(design, variant, options) if fmt == "mjcf" else biped_urdf_bytes(design, variant, options)
    if args.output:
        try:
            Path(args.output).write_bytes(data)
        except OSError as exc:
            raise InvalidInput(f"{args.output}: cannot write: {exc.strerror or exc}") from None
        what = "DecARt-S" if args.serial else "DecARt"
        print(f"wrote {args.output} ({what} biped {fmt.upper()}, {len(data)} bytes)", file=sys.stderr)
    else:
        sys.stdout.buffer.write(data)
    return 0
