"""The reachable foot region agrees with the IK on a sample, and takes the ankle ranges into account."""

from __future__ import annotations

import numpy as np
import pytest

from decart_kin.design import default_design
from decart_kin.errors import InvalidInput
from decart_kin.kinematics import forward_kinematics, inverse_kinematics
from decart_kin.reachable import reachable_region
from decart_kin.serial import serial_fk, serial_ik_reachable

D = default_design()
STEP = 0.04  # coarse: fast, and the claim does not depend on the step


def _sample(region, rng, n: int) -> np.ndarray:
    """Points near reachable nodes (half) and anywhere in the grid (half)."""
    near = region.points_m[rng.integers(0, len(region.points_m), n // 2)] + rng.uniform(-1, 1, (n // 2, 3)) * STEP
    span = region.step_m * (np.array(region.mask.shape) - 1)
    anywhere = region.origin_m + rng.uniform(0, 1, (n - n // 2, 3)) * span
    return np.vstack([near, anywhere])


@pytest.mark.parametrize("leg", ["decart", "serial"])
def test_region_contains_every_target_the_ik_reaches_and_none_it_refuses(leg):
    rng = np.random.default_rng(3)
    rpy = np.array([0.0, 0.0, 0.0])
    region = reachable_region(D, leg=leg, rpy_rad=rpy, step_m=STEP)
    p = _sample(region, rng, 3000)
    if leg == "decart":
        ik = inverse_kinematics(D, p, np.broadcast_to(rpy, p.shape), on_unreachable="mask")
        q, ok = np.asarray(ik.q), np.asarray(ik.reachable)
        fk = forward_kinematics(D, q)
    else:
        q, ok = serial_ik_reachable(D, p, np.broadcast_to(rpy, p.shape))
        fk = serial_fk(D, q)
    # the IK's "reachable" is real: FK of its answer is the target, flat foot
    assert ok.sum() > 600
    np.testing.assert_allclose(fk.position_m[ok], p[ok], atol=1e-9)
    np.testing.assert_allclose(fk.rpy_rad[ok], 0.0, atol=1e-9)
    decided = region.decided(p)
    assert decided.mean() > 0.75  # most of the sample is away from the boundary cells
    assert ok[decided].any() and (~ok[decided]).any()
    inside = region.contains(p)
    wrong = inside != ok
    # away from the boundary cells the grid and the IK agree; the only exceptions allowed are slivers of the
    # region thinner than a grid step (seen for DecARt-S with the foot far behind, ankle pitch at its limit)
    assert (wrong & decided).sum() <= 0.002 * decided.sum()
    # and every disagreement, decided or not, has a grid node with the IK's answer within two steps
    for i in np.flatnonzero(wrong):
        k = np.rint((p[i] - region.origin_m) / region.step_m).astype(int)
        lo, hi = np.maximum(k - 2, 0), np.minimum(k + 3, region.mask.shape)
        block = region.mask[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
        assert (block == ok[i]).any(), f"target {p[i]} (IK: {ok[i]}) is far from any grid node that agrees"
    if leg == "decart":
        assert not (wrong & decided).any()


def test_ankle_ranges_shape_the_region():
    """Narrowing the ankle-pitch range removes targets the full range reaches: the ankle limits are applied."""
    narrow = D.with_values({"ankle_pitch.lower": -0.6})
    full = reachable_region(D, step_m=STEP).mask
    cut = reachable_region(narrow, step_m=STEP).mask
    assert not np.any(cut & ~full)
    assert (full & ~cut).sum() > 50
    # every node lost needs an ankle pitch below the new lower limit at the flat foot
    region = reachable_region(narrow, step_m=STEP)
    lost = region.node_positions(np.argwhere(full & ~cut))
    q = np.asarray(inverse_kinematics(D, lost, on_unreachable="mask", clip=False).q)
    assert np.all(q[:, 5] < -0.6 + 1e-9)


def test_region_boundary_and_volume_are_consistent():
    region = reachable_region(D, step_m=STEP)
    b = region.boundary_m
    assert 0 < len(b) < len(region.points_m)
    assert region.contains(b).all()
    assert region.volume_m3 == pytest.approx(region.mask.sum() * STEP**3)


def test_bad_inputs():
    with pytest.raises(InvalidInput, match="step_m"):
        reachable_region(D, step_m=0.0001)
    with pytest.raises(InvalidInput, match="leg"):
        reachable_region(D, leg="g1")  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match="rpy_rad"):
        reachable_region(D, rpy_rad=(0.0, float("nan"), 0.0))
