"""A/B: pin a design as A, change it, compare; the ghost of A follows the sole by A's own IK."""

from __future__ import annotations

import numpy as np

from app.scene.compare.figures import figures
from app.scene.events import FastFinished
from decart_kin.conventions import ACTUATED_JOINTS
from decart_kin.kinematics import forward_kinematics


def test_pin_as_a_keeps_a_ghost_and_a_table_of_both(tab, wait_for):
    s, cmp, fast = tab.session, tab.panels.compare, tab.panels.fast
    fast.runs.live = False  # A's FAST comes from the panel's own run
    a = s.design
    cmp.pin()
    assert cmp.a is a and cmp.ghost is not None
    wait_for(lambda: all(cmp.fast[a.digest()].get(leg) for leg in ("DecARt", "DecARt-S")), timeout_s=120,
             what="FAST of A")
    done: list[FastFinished] = []
    s.events.subscribe(FastFinished, done.append)
    assert tab.panels.design.apply("thigh_length", 0.35)
    fast.runs.run()
    wait_for(lambda: done, timeout_s=120, what="FAST of B")
    b = s.design
    text = cmp.table.content
    fa, fb = cmp.fast[a.digest()], cmp.fast[b.digest()]
    for leg in ("DecARt", "DecARt-S"):
        assert f"| FAST {leg} [s] | {fa[leg].fast_s:.3f} | {fb[leg].fast_s:.3f} |" in text
    ra, rb = figures(a).reach_m, figures(b).reach_m
    assert f"{ra[1]:.3f}" in text and f"{rb[1]:.3f}" in text and ra[1] != rb[1]
    assert a.digest()[:8] in text and b.digest()[:8] in text
    # the ghost is A's leg with its sole at B's sole (A's own IK)
    u = s.last
    q_ghost = [cmp.ghost.last_angles[j] for j in ACTUATED_JOINTS]
    assert np.allclose(forward_kinematics(a, np.array(q_ghost)).position_m,
                       [u.reached.x, u.reached.y, -u.reached.height], atol=1e-9)
    name, data = cmp.files("design")
    assert a.digest()[:8] in name and b"thigh_length" in data
