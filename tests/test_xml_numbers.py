"""Model files are written at a precision every platform reproduces (decart_kin.xml_numbers)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from lxml import etree

from decart_kin.design import default_design
from decart_kin.models import design_urdf_bytes, serial_urdf_bytes
from decart_kin.xml_numbers import DECIMALS, URDF_NUMBER_ATTRIBUTES, fmt, fmt_angle


def _numbers(data: bytes) -> list[tuple[str, str]]:
    root = etree.fromstring(data)
    return [
        (name, word)
        for el in root.iter()
        if isinstance(el.tag, str)
        for name, text in el.attrib.items()
        if name in URDF_NUMBER_ATTRIBUTES
        for word in text.split()
    ]


def test_every_number_of_both_urdfs_has_at_most_the_stated_decimals():
    for data in (design_urdf_bytes(default_design()), serial_urdf_bytes(default_design())):
        words = _numbers(data)
        assert len(words) > 100
        for name, word in words:
            v = float(word)
            assert word != "-0.0", name
            if name == "rpy" and word == repr(round(v / (math.pi / 2)) * (math.pi / 2)):
                continue  # an exact multiple of pi/2
            assert round(v, DECIMALS) == v, (name, word)


def test_last_bit_round_off_gives_the_same_text():
    # The committed-file failure of a fresh machine: izz differed in its last digit between CPUs.
    a, b = 0.0006058143939393938, 0.0006058143939393936
    assert a != b and fmt(a) == fmt(b) == "0.000605814394"
    assert fmt(8.840419081344954e-21) == fmt(-1.785943248756557e-20) == "0.0"


@given(st.floats(min_value=-10.0, max_value=10.0, allow_nan=False))
def test_fmt_reads_back_within_half_a_unit_of_the_last_place(v):
    assert abs(float(fmt(v)) - v) <= 0.5 * 10.0**-DECIMALS + 1e-15


@given(st.integers(min_value=-8, max_value=8), st.floats(min_value=-1e-13, max_value=1e-13))
def test_multiples_of_half_pi_are_kept_exact(k, eps):
    # 12-place rounding would push pi/2 past pi/2, where rpy read back from a matrix flips to (pi, pi/2, pi)
    assert float(fmt_angle(k * math.pi / 2 + eps)) == k * math.pi / 2 + 0.0
    assert np.isclose(float(fmt_angle(0.3 + eps)), 0.3, atol=1e-12)
