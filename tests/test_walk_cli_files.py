"""The ground of ``decart walk --terrain`` (checked by MuJoCo's own ray casts) and the ``--record`` file round trip."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from decart_kin.errors import InvalidInput
from decart_kin.walk.config import Push, Terrain, WalkConfig, WalkResult
from decart_kin.walk.record import FORMAT, read_record, write_record
from decart_kin.walk.terrain import START_PATCH_M, add_ground, ground_height, rough_heights


def _compiled(terrain: Terrain, seed: int, friction: float = 0.9):
    spec = mujoco.MjSpec()
    geom = add_ground(spec, terrain, seed, friction=friction)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data, geom


def _ray_height(model, data, x: float, y: float) -> float:
    gid = np.zeros(1, np.int32)
    dist = mujoco.mj_ray(model, data, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, gid)
    assert dist >= 0, f"the ray at ({x}, {y}) hit nothing"
    return 1.0 - dist


def test_rough_ground_heights_are_what_mujoco_collides_with() -> None:
    """At grid nodes, MuJoCo's ray cast onto the height field gives the drawn heights (float32 storage: 1e-5 m)."""
    t = Terrain("rough", 0.05)
    model, data, _ = _compiled(t, seed=3)
    z, xs, ys = rough_heights(0.05, 3)
    rng = np.random.default_rng(0)
    for _ in range(40):
        i, j = int(rng.integers(len(ys))), int(rng.integers(len(xs)))
        assert _ray_height(model, data, xs[j], ys[i]) == pytest.approx(z[i, j], abs=1e-5)
    assert np.abs(z).max() <= 0.05 and np.abs(z).max() > 0.045
    assert model.geom_friction[0][0] == pytest.approx(0.9)


def test_the_start_is_level_and_the_field_is_seeded() -> None:
    """The patch around the start is at z = 0 for every seed; the same seed draws the same field, another seed not."""
    t = Terrain("rough", 0.08)
    for seed in (0, 1, 2**32 - 1):
        for x, y in ((0.0, 0.0), (START_PATCH_M, -START_PATCH_M), (-0.2, 0.4)):
            assert ground_height(t, seed, x, y) == 0.0
    a, b, c = (rough_heights(0.08, s)[0] for s in (5, 5, 6))
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_flat_ground_is_a_plane_at_zero() -> None:
    """flat: one plane geom; a ray anywhere finds z = 0."""
    model, data, _ = _compiled(Terrain(), seed=0)
    assert model.ngeom == 1 and model.geom_type[0] == mujoco.mjtGeom.mjGEOM_PLANE
    assert _ray_height(model, data, 12.3, -0.7) == pytest.approx(0.0, abs=1e-9)


def test_bad_ground_arguments_are_refused() -> None:
    """A friction out of range or a terrain of the wrong type names the value."""
    with pytest.raises(InvalidInput, match="ground friction: 5"):
        add_ground(mujoco.MjSpec(), Terrain(), 0, friction=5)
    with pytest.raises(InvalidInput, match="expected a Terrain"):
        add_ground(mujoco.MjSpec(), "flat", 0)  # type: ignore[arg-type]


def _result() -> WalkResult:
    t = np.linspace(0.0, 2.0, 61)
    return WalkResult(walked=True, fell_at_s=None, distance_m=1.0, mean_speed_mps=0.5, steps=4,
                      peak_torque_ratio={"left_leg_pitch_motor": 0.5}, max_loop_residual_m=1e-6,
                      real_time_factor=1.5, seed=9, timestep_s=0.001, control_hz=1000.0,
                      extra={"record": {"t": t, "torso_pos": np.stack([0.5 * t, 0 * t, 0.8 + 0 * t], axis=1)}})


def test_record_round_trip(tmp_path) -> None:
    """Written and read back: the arrays bit for bit, the seed, timestep, robot, design and result."""
    config = WalkConfig(speed_mps=0.5, duration_s=2.0, seed=9, pushes=(Push(50.0, 1.0, "lateral"),),
                        terrain=Terrain("rough", 0.05))
    res = _result()
    path = write_record(tmp_path / "run.npz", res, config, "decart", design_toml="name = 'x'\n", design_digest="abc")
    rec = read_record(path)
    assert rec.meta["format"] == FORMAT
    assert (rec.seed, rec.timestep_s, rec.robot) == (9, 0.001, "decart")
    assert rec.meta["design"] == "name = 'x'\n" and rec.meta["design_digest"] == "abc"
    assert rec.meta["config"]["terrain"] == "rough:0.05"
    assert rec.meta["config"]["pushes"] == [{"force_n": 50.0, "at_s": 1.0, "direction": "lateral", "duration_s": 0.2}]
    assert rec.meta["result"]["walked"] is True and "record" not in rec.meta["result"]
    for k, v in res.extra["record"].items():
        assert np.array_equal(rec.arrays[k], v)


def test_record_refuses_what_it_cannot_write_or_read(tmp_path) -> None:
    """No record kept, a wrong suffix, a foreign .npz, a file holding pickles: each refused, naming the problem."""
    config = WalkConfig(duration_s=2.0)
    bare = WalkResult(True, None, 0.0, 0.0, 0, {}, 0.0, 1.0)
    with pytest.raises(InvalidInput, match="kept no trajectory"):
        write_record(tmp_path / "a.npz", bare, config, "decart")
    with pytest.raises(InvalidInput, match="ending in .npz"):
        write_record(tmp_path / "a.txt", _result(), config, "decart")
    np.savez(tmp_path / "foreign.npz", x=np.zeros(3))
    with pytest.raises(InvalidInput, match="not a walk record"):
        read_record(tmp_path / "foreign.npz")
    np.savez(tmp_path / "pickled.npz", meta=np.array([{"a": 1}], dtype=object))
    with pytest.raises(InvalidInput, match="not a readable"):
        read_record(tmp_path / "pickled.npz")
    with pytest.raises(InvalidInput, match="cannot read it"):
        read_record(tmp_path / "missing.npz")
