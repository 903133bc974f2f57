"""Helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from ..design import Design, default_design


def add_design_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--design", metavar="FILE", help="design file (TOML, or a URDF/MJCF exported by decart); "
                   "default: the shipped urdf/decart.toml")


def design_of(args: argparse.Namespace) -> Design:
    """The design of ``--design FILE`` (checked as the API checks an upload), else the shipped one."""
    from ..design.file import read_design_file

    return read_design_file(args.design) if getattr(args, "design", None) else default_design()


def finite_float(text: str) -> float:
    """Argparse type: a finite float, with an error that names the value."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return v


def print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")

