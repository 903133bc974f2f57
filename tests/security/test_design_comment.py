"""The design comment of exported files is found in linear time: URDF and MJCF share one search (issue 10 item 5)."""

from __future__ import annotations

import pytest

from decart_kin.design import default_design, design_comment
from decart_kin.errors import InvalidDesign
from decart_kin.mjcf import design_from_mjcf, mjcf_bytes

from .timing import time_ratio

HOSTILE_LINE = b"<!-- decart-design\n"


def _refused_mjcf(data: bytes) -> None:
    with pytest.raises(InvalidDesign):
        design_from_mjcf(data)


def test_mjcf_design_comment_search_is_linear_on_a_hostile_file():
    # The MJCF reader had its own copy of the quadratic regex; a doubled input must not take 4x the time.
    n = HOSTILE_LINE * 5_000  # 95 KB (the regex: ~2 s here, ~8 s at 2x)
    ratio = time_ratio(lambda: _refused_mjcf(n + n), lambda: _refused_mjcf(n), repeat=7)
    assert ratio < 3.0, f"2x the input took {ratio:.1f}x the time (linear: ~2, quadratic: ~4)"


def test_mjcf_design_round_trips_through_the_shared_search():
    data = mjcf_bytes(default_design())
    assert design_comment(data) is not None
    assert design_from_mjcf(data) == default_design()
    assert design_from_mjcf(HOSTILE_LINE.replace(b"<!-- ", b"<!-x ") * 100 + data) == default_design()
