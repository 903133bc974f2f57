"""``decart export``: write the URDF (or MJCF) of a modified design, DecARt or its serial twin DecARt-S.

Start from the shipped design or ``--design FILE`` (a TOML design file, or a
URDF exported by decart: its ``decart-design`` comment is read back), change
flat keys with ``--set KEY=VALUE`` (SI units; ``--list`` shows every key with
its unit, valid range and current value), and write the URDF (``--serial``:
DecARt-S, as ``decart convert-serial`` makes it). The URDF records its design
in a comment, so ``--design OUT.urdf`` reloads it: export -> load -> export is
byte-identical.

``--format mjcf`` writes a MuJoCo model instead (built with ``mujoco.MjSpec``; DecARt
with its closed chains: the knee's gear pair and 4-bar, the ankle rods; see
docs/mjcf.md). It records its design the same way, so ``--design leg.xml`` reloads it.

Examples:
  decart export --set thigh_length=0.30 --set leg_pitch_motor.effort=150 -o leg.urdf
  decart export --design leg.urdf --serial -o leg_s.urdf
  decart export --format mjcf -o leg.xml
  decart export --list
"""

from __future__ import annotations

import argparse
import difflib
import math
import re
import sys
from pathlib import Path

from ..conventions import SERIAL_SUFFIX
from ..design import FIELD_MAP, FIELDS, Design, default_design, dumps
from ..errors import InvalidDesign, InvalidInput
from ..models import design_urdf_bytes, serial_urdf_bytes
from ._common import print_json

#: Output formats of ``decart export``.
FORMATS: tuple[str, ...] = ("urdf", "mjcf")
_SERIAL_NAME_RE = re.compile(rb"<robot\s+name=\"[^\"]*" + re.escape(SERIAL_SUFFIX.encode()) + rb"\"")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export`` subcommand to ``decart``'s subparsers."""
    p = sub.add_parser(
        "export",
        help="write the URDF of a modified design (optionally DecARt-S)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--design", metavar="FILE", help="design to start from: a TOML design file or a URDF exported by decart"
    )
    p.add_argument(
        "--set",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        dest="changes",
        help="change one design key (SI units; repeatable; the last one of a key wins); keys: --list",
    )
    p.add_argument("--serial", action="store_true", help="write DecARt-S, the serial twin, instead of DecARt")
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="urdf",
        help="urdf (default) or mjcf (a MuJoCo model with the closed chains; docs/mjcf.md)",
    )
    p.add_argument(
        "-o", "--output", metavar="OUT", help="output file, .urdf or .xml (default: stdout unless only --design-out)"
    )
    p.add_argument("--design-out", metavar="FILE.toml", help="also write the resulting design file (TOML)")
    p.add_argument("--list", action="store_true", help="list every key with unit, valid range and current value")
    p.add_argument("--json", action="store_true", help="with --list: print JSON")
    p.set_defaults(func=run)


def load_design_file(path: str, serial: bool = False) -> Design:
    """A design from a TOML design file or from a URDF/MJCF exported by decart, checked as the API checks an upload.

    A URDF or MJCF must be exactly the model of the design its ``decart-design`` comment records
    (:mod:`decart_kin.design_file`): an edited, hostile or oversized file is refused.
    """
    from ..design.file import design_from_file_bytes, read_bounded

    data = read_bounded(path)
    design = design_from_file_bytes(data, path)
    if not serial and _SERIAL_NAME_RE.search(data):
        print(
            f"note: {path} is a DecARt-S URDF; its recorded design is the parametric DecARt leg "
            "(add --serial to export the serial twin again)",
            file=sys.stderr,
        )
    return design


def parse_changes(items: list[str]) -> dict[str, float]:
    """``KEY=VALUE`` strings -> {key: value [SI]}; raises InvalidDesign naming every bad one with the valid range."""
    problems: list[str] = []
    changes: dict[str, float] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key, text = key.strip(), text.strip()
        if not sep or not key:
            problems.append(f"{item!r}: expected KEY=VALUE, e.g. thigh_length=0.30")
            continue
        spec = FIELD_MAP.get(key)
        if spec is None:
            close = difflib.get_close_matches(key, list(FIELD_MAP), n=3)
            hint = f"did you mean {', '.join(close)}? " if close else ""
            problems.append(f"{key}: unknown key; {hint}run `decart export --list` for the {len(FIELDS)} valid keys")
            continue
        rng = f"valid range [{spec.lower:g}, {spec.upper:g}] {spec.unit}"
        try:
            value = float(text)
        except ValueError:
            problems.append(f"{key}: {text!r} is not a number; {rng}")
            continue
        if not math.isfinite(value):
            problems.append(f"{key}: {text!r} is not a finite number; {rng}")
            continue
        if not spec.lower <= value <= spec.upper:
            problems.append(f"{key}: {value!r} is out of range; {rng}")
            continue
        changes[key] = value
    if problems:
        raise InvalidDesign(problems, source="--set")
    return changes


def _list(design: Design, as_json: bool) -> None:
    values = design.values()
    if as_json:
        print_json(
            [
                {"key": f.key, "unit": f.unit, "lower": f.lower, "upper": f.upper, "value": values[f.key], "doc": f.doc}
                for f in FIELDS
            ]
        )
        return
    rows = [(f.key, f.unit, f"[{f.lower:g}, {f.upper:g}]", repr(values[f.key]), f.doc) for f in FIELDS]
    head = ("key", "unit", "valid range", "value", "meaning")
    widths = [max(len(r[i]) for r in (*rows, head)) for i in range(4)]
    print(f"# design {design.name!r}; set a key with --set KEY=VALUE (SI units)")
    for r in (head, *rows):
        print("  ".join(c.ljust(w) for c, w in zip(r[:4], widths, strict=True)) + "  " + r[4])


def _write(path: str, data: bytes) -> None:
    try:
        Path(path).write_bytes(data)
    except OSError as exc:
        raise InvalidInput(f"{path}: cannot write: {exc.strerror or exc}") from None


def _model_bytes(design: Design, fmt: str, serial: bool) -> bytes:
    """The exported file: URDF or MJCF, DecARt or DecARt-S."""
    if fmt == "mjcf":
        from ..mjcf import mjcf_bytes

        return mjcf_bytes(design, "serial" if serial else "decart")
    return serial_urdf_bytes(design) if serial else design_urdf_bytes(design)


def run(args: argparse.Namespace) -> int:
    """Run ``decart export`` with parsed arguments; returns the exit status."""
    design = load_design_file(args.design, args.serial) if args.design else default_design()
    changes = parse_changes(args.changes)
    if changes:
        design = design.with_values(changes)
    if args.list:
        _list(design, args.json)
        return 0
    data = _model_bytes(design, args.format, args.serial)
    if args.design_out:
        _write(args.design_out, dumps(design).encode("utf-8"))
        print(f"wrote {args.design_out}", file=sys.stderr)
    if args.output:
        _write(args.output, data)
        what = "DecARt-S" if args.serial else "DecARt"
        print(f"wrote {args.output} ({what} {args.format.upper()}, {len(data)} bytes)", file=sys.stderr)
    elif not args.design_out:
        sys.stdout.buffer.write(data)
    return 0
