"""``decart walk``: bad input exits 2 with one line naming the value and its range (no simulation needed).

The end-to-end runs (a short walk, a short search) are at the bottom and skip until the simulation
(decart_kin.walk._simulate) exists.
"""

from __future__ import annotations

import importlib.util
import json

import pytest

from decart_kin.cli import main
from decart_kin.errors import InvalidInput
from decart_kin.walk.options import walk_plan

BAD = [
    (["--speed", "-1"], "--speed -1: out of range; expected 0 to 3 m/s"),
    (["--speed", "nan"], "--speed nan: out of range; expected 0 to 3 m/s"),
    (["--speed", "inf"], "--speed inf: out of range; expected 0 to 3 m/s"),
    (["--speed", "fast"], "--speed 'fast': not a number; expected 0 to 3 m/s"),
    (["--duration", "0"], "--duration 0: out of range; expected 0.1 to 120 s"),
    (["--push", "50@2:up"], "direction 'up'; expected sagittal or lateral"),
    (["--push", "50"], "expected N@T[:sagittal|lateral]"),
    (["--push", "nan@2"], "--push force nan: out of range; expected -2000 to 2000 N"),
    (["--push", "10@20"], "push time: 20 s is after the end of the run; expected 0 to 10 s"),
    (["--push-s", "5"], "--push-s 5: out of range; expected 0.001 to 2 s"),
    (["--terrain", "rough:1"], "terrain height: 1.0 is out of range; expected 0 to 0.1 m"),
    (["--terrain", "rough:nan"], "terrain height: nan is out of range; expected 0 to 0.1 m"),
    (["--terrain", "bumpy"], "terrain: 'bumpy'; expected 'flat' or 'rough:H'"),
    (["--seed", "-3"], "--seed -3: out of range; expected an integer 0 to 4294967295"),
    (["--seed", "1.5"], "--seed '1.5': not an integer"),
    (["--robot", "g2"], "--robot 'g2'; expected one of decart, decart_s, g1"),
    (["--serial", "--robot", "g1"], "--serial is DecARt-S"),
    (["--robot", "g1", "--design", "x.toml"], "--design applies to DecARt and DecARt-S"),
    (["--find", "max-height"], "--find 'max-height'; expected one of max-speed, max-push"),
    (["--find", "max-push", "--direction", "up"], "--direction 'up'; expected one of sagittal, lateral"),
    (["--find", "max-speed", "--speed", "1"], "--speed applies to --find max-push or one run"),
    (["--find", "max-speed", "--direction", "lateral"], "--direction applies to --find max-push or one run"),
    (["--find", "max-push", "--push", "5@1"], "--push applies to one run"),
    (["--find", "max-push", "--record", "a.npz"], "--record applies to one run"),
    (["--find", "max-push", "--duration", "2"], "--duration 2: a push trial must outlast its push"),
    (["--find", "max-speed", "--workers", "0"], "--workers 0: out of range; expected an integer 1 to 64"),
    (["--find", "max-speed", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "exclude each other"),
    (["--workers", "2"], "--workers applies to --find only"),
    (["--direction", "lateral"], "--direction applies to --find max-push only"),
    (["--record", "run.txt"], "--record 'run.txt': expected a file name ending in .npz"),
    (["--speed"], "argument --speed: expected one argument"),
]


@pytest.mark.parametrize("argv, words", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_exits_2_with_one_line(argv: list[str], words: str, capsys: pytest.CaptureFixture) -> None:
    """Every bad option: status 2, nothing on stdout, exactly one stderr line naming the value (and range)."""
    try:
        code = main(["walk", *argv])
    except SystemExit as exc:  # argparse's own errors (a missing value)
        code = exc.code
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("decart walk: error: ")
    assert words in lines[0]


def test_the_plan_of_a_run_and_of_a_search() -> None:
    """The options reach the run's configuration and the search's spec unchanged (the API takes the same)."""
    plan = walk_plan({"speed": "0.8", "duration": "4", "seed": "3", "push": ["95@2:lateral", "-20@3"],
                      "push_s": "0.1", "terrain": "rough:0.05", "serial": True})
    assert plan.ref.name == "decart_s" and plan.spec is None
    c = plan.config
    assert c is not None
    assert (c.speed_mps, c.duration_s, c.seed, str(c.terrain)) == (0.8, 4.0, 3, "rough:0.05")
    assert [(p.force_n, p.at_s, p.direction, p.duration_s) for p in c.pushes] == [
        (95.0, 2.0, "lateral", 0.1), (-20.0, 3.0, "sagittal", 0.1)]
    s = walk_plan({"find": "max-push", "direction": "lateral", "speed": 0.4, "robot": "g1"}).spec
    assert s is not None and (s.kind, s.direction, s.speed_mps, s.length_s) == ("max-push", "lateral", 0.4, 10.0)
    s = walk_plan({"find": "max-speed", "terrain": "rough:0.05", "duration": 6}).spec
    assert s is not None and s.length_s == 6.0 and str(s.terrain) == "rough:0.05"


@pytest.mark.parametrize("options, words", [
    ({"speed": True}, "--speed True: not a number"),
    ({"seed": 2**40}, "--seed 1099511627776: out of range"),
    ({"push": "5@1"}, "--push: expected a list"),
    ({"push": ["5@1"] * 33}, "at most 32"),
    ({"serial": "yes"}, "serial 'yes': expected true or false"),
    ({"bogus": 1}, "unknown option 'bogus'"),
    ({"terrain": 5}, "--terrain 5"),
])
def test_api_shaped_values_are_checked_too(options: dict, words: str) -> None:
    """JSON values (numbers, lists, booleans) go through the same checks as the CLI's text."""
    with pytest.raises(InvalidInput) as info:
        walk_plan(options)
    assert words in str(info.value)


def _simulate_exists() -> bool:
    return importlib.util.find_spec("decart_kin.walk._simulate") is not None


needs_sim = pytest.mark.skipif(not _simulate_exists(), reason="decart_kin.walk._simulate is not there yet")


@needs_sim
def test_a_short_walk_prints_the_issue_keys(capsys: pytest.CaptureFixture, tmp_path) -> None:
    """A 1 s run: exit 0, the JSON keys of the issue, and a record file that reads back with seed and timestep."""
    from decart_kin.walk.record import read_record

    path = tmp_path / "run.npz"
    code = main(["walk", "--speed", "0.3", "--duration", "1", "--seed", "4", "--json", "--record", str(path)])
    out = capsys.readouterr().out
    assert code == 0
    js = json.loads(out)
    for key in ("walked", "fell_at_s", "distance_m", "mean_speed_mps", "steps", "peak_torque_ratio",
                "max_loop_residual_m", "real_time_factor"):
        assert key in js
    assert js["seed"] == 4 and js["timestep_s"] > 0
    rec = read_record(path)
    assert rec.seed == 4 and rec.timestep_s == js["timestep_s"] and rec.robot == "decart"
    assert rec.meta["design"] and rec.meta["result"]["walked"] == js["walked"]
    assert "t" in rec.arrays and len(rec.arrays["t"]) > 10


def test_a_design_the_biped_cannot_stand_on_exits_2(tmp_path, capsys: pytest.CaptureFixture) -> None:
    """A leg-length motor of 2 N·m cannot hold the standing pose: exit 2, one line naming the motor and its effort."""
    from decart_kin.design import default_design, dumps

    path = tmp_path / "weak.toml"
    path.write_text(dumps(default_design().with_values({"leg_length_motor.effort": 2.0})))
    code = main(["walk", "--design", str(path), "--duration", "1"])
    _, err = capsys.readouterr()
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "DecARt cannot stand on this design" in lines[0] and "its effort is 2 N·m" in lines[0]


def test_an_unreachable_dask_scheduler_exits_2(capsys: pytest.CaptureFixture) -> None:
    """--scheduler naming no running scheduler: exit 2, one line naming the address."""
    code = main(["walk", "--find", "max-speed", "--scheduler", "tcp://127.0.0.1:9"])
    _, err = capsys.readouterr()
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "tcp://127.0.0.1:9" in lines[0], err
