"""The Design and Pose tabs refuse or clamp bad values and say what to do (server side)."""

from __future__ import annotations

import pytest

from app.scene.refusal import explain, nearest_accepted
from decart_kin.design import FIELD_MAP
from decart_kin.errors import InvalidDesign


def test_every_design_slider_spans_a_range_a_designer_uses_with_no_refused_end(tab, design):
    """Masses and motor figures span default/5 to default×5; lengths the part of the valid range the rules accept.

    The default sits on the track, not at the far left of 0.1–5000; each end is accepted, one step beyond refused.
    """
    from app.scene.design.panel import ACCEPTED_RANGE, DESIGNER_UNITS, MAIN_KEYS, slider_step

    for key, sl in tab.panels.design.sliders.items():
        spec, v = FIELD_MAP[key], design.get(key)
        assert spec.lower <= sl.min <= v <= sl.max <= spec.upper, key
        if key not in MAIN_KEYS:  # the advanced rod keys keep their valid range
            assert (sl.min, sl.max) == (spec.lower, spec.upper), key
            continue
        if spec.unit in DESIGNER_UNITS:
            assert 0.1 < (v - sl.min) / (sl.max - sl.min) < 0.5, key  # the default is on the track, not at an end
        for end, beyond in ((sl.min, sl.min - slider_step(key)), (sl.max, sl.max + slider_step(key))):
            design.with_values({key: end})  # an end of the slider is accepted
            if key in ACCEPTED_RANGE and spec.lower <= beyond <= spec.upper and (end, beyond) != (spec.lower,) * 2:
                if (end == sl.min and end > spec.lower) or (end == sl.max and end < spec.upper):
                    with pytest.raises(InvalidDesign):  # ... and a step beyond a narrowed end is refused
                        design.with_values({key: beyond})
        assert "range" in sl.hint, key  # the hint names the valid range
    assert {"thigh_length", "knee_link_length"} <= set(ACCEPTED_RANGE)
    assert any(k.startswith("rods.") for k in tab.panels.design.sliders)  # the rod keys are editable too


def test_a_refusal_names_the_field_its_range_and_the_nearest_accepted_value(tab, wait_for, design):
    panel, s = tab.panels.design, tab.session
    before = s.design
    assert not panel.apply("knee_link_length", 0.0)
    assert s.design is before and panel.sliders["knee_link_length"].value == before.get("knee_link_length")
    text = panel.message.content
    assert "knee_link_length = 0 m" in text and "[0, 0.5] m" in text and "dead centre" in text
    wait_for(lambda: "Keep knee_link_length ≥" in panel.message.content, what="the bound")
    bound = float(panel.message.content.split("Keep knee_link_length ≥ ")[1].split(" ")[0])
    assert before.with_values({"knee_link_length": bound})  # the bound is accepted ...
    with pytest.raises(InvalidDesign):  # ... and a little below it is not
        before.with_values({"knee_link_length": bound - 0.01 * before.get("knee_link_length")})
    assert panel.f_details.visible and "rods.knee_front_phase" in panel.details.content


def test_out_of_range_is_named_with_the_range_and_no_search(design):
    try:
        design.with_values({"thigh_length": 3.0})
    except InvalidDesign as exc:
        r = explain("thigh_length", 3.0, exc)
    assert r.out_of_range and "outside its valid range [0.05, 1] m" in r.summary


def test_nearest_accepted_bisects_to_the_boundary(design):
    limit = 0.2  # a made-up acceptance rule with a known boundary
    got = nearest_accepted(design, "thigh_length", 0.1, iterations=12,
                           accepts=lambda d, k, v: v >= limit)
    assert limit <= got < limit + (design.get("thigh_length") - 0.1) / 2**12 + 1e-12


def test_joint_mode_clamps_to_the_range_and_says_so(tab):
    s = tab.session
    r = s.design.joints["ankle_pitch"]
    q = list(s.q)
    q[5] = r.lower - 0.4
    u = s.set_joints(q, source="joints")
    assert u.q[5] == r.lower and u.clamped == ("ankle_pitch",) and not u.reachable
    assert "outside its range" in u.message and f"{r.lower:g}" in u.message
    s.flush()
    assert "Clamped" in tab.panels.pose.reach.content
    u = s.set_joints(s.q, source="joints")
    assert u.reachable and not u.clamped


def test_a_design_tab_change_to_a_little_folding_leg_is_shown(tab):
    """leg_length.lower = -0.3 rad: the tab shows the design standing (it raised before)."""
    panel, s = tab.panels.design, tab.session
    assert panel.apply("leg_length.lower", -0.3)
    assert s.design.joints["leg_length"].lower == -0.3 and s.last.reachable
    assert s.design.joints["leg_length"].lower <= s.q[3] <= s.design.joints["leg_length"].upper
    assert panel.message.content.startswith("OK")


def test_a_design_without_a_pose_to_show_is_refused_and_nothing_is_replaced(tab, monkeypatch):
    """Should a design have no standing pose, the tab keeps the old design, leg and pose, and says so."""
    import app.scene.session as session_module
    from app.scene.target import Target

    panel, s = tab.panels.design, tab.session
    before, leg, q = s.design, s.leg, s.q
    def no_stand(d):  # a stand-in standing pose out of reach: solving it raises the IK's own refusal
        t = Target(height=5.0)
        return t, t.solve(d)

    monkeypatch.setattr(session_module, "standing_pose", no_stand)
    assert not panel.apply("leg_length.lower", -0.3)  # the kept target is out of reach, the stand-in too
    assert s.design is before and s.leg is leg and s.q == q
    assert "Refused; the design is unchanged" in panel.message.content and "out of reach" in panel.message.content
    assert panel.sliders["leg_length.lower"].value == before.get("leg_length.lower")
