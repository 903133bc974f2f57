"""The Study tab's map in the scene: a click on a point loads its design; a results file fills the map."""

from __future__ import annotations

from dataclasses import astuple, dataclass

import numpy as np
import pytest
from study_files import KEYS, grid_rows, parquet_bytes

from app.scene.views.map_place import MapPlacement, placement, ray_to_pixel

pytest.importorskip("matplotlib")


@dataclass(frozen=True)
class Click:
    """What viser hands a click callback (the fields the map reads)."""

    ray_origin: tuple[float, float, float]
    ray_direction: tuple[float, float, float]


def _click_at(where: MapPlacement, size_px: tuple[int, int], col: float, row: float,
              eye=(-0.3, -2.5, 0.2)) -> Click:
    p = where.pixel_world(col, row, size_px)
    d = p - np.asarray(eye)
    return Click(tuple(eye), tuple(d / np.linalg.norm(d)))


def test_a_ray_through_a_pixel_comes_back_to_that_pixel():
    where = placement(0.9, (768, 576))
    assert where.position[0] + where.width_m / 2 < -0.4  # left of the leg's box, as the side camera sees it
    rng = np.random.default_rng(0)
    for col, row in rng.uniform((0, 0), (768, 576), size=(20, 2)):
        c = _click_at(where, (768, 576), col, row, eye=rng.uniform((-2, -3, -1), (1, -1.5, 1)))
        got = ray_to_pixel(c.ray_origin, c.ray_direction, where, (768, 576))
        assert got == pytest.approx((col, row), abs=1e-6)
    # Image row 0 is the panel's top edge; column 0 its left edge (world -x).
    top_left = where.pixel_world(0, 0, (768, 576))
    assert top_left[2] == pytest.approx(where.position[2] + where.height_m / 2)
    assert top_left[0] == pytest.approx(where.position[0] - where.width_m / 2)
    assert ray_to_pixel((0, -2, 0), (1, 0, 0), where, (768, 576)) is None  # parallel to the panel
    assert ray_to_pixel((0, -2, 0), (0, -1, 0), where, (768, 576)) is None  # pointing away


def test_a_results_file_fills_the_map_and_a_click_loads_that_point(tab, wait_for):
    p = tab.panels.study
    rows = grid_rows()
    assert p.load_results("results.parquet", parquet_bytes(rows))
    wait_for(lambda: p.picture is not None and p.map.picture is p.picture, what="the map")
    assert p.picture.kind == "map" and p.keys == KEYS
    assert "Loaded results.parquet: 9 points" in p.status.content
    before = tab.session.design_changes
    col, row = p.picture.centre_of(7)  # velocity 30 rad/s, effort 150 N·m
    p.map.click(*astuple(_click_at(p.map.where, p.picture.size_px, col + 4, row - 3)))
    assert tab.session.design_changes == before + 1
    m = tab.session.design.motors
    assert (m["leg_length_motor"].velocity, m["leg_pitch_motor"].effort) == (30.0, 150.0)
    assert p.selected == 7 and int(p.pick.value) == 7 and "Loaded point #7" in p.status.content
    wait_for(lambda: p.picture.selected == 7, what="the mark on the map")
    # A click beside the map's points loads nothing.
    p.map.click(*astuple(_click_at(p.map.where, p.picture.size_px, 2, 2)))
    assert tab.session.design_changes == before + 1


def test_a_bad_results_file_leaves_the_tab_as_it_was(tab, wait_for):
    p = tab.panels.study
    assert p.load_results("results.parquet", parquet_bytes(grid_rows()))
    rows = grid_rows()
    rows[2]["ratio"] = float("inf")
    assert not p.load_results("evil.parquet", parquet_bytes(rows))
    assert "Refused results file" in p.status.content and "'ratio'" in p.status.content
    assert len(p.rows) == 9 and p.source == "results.parquet"  # the good file's table stays
    assert not p.load_results("notes.txt", b"hello")
    assert "not a Parquet file" in p.status.content


def test_a_point_of_the_fast_lines_is_clickable_too(tab, wait_for):
    p = tab.panels.study
    assert p.load_results("line.parquet", parquet_bytes(grid_rows(vel=(20.0,)), columns=KEYS[1:]))
    wait_for(lambda: p.picture is not None and p.picture.kind == "lines", what="the FAST lines")
    serial = [(c, r) for i, c, r in p.picture.targets if i == 2][1]  # point 2's DecARt-S marker
    p.map.click(*astuple(_click_at(p.map.where, p.picture.size_px, *serial)))
    assert tab.session.design.motors["leg_pitch_motor"].effort == 240.0 and p.selected == 2


def test_each_point_says_what_limits_each_leg(tab, wait_for):
    """A point where DecARt-S is the faster (ratio 0.93 at 240 N·m, 30 rad/s) was shown without a word of why."""
    from decart_kin.study.plot import ratio_map_axes, require_matplotlib

    p = tab.panels.study
    rows = grid_rows()
    for r in rows:
        r.update(limiting_decart_kind="torque", limiting_decart_joint="leg_pitch",
                 limiting_serial_kind="velocity", limiting_serial_joint="knee")
    faster = rows[8]  # 30 rad/s, 240 N·m
    faster.update(fast_serial_s=0.93 * faster["fast_decart_s"], ratio=0.93, limiting_decart_kind="velocity",
                  limiting_decart_joint="leg_length", limiting_serial_kind="torque", limiting_serial_joint="knee")
    assert p.load_results("results.parquet", parquet_bytes(rows))
    wait_for(lambda: p.picture is not None, what="the map")
    table = p.table.content
    assert "DecARt limited by" in table and "DecARt-S limited by" in table
    row8 = next(line for line in table.splitlines() if line.startswith("| 8 |"))
    assert row8.rstrip(" |").endswith("0.930 | leg_length speed | knee torque")
    assert "Limited by" in table and "below 1 means DecARt-S is the faster" in table
    assert p.load(8)
    assert ("DecARt-S is the faster here" in p.status.content
            and "stopped by its leg_length speed limit" in p.status.content
            and "stopped by its knee torque limit" in p.status.content), p.status.content
    assert p.load(0) and "DecARt is the faster here" in p.status.content
    # The map's cell of that point says it too (D: DecARt, S: DecARt-S).
    plt = require_matplotlib()
    fig, ax, at, _ = ratio_map_axes(plt, rows, KEYS[1], KEYS[0], None, limits=True)
    texts = [t.get_text() for t in ax.texts]
    plt.close(fig)
    assert "0.93\nD: q̇ leg_length\nS: τ knee" in texts
    assert sum("D: τ leg_pitch\nS: q̇ knee" in t for t in texts) == 8
