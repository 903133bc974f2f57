"""Numbers written into model files at a precision every platform reproduces.

A computed inertia or offset carries round-off in its last bits, and those bits differ between
CPUs and maths libraries (``izz="0.0006058143939393938"`` here, ``...936`` on another machine;
``ixz="8.84e-21"`` where the exact value is 0). The files the repository commits must regenerate
byte-identically everywhere, so every number of a model file is written rounded to
:data:`DECIMALS` decimal places (1e-12 m, kg, kg m², rad: far below any physical meaning, and far
above the round-off of the computations that make them). A value that differs between machines
only in its last bits then rounds to the same text unless it lies within round-off of a rounding
boundary (odds about 1e-4 per number), and exact zeros stay zero.
"""

from __future__ import annotations

import math
from typing import Final

from lxml import etree

#: Decimal places of every number written into a model file.
DECIMALS: Final = 12

#: URDF attributes that hold numbers (one, or a space-separated list).
URDF_NUMBER_ATTRIBUTES: Final = frozenset(
    {
        "xyz", "rpy", "value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz", "lower", "upper", "effort",
        "velocity", "multiplier", "offset", "size", "radius", "length", "scale", "damping", "friction",
        "soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity", "rising", "falling", "rgba",
    }
)  # fmt: skip


def fmt(value: float) -> str:
    """``value`` rounded to :data:`DECIMALS` places, as the shortest text that reads back to it (no ``-0.0``)."""
    v = round(float(value), DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0
    return repr(v) if math.isfinite(v) else str(v)


def fmt_angle(value: float) -> str:
    """An angle [rad]: a multiple of pi/2 within 10^-DECIMALS is written as that multiple exactly, else :func:`fmt`.

    Rounding pi/2 to 12 places would move it past pi/2, where roll-pitch-yaw angles read back
    from a rotation matrix jump (gimbal lock) to an equivalent but different triple.
    """
    k = round(float(value) / (math.pi / 2))
    if abs(float(value) - k * (math.pi / 2)) < 10.0**-DECIMALS:
        return repr(k * (math.pi / 2) + 0.0)
    return fmt(value)


def _fmt_list(text: str, angles: bool) -> str | None:
    parts = text.split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        return None
    return " ".join((fmt_angle if angles else fmt)(v) for v in values)


def round_urdf_numbers(root: etree._Element) -> None:
    """Rewrite every numeric attribute of a URDF tree in place at :data:`DECIMALS` places."""
    for el in root.iter():
        if not isinstance(el.tag, str):  # comments, processing instructions
            continue
        for name, text in el.attrib.items():
            if name in URDF_NUMBER_ATTRIBUTES:
                new = _fmt_list(text, angles=name == "rpy")
                if new is not None and new != text:
                    el.set(name, new)
