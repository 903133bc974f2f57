"""``decart biped``: the MJCF / URDF files it writes load as the library's biped, bad input exits 2 with one line."""

from __future__ import annotations

import json

import mujoco
import pinocchio as pin
import pytest

from decart_kin import cli
from decart_kin.biped import BipedOptions, biped_mjcf_bytes, biped_urdf_bytes
from decart_kin.commands import biped as biped_cmd
from decart_kin.urdf import design_from_urdf


def _run(argv: list[str]) -> int:
    extra = {} if "biped" in cli.COMMANDS else {"biped": biped_cmd.register}
    return cli.main(argv, extra=extra)


def test_mjcf_to_a_file_is_the_librarys_plant(tmp_path, design):
    out = tmp_path / "biped.xml"
    assert _run(["biped", "-o", str(out)]) == 0
    data = out.read_bytes()
    assert data == biped_mjcf_bytes(design, "decart", BipedOptions())
    m = mujoco.MjModel.from_xml_string(data.decode())
    assert m.nu == 12 and m.neq == 24 and m.joint(0).name == "root"
    assert design_from_urdf(data) == design  # the design comment reads back


def test_urdf_serial_torso_mass_and_set(tmp_path, design):
    out = tmp_path / "b.urdf"
    assert (
        _run(
            [
                "biped",
                "--format",
                "urdf",
                "--serial",
                "--torso-mass",
                "16",
                "--set",
                "thigh_length=0.31",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    changed = design.with_values({"thigh_length": 0.31})
    assert out.read_bytes() == biped_urdf_bytes(changed, "serial", BipedOptions(torso_mass_kg=16.0))
    model = pin.buildModelFromXML(out.read_text(), pin.JointModelFreeFlyer(), mimic=True)
    total = sum(i.mass for i in model.inertias)
    assert total == pytest.approx(2 * changed.leg_mass_kg + 16.0 + 2 * BipedOptions().arm_mass_kg, abs=1e-9)


def test_info_json(capsys, design):
    assert _run(["biped", "--info", "--hip-width", "0.22"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["hip_width_m"] == 0.22 and info["total_mass_kg"] == pytest.approx(34.958, abs=1e-6)
    assert info["standing_problems"] == [] and info["plant"]["equalities"] == 24


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (["--torso-mass", "-3"], "torso_mass_kg"),
        (["--torso-mass", "nan"], "--torso-mass"),
        (["--hip-width", "2"], "hip_width_m"),
        (["--friction", "0"], "friction"),
        (["--set", "thigh_length=9"], "thigh_length"),
        (["--format", "sdf"], "--format"),
    ],
)
def test_bad_input_exits_2_naming_the_value(capsys, argv, word):
    with pytest.raises(SystemExit) as e:
        code = _run(["biped", *argv])
        raise SystemExit(code)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert word in err and "Traceback" not in err
