"""FastParams parsing (one parser for the CLI and the app) and the warm-started duration search."""

from __future__ import annotations

import math

import pytest

from decart_kin.errors import InvalidInput
from decart_kin.fast import FastParams, fast_for_leg, leg_for_design


def test_from_mapping_typed_and_text_agree():
    typed = FastParams.from_mapping({"foot_kp": 400, "early_stop": False, "sim_substeps": 2, "start_foot": "flat",
                                     "torque_limit_scale": math.inf, "springs": "compliant"})
    text = FastParams.from_mapping({"foot_kp": "400", "early_stop": "false", "sim_substeps": "2",
                                    "start_foot": "flat", "torque_limit_scale": "inf", "springs": "compliant"})
    assert typed == text
    assert typed.foot_kp == 400.0 and typed.early_stop is False and typed.sim_substeps == 2
    assert FastParams.from_mapping(None) == FastParams() == FastParams.from_mapping({})


@pytest.mark.parametrize("values, match", [
    ({"nope": 1}, "unknown parameter 'nope'; valid: length_factor"),
    ({"dt_s": "abc"}, "dt_s='abc': expected a number"),
    ({"dt_s": True}, "dt_s=True: expected a number"),
    ({"early_stop": "maybe"}, "early_stop='maybe': expected true or false"),
    ({"early_stop": 1}, "early_stop=1: expected true or false"),
    ({"sim_substeps": 1.5}, "sim_substeps=1.5: expected an integer"),
    ({"start_foot": "tilted"}, "start_foot='tilted': choices leg_tilt, flat"),
    ({"start_foot": 3}, "start_foot=3: expected one of leg_tilt, flat"),
    ({"springs": "soft"}, "springs='soft': choices rigid, compliant"),
    ({"ankle_limits": "motor"}, "ankle_limits='motor': choices joint, rods"),
    ({"dt_s": 1.0}, r"dt_s=1.0: valid range \[1e-05, 0.05\]"),
    ({"tilt_deg": "nan"}, "tilt_deg=nan: not a number"),
])
def test_from_mapping_errors_name_key_value_and_range(values, match):
    with pytest.raises(InvalidInput, match=match):
        FastParams.from_mapping(values)


def test_from_mapping_refuses_a_non_mapping():
    with pytest.raises(InvalidInput, match="mapping"):
        FastParams.from_mapping([("foot_kp", 1)])  # type: ignore[arg-type]


def test_the_rule_is_in_the_json(design):
    from decart_kin.fast import fast_for_design

    res = fast_for_design(design, params=FastParams(resolution_s=0.005))
    d = res.to_dict()
    assert d["parameters"]["start_foot"] == "leg_tilt" and d["model"]["start_foot"] == "leg_tilt"
    assert d["model"]["foot_flat"] is False
    assert d["constraints"] == 0 and d["max_loop_residual_m"] is None
    assert d["actuated_joints"] == list(res.model.joints)


@pytest.mark.parametrize("hint", [0.172, 0.150, 0.3, 1.9])
def test_a_hint_changes_neither_fast_nor_the_trials(design, hint):
    """FAST has no start point (docs/fast.md "Definition"): a warm-start hint is checked and changes nothing."""
    leg = leg_for_design(design)
    P = FastParams()
    cold = fast_for_leg(leg, P)
    warm = fast_for_leg(leg, P, hint_s=hint)
    assert warm.fast_s == cold.fast_s and warm.status == cold.status
    assert [(t.duration_s, t.passed) for t in warm.trials] == [(t.duration_s, t.passed) for t in cold.trials]
    for t in warm.trials:  # every duration from the floor up fails until FAST passes
        assert t.passed == (t.duration_s >= warm.fast_s)


def test_warm_start_refuses_a_bad_hint(design):
    with pytest.raises(InvalidInput, match="hint_s"):
        fast_for_leg(leg_for_design(design), FastParams(), hint_s=-1.0)
