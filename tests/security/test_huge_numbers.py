"""Item 6 of issue 21: a JSON (or TOML) integer like 10**400 in any number field is a 422 naming the field.

``float(10**400)`` raises OverflowError; before the fix every number field of the API answered 500
(the error body's echo of the input overflowed, or a parser called ``float`` on it).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from decart_kin.design import default_design, dumps
from decart_kin.errors import InvalidDesign, InvalidInput

BIG = "1" + "0" * 400  # 10**400: valid JSON and TOML, larger than any float

ROUTES = [  # (method, path, body with the huge number at @, the field the answer must name)
    ("post", "/api/ik", '{"x": @}', "x"),
    ("post", "/api/ik", '{"height": 0.6, "roll": -@}', "roll"),
    ("post", "/api/fk", '{"joints": {"leg_pitch": @}}', "joints.leg_pitch"),
    ("post", "/api/rods", '{"leg_length": @}', "leg_length"),
    ("post", "/api/rods", '{"ankle_pitch": @}', "ankle_pitch"),
    ("put", "/api/design", '{"values": {"thigh_length": @}}', "values.thigh_length"),
    ("post", "/api/urdf", '{"values": {"rods.lever_radius": @}}', "values.rods.lever_radius"),
    ("post", "/api/fast", '{"params": {"foot_kp": @}}', "foot_kp"),
    ("post", "/api/fast", '{"params": {"sim_substeps": @}}', "sim_substeps"),
]


@pytest.mark.parametrize(("method", "path", "body", "field"), ROUTES, ids=[f"{r[1]}:{r[3]}" for r in ROUTES])
def test_huge_integer_is_422_naming_the_field(client, method, path, body, field):
    body = body.replace("@", BIG)
    r = getattr(client, method)(path, content=body, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text[:300]
    j = r.json()
    assert field in j["message"], j["message"]
    assert j.get("field") in (field, None) or field.endswith(j["field"])
    assert BIG not in r.text  # the 401-digit input is not echoed back


def _toml_with(key: str, literal: str) -> str:
    lines = dumps(default_design()).splitlines()
    out = [f"{key} = {literal}" if ln.split(" = ")[0] == key else ln for ln in lines]
    assert out != lines
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("key", ["thigh_length", "lever_radius", "effort"])
def test_huge_integer_in_a_posted_design_file_is_422(client, key):
    text = _toml_with(key, BIG)
    r = client.put("/api/design", json={"toml": text})
    assert r.status_code == 422, r.text[:300]
    assert key in r.json()["message"]


def test_library_parsers_refuse_huge_integers_by_name():
    from decart_kin.design import loads
    from decart_kin.fast import FastParams

    with pytest.raises(InvalidDesign, match="thigh_length"):
        default_design().with_values({"thigh_length": 10**400})  # the design tab's path
    with pytest.raises(InvalidDesign, match="lever_radius"):
        loads(_toml_with("lever_radius", BIG))
    with pytest.raises(InvalidInput, match="foot_kp"):
        FastParams.from_mapping({"foot_kp": 10**400})
    with pytest.raises(InvalidInput, match="sim_substeps"):
        FastParams.from_mapping({"sim_substeps": 10**400})
    # more digits than Python turns into an int (4300): refused as a design file, not a ValueError
    with pytest.raises(InvalidDesign, match="<file>"):
        loads(_toml_with("thigh_length", "1" + "0" * 5000))


def test_huge_integer_in_a_design_file_given_to_the_cli(tmp_path: Path, capsys):
    from decart_kin.cli import main

    f = tmp_path / "big.toml"
    f.write_text(_toml_with("thigh_length", BIG))
    assert main(["urdf", "--design", str(f)]) == 2
    err = capsys.readouterr().err
    assert "thigh_length" in err
