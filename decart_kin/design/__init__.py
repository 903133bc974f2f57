"""The parametric DecARt leg design: the frozen dataclass, its schema, its TOML file, its rules and limits.

This module is the package's public face; the parts are private modules: the dataclass and
loading (``_design``), the parameters with their units and ranges (``_schema``), the TOML text
(``_toml``), the rules for names and extra sections (``_rules``), the TOML nesting limit
(``_toml_depth``) and the design comment that exported URDF and MJCF files carry (``_comment``).
The complete check a server runs before storing a design (every export round-trips) builds the
URDF, so it is the submodule :mod:`decart_kin.design.check`.
"""

from __future__ import annotations

from ._comment import DESIGN_TAG, design_comment, design_comment_text, design_from_comment
from ._design import Design, default_design, dumps, from_dict, load, loads, to_dict
from ._rules import (
    MAX_DESIGN_BYTES,
    MAX_EXTRA_DEPTH,
    MAX_EXTRA_ITEMS,
    MAX_NAME_CHARS,
    SAFE_NAME_PATTERN,
    check_extra,
    check_name,
    extras_problems,
)
from ._schema import FIELD_MAP, FIELDS, FieldSpec, Geometry, JointRange, Masses, Motor
from ._toml_depth import MAX_TOML_NESTING, Nesting, nesting_depth

__all__ = [
    "DESIGN_TAG",
    "FIELDS",
    "FIELD_MAP",
    "MAX_DESIGN_BYTES",
    "MAX_EXTRA_DEPTH",
    "MAX_EXTRA_ITEMS",
    "MAX_NAME_CHARS",
    "MAX_TOML_NESTING",
    "SAFE_NAME_PATTERN",
    "Design",
    "FieldSpec",
    "Geometry",
    "JointRange",
    "Masses",
    "Motor",
    "Nesting",
    "check_extra",
    "check_name",
    "default_design",
    "design_comment",
    "design_comment_text",
    "design_from_comment",
    "dumps",
    "extras_problems",
    "from_dict",
    "load",
    "loads",
    "nesting_depth",
    "to_dict",
]
