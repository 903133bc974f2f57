"""``decart urdf``: write the URDF of a design."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InvalidInput
from ._common import add_design_arg, design_of


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``urdf`` subcommand to ``decart``'s subparsers."""
    p = sub.add_parser("urdf", help="write the URDF of a DecARt leg design", description=__doc__)
    add_design_arg(p)
    p.add_argument("-o", "--output", metavar="OUT", help="output file (default: stdout)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``decart urdf`` with parsed arguments; returns the exit status."""
    from ..urdf import build_robot, urdf_bytes
    design = design_of(args)
    data = urdf_bytes(build_robot(design), design)
    if args.output:
        try:
            Path(args.output).write_bytes(data)
        except OSError as exc:
            raise InvalidInput(f"{args.output}: cannot write: {exc.strerror or exc}") from None
        print(f"wrote {args.output} ({len(data)} bytes)", file=sys.stderr)
    else:
        sys.stdout.buffer.write(data)
    return 0
