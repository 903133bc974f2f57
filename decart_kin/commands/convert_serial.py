"""``decart convert-serial``: turn a DecARt leg URDF into its serial twin DecARt-S (DECART.md §5).

The closed chains (the 4-bar's parallel bar) and the knee gears are removed,
the leg-length joint is locked stretched (hip link and thigh become one rigid
``thigh``), and the knee becomes one actuated revolute joint ``knee`` with the
leg-length motor's effort and velocity limits; merged links keep mass, centre
of mass and inertia. See docs/serial.md.

IN is treated as untrusted: XML entities are refused, no DTD or network access,
no meshes are loaded. The design comment of IN is carried over only when IN is
still exactly the URDF of that design.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InvalidInput
from ..urdf import convert_serial_bytes


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``convert-serial`` subcommand to ``decart``'s subparsers."""
    p = sub.add_parser(
        "convert-serial",
        help="convert a DecARt URDF into the serial twin DecARt-S",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("input", metavar="IN.urdf", help="URDF of a DecARt-like leg")
    p.add_argument("-o", "--output", metavar="OUT.urdf", help="output file (default: stdout)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``decart convert-serial`` with parsed arguments; returns the exit status."""
    data, design = convert_serial_bytes(Path(args.input), source=args.input)
    if args.output:
        try:
            Path(args.output).write_bytes(data)
        except OSError as exc:
            raise InvalidInput(f"{args.output}: cannot write: {exc.strerror or exc}") from None
        print(f"wrote {args.output} ({len(data)} bytes)", file=sys.stderr)
    else:
        sys.stdout.buffer.write(data)
    if design is None:
        print(
            f"note: {args.input} has no design comment matching its content; the output records no design",
            file=sys.stderr,
        )
    return 0
