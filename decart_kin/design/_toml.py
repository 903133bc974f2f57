"""TOML text of a design: parsing text into the plain structure and writing the structure back as text.

Works on the plain structure only (nested dicts of numbers, strings, booleans
and lists); turning it into a validated :class:`~decart_kin.design.Design` is
:func:`decart_kin.design.from_dict`'s job.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from typing import Any

from ..errors import InvalidDesign
from ._schema import FIELDS
from ._toml_depth import MAX_TOML_NESTING, nesting_depth

#: Top-level tables of a design file that the schema interprets (the others are kept verbatim).
KNOWN_SECTIONS = ("schema", "name", "geometry", "masses", "joints", "motors", "rods")


def parse_toml(text: str, source: str = "design") -> dict[str, Any]:
    """The plain structure of a design's TOML text; raises InvalidDesign when it is not valid TOML.

    Arrays and inline tables nested deeper than :data:`~decart_kin.design.MAX_TOML_NESTING` are
    refused by a linear pre-scan before the (recursive) parser sees the text; a RecursionError the
    parser still hits is refused the same way.
    """
    nesting = nesting_depth(text, MAX_TOML_NESTING)
    if nesting.line_over is not None:
        raise InvalidDesign([f"<file>: arrays and inline tables nested {nesting.depth} levels deep (from line "
                             f"{nesting.line_over}); design files may nest at most {MAX_TOML_NESTING}"], source)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidDesign([f"<file>: not valid TOML: {exc}"], source) from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits (Python's int-from-text limit)
        raise InvalidDesign([f"<file>: not a usable TOML value: {str(exc)[:120]}"], source) from None
    except RecursionError:  # second line of defence: the pre-scan should have refused it
        raise InvalidDesign([f"<file>: nested too deeply to parse (arrays or inline tables; at most "
                             f"{MAX_TOML_NESTING} levels)"], source) from None


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def format_toml(data: Mapping[str, Any]) -> str:
    """TOML text with units of a design's plain structure (as :func:`decart_kin.design.to_dict` makes it)."""
    units = {f.key: f.unit for f in FIELDS}
    lines = [
        "# DecARt leg design. SI units: m, kg, rad, N·m, rad/s. Keys: `decart export --list`.",
        f"schema = {data['schema']}",
        f"name = {_fmt(data['name'])}",
    ]

    def table(header: str, values: Mapping[str, Any], prefix: str = "") -> None:
        lines.append("")
        lines.append(f"[{header}]")
        for k, v in values.items():
            unit = units.get(prefix + k)
            lines.append(f"{k} = {_fmt(v)}" + (f"  # [{unit}]" if unit else ""))

    table("geometry", data["geometry"])
    table("masses", data["masses"])
    for j, r in data["joints"].items():
        table(f"joints.{j}", r, prefix=f"{j}.")
    for m, v in data["motors"].items():
        table(f"motors.{m}", v, prefix=f"{m}.")
    if "rods" in data:
        table("rods", data["rods"], prefix="rods.")

    def extra(header: str, values: Mapping[str, Any]) -> None:
        scalars = {k: v for k, v in values.items() if not isinstance(v, Mapping)}
        tables = {k: v for k, v in values.items() if isinstance(v, Mapping)}
        if scalars or not tables:
            table(header, scalars)
        for k, v in tables.items():
            extra(f"{header}.{k}", v)

    for k, v in data.items():
        if k not in KNOWN_SECTIONS:
            extra(k, v)
    return "\n".join(lines) + "\n"
