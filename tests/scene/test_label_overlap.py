"""No label text overlaps another in the camera presets, for designs across the Design tab's ranges, DecARt-S or not.

The texts: DecARt's part labels, DecARt-S's when shown, and the rod stages' labels of the Rods overlay (a part
label must keep clear of them; two rod stage labels are the overlay's own business and not checked here).

Each design is set the way a person does (the Design panel's ``apply``, one key at a time); the labels are checked at
the pose the tab then shows (the sole target kept when reachable) and at the design's standing pose. The screen-box
model is :mod:`tests.scene.label_boxes` (~5 px a character, ~10 px a line, anchored as the label says), the anchors
composed from the scene's nodes; the camera is the preset's (:func:`app.scene.camera.preset_view`, as the preset
buttons set it, DecARt-S moved beside DecARt for that view).
"""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from app.scene.camera import preset_view
from app.scene.target import default_target

from .label_boxes import gap, shown_boxes

#: Designs across the Design tab's ranges: the accepted ends of each geometry slider, a few values between,
#: the A/B test's design B (tests/scene/test_compare.py) and a 0.9 m reach (l1 + l3 + 2 l2 = 0.06 + 0.08 + 0.76).
DESIGNS: dict[str, dict[str, float]] = {
    "default": {},
    "ab_design_b": {"thigh_length": 0.35},
    "reach_0.9m": {"thigh_length": 0.38},
    "thigh_min": {"thigh_length": 0.125},  # below ~0.124 m the pushrods reach a dead centre
    "thigh_0.6": {"thigh_length": 0.6},
    "thigh_max": {"thigh_length": 1.0},
    "hip_link_0": {"hip_link_length": 0.0},
    "hip_link_max": {"hip_link_length": 0.5},
    "knee_link_min": {"knee_link_length": 0.034},  # the rods refuse shorter knee links
    "knee_link_max": {"knee_link_length": 0.44},  # ... and longer ones
    "ankle_height_0": {"ankle_height": 0.0},
    "ankle_height_max": {"ankle_height": 0.3},
    "fold_most": {"leg_length.lower": -1.55},
    "fold_little": {"leg_length.lower": -0.8},
    "fold_least": {"leg_length.lower": -0.3},  # the standing target stays inside the leg's short reach range
    "hip_and_knee_0.2": {"hip_link_length": 0.2, "knee_link_length": 0.2},
}
PRESETS = ("side", "front", "three_quarter")


def _overlaps(tab, serial: bool) -> tuple[list[str], float]:
    """Every overlapping pair (as 'preset: a over b') of the labels shown, and the smallest gap [tan units]."""
    s, scene = tab.session, tab.panels.teach.scene
    reach = s.design.ankle_reach_m[1] + s.design.l4
    legs = [("", s.leg, scene.labels), ("R.", s.leg, SimpleNamespace(handles=tab.panels.rods.labels))]
    if serial:
        assert scene.serial.shown and scene.serial.labels is not None
        legs.append(("S.", scene.serial.leg, scene.serial.labels))
    bad, smallest = [], float("inf")
    for preset in PRESETS:
        scene.set_camera(preset)  # a click on the preset: DecARt-S moves beside DecARt for this view
        view, _ = preset_view(preset, reach, serial_shown=serial)
        boxes = shown_boxes(view, legs)
        keys = sorted(boxes)
        assert len(keys) >= (17 if serial else 12)  # every label is checked (two rod stages), none hidden to pass
        for i, a in enumerate(keys):
            for b in keys[i + 1:]:
                if a.startswith("R.") and b.startswith("R."):
                    continue  # the rod stages' own labels are the Rods overlay's (app/scene/rods_overlay.py)
                g = gap(boxes[a], boxes[b])
                smallest = min(smallest, g)
                if g <= 0.0:
                    bad.append(f"{preset}: {a} over {b}")
    return bad, smallest


@pytest.mark.parametrize("serial", [False, True], ids=["decart", "with_serial"])
@pytest.mark.parametrize("name", list(DESIGNS))
def test_label_texts_do_not_overlap_in_the_camera_presets(tab, name, serial):
    """No two label texts (DecARt's, and DecARt-S's when shown) overlap in the side, front and three-quarter views."""
    s, teach = tab.session, tab.panels.teach
    if serial:
        teach.show_serial.value = True
    for key, value in DESIGNS[name].items():
        assert tab.panels.design.apply(key, value), f"{name}: {key} = {value} refused"
    kept, _ = _overlaps(tab, serial)
    s.set_target(default_target(s.design))  # the design's own standing pose
    standing, _ = _overlaps(tab, serial)
    problems = [f"kept pose, {p}" for p in kept] + [f"standing pose, {p}" for p in standing]
    assert not problems, f"{name}: " + "; ".join(problems)


@pytest.mark.parametrize("kind", ["map", "lines"])
@pytest.mark.parametrize("name", ["default", "reach_0.9m", "thigh_min", "thigh_max", "knee_link_max"])
def test_label_texts_do_not_overlap_in_the_study_side_view(tab, name, kind):
    """The Study tab's side view (the leg beside the study's map, as StudyMap frames it) reads too."""
    import numpy as np
    from study_files import KEYS, grid_rows  # tests/study_files.py

    from app.scene.camera import frame_box, leg_box
    from app.scene.views.map_place import SIDE
    from decart_kin.study.picture import render_picture

    s, scene = tab.session, tab.panels.teach.scene
    for key, value in DESIGNS[name].items():
        assert tab.panels.design.apply(key, value), f"{name}: {key} = {value} refused"
    study = tab.panels.study
    study.map.show(render_picture(grid_rows(vel=(10.0,)) if kind == "lines" else grid_rows(), KEYS))
    reach = s.design.ankle_reach_m[1] + s.design.l4
    lo0, hi0 = leg_box(reach, None)
    lo1, hi1 = study.map.where.box()
    view = frame_box(SIDE, np.minimum(lo0, lo1), np.maximum(hi0, hi1), aspect=1.6)
    rods = SimpleNamespace(handles=tab.panels.rods.labels)
    boxes = shown_boxes(view, [("", s.leg, scene.labels), ("R.", s.leg, rods)])
    keys = sorted(boxes)
    assert len(keys) >= 12
    bad = [f"{a} over {b}" for i, a in enumerate(keys) for b in keys[i + 1:]
           if not (a.startswith("R.") and b.startswith("R.")) and gap(boxes[a], boxes[b]) <= 0.0]
    assert not bad, f"{name}, {kind}: " + "; ".join(bad)


@pytest.mark.parametrize("name", ["default", "ab_design_b", "reach_0.9m", "thigh_max"])
def test_label_texts_do_not_overlap_over_the_knee_sweep(tab, name):
    """The length-only step sweeps the knee: at the stretched, half-sitting and crouched poses the texts read too.

    (For these designs; the layout prefers such places for every design, see app/scene/labels.SWEEP_POSES.)
    """
    from decart_kin.poses import named_poses

    s = tab.session
    for key, value in DESIGNS[name].items():
        assert tab.panels.design.apply(key, value), f"{name}: {key} = {value} refused"
    problems = []
    for pose in named_poses(s.design):
        if pose.name in ("stretched", "half_sitting", "crouched"):
            s.set_joints(pose.joints)
            problems += [f"{pose.name}, {p}" for p in _overlaps(tab, serial=False)[0]]
    assert not problems, f"{name}: " + "; ".join(problems)


def test_the_layout_is_kept_for_a_change_that_moves_no_part(monkeypatch):
    """A mass or a leg motor figure moves no part: that design reuses the layout; a segment length is laid out anew."""
    import app.scene.views.labels as labels_module
    from app.scene.views.labels import decart_labels, layout_key, serial_labels
    from decart_kin.design import default_design

    d = default_design()
    heavier = d.with_values({"thigh_mass": 0.9, "leg_pitch_motor.effort": 120.0})
    longer = d.with_values({"thigh_length": 0.38})
    assert layout_key(heavier) == layout_key(d) != layout_key(longer)
    base = decart_labels(d), serial_labels(d)
    searches = []
    real = labels_module.place_labels
    monkeypatch.setattr(labels_module, "place_labels", lambda *a, **k: searches.append(1) or real(*a, **k))
    assert (decart_labels(heavier), serial_labels(heavier)) == base and not searches  # reused, not searched again
    moved = {s.key: s.position for s in decart_labels(longer)} != {s.key: s.position for s in base[0]}
    assert moved and len(searches) == 1  # a new geometry: one new layout search
