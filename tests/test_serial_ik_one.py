"""DecARt-S's one-target IK (plain floats) is the batch closed form: same angles, same reach, same reasons."""

from __future__ import annotations

import numpy as np
import pytest

from decart_kin.design import default_design
from decart_kin.errors import InvalidInput, UnreachableTarget
from decart_kin.serial import serial_fk, serial_ik, serial_ik_one
from decart_kin.serial import serial_inverse_kinematics as sik

RNG = np.random.default_rng(31)


def _targets(n: int) -> tuple[np.ndarray, np.ndarray]:
    p = np.stack([RNG.uniform(-0.4, 0.4, n), RNG.uniform(-0.3, 0.3, n), RNG.uniform(-0.9, 0.0, n)], -1)
    rpy = np.stack([RNG.uniform(-1.0, 1.0, n), RNG.uniform(-1.2, 1.2, n), RNG.uniform(-1.0, 1.0, n)], -1)
    return p, rpy


@pytest.mark.parametrize("thigh", [None, 0.30, 0.45])
def test_one_target_matches_the_batch_on_random_targets(thigh):
    """The batch code's angles (unclipped, to 1e-12 rad) and reachability; a refusal for the same reason."""
    d = default_design() if thigh is None else default_design().with_values({"thigh_length": thigh})
    p, rpy = _targets(7000)
    ref = sik(d, p, rpy, on_unreachable="mask", clip=False)
    kinds = set()
    for i in range(len(p)):
        try:
            q = serial_ik_one(d, p[i], rpy[i])
        except UnreachableTarget as exc:
            assert not ref.reachable[i], i
            with pytest.raises(UnreachableTarget) as one_by_batch:
                serial_ik(d, p[i], rpy[i])
            assert str(exc) == str(one_by_batch.value)  # the same reason, word for word
            kinds.add("orientation" if "orientation" in str(exc) else "range" if "range" in str(exc) else "distance")
            continue
        assert ref.reachable[i], i
        np.testing.assert_allclose(q, ref.q[i], atol=1e-12)
        kinds.add("reached")
    assert kinds == {"reached", "distance", "orientation", "range"}  # reachable targets and every kind of refusal
    assert ref.reachable.sum() > 500


def test_one_target_lands_on_its_target_and_refuses_as_serial_ik_does():
    """The public serial_ik_one: the FK of its answer is the target; a refusal is serial_ik's error, word for word."""
    d = default_design()
    p, rpy = _targets(3000)
    res = sik(d, p, rpy, on_unreachable="mask")
    hits = 0
    for i in np.flatnonzero(res.reachable)[:200]:
        q = serial_ik_one(d, p[i], rpy[i])
        assert not q.flags.writeable
        np.testing.assert_allclose(q, serial_ik(d, p[i], rpy[i]), atol=1e-12)
        fk = serial_fk(d, q)
        np.testing.assert_allclose(fk.position_m, p[i], atol=1e-12)
        np.testing.assert_allclose(fk.rpy_rad, rpy[i], atol=1e-9)
        hits += 1
    assert hits == 200
    for i in np.flatnonzero(~res.reachable)[:50]:
        with pytest.raises(UnreachableTarget) as one:
            serial_ik_one(d, p[i], rpy[i])
        with pytest.raises(UnreachableTarget) as ref:
            serial_ik(d, p[i], rpy[i])
        assert str(one.value) == str(ref.value)
    with pytest.raises(InvalidInput, match="one target"):
        serial_ik_one(d, p[:2], rpy[:2])
