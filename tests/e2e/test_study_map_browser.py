"""The Study tab's map in chromium: a person loads a results file, clicks a point of the map, the leg changes."""

from __future__ import annotations

import time

import numpy as np
import pytest
from study_files import KEYS, grid_rows, parquet_bytes  # tests/study_files.py: the results-file builder

from .helpers import MARKS, SHOTS, close_notices, screen_point, session_of, visible_text, wait_session

pytestmark = MARKS


@pytest.mark.slow
def test_click_on_the_map_loads_that_design(page, server, tmp_path):
    from app.scene.camera import frame_box, leg_box
    from app.scene.views.map_place import SIDE, placement
    from decart_kin.design import default_design
    from decart_kin.study.picture import render_picture

    rows = grid_rows()
    path = tmp_path / "results.parquet"
    path.write_bytes(parquet_bytes(rows))
    page.get_by_role("tab", name="Study").click()
    with page.expect_file_chooser() as fc:
        page.get_by_text("Load a results file (results.parquet)").click()
    fc.value.set_files(str(path))
    visible_text(page, "Loaded results.parquet: 9 points").wait_for(timeout=60_000)
    time.sleep(2.0)  # the camera turns to the leg and the map
    close_notices(page)

    # Where the server drew the map and put the camera (the same geometry, recomputed here) ...
    d = default_design()
    reach = d.ankle_reach_m[1] + d.l4
    pic = render_picture(rows, KEYS)
    where = placement(reach, pic.size_px)
    box = page.locator("canvas").first.bounding_box()
    lo0, hi0 = leg_box(reach, None)
    lo1, hi1 = where.box()
    view = frame_box(SIDE, np.minimum(lo0, lo1), np.maximum(hi0, hi1), aspect=box["width"] / box["height"])
    # ... so the person's click lands on the cell of point 7 (velocity 30 rad/s, effort 150 N·m).
    target = 7
    x, y = screen_point(where.pixel_world(*pic.centre_of(target), pic.size_px), view.position, view.look_at, box)
    before = session_of(server, page)["design_changes"]
    page.mouse.click(x, y)
    visible_text(page, f"Loaded point #{target}").wait_for(timeout=30_000)
    s = wait_session(server, page, lambda s: s["design_changes"] > before, "the clicked design in the tab")
    assert s["design_values"]["leg_length_motor.velocity"] == rows[target]["leg_length_motor.velocity"] == 30.0
    assert s["design_values"]["leg_pitch_motor.effort"] == rows[target]["leg_pitch_motor.effort"] == 150.0
    time.sleep(1.5)  # the red mark on the map
    page.screenshot(path=str(SHOTS / "study_map_click.png"), full_page=False)
