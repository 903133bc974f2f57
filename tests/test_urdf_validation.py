"""Untrusted URDF content (issue 10 item 9): ``decart convert-serial`` refuses unusable files, naming the problem.

Each hostile file is built here from the generated URDF of the default design. Before the checks a
joint loop made the conversion loop forever, NaN/inf inertias and non-positive masses were copied into
the output, duplicate names collapsed silently and a ``foo = 1`` design comment gave a traceback.
"""

from __future__ import annotations

import re

import pytest

from decart_kin.cli import main
from decart_kin.design import default_design
from decart_kin.errors import InvalidInput
from decart_kin.models import design_urdf_bytes
from decart_kin.urdf import parse_urdf, to_serial, urdf_model_problems, validate_urdf_model


def _src() -> str:
    return design_urdf_bytes(default_design()).decode()


def _loop(s: str) -> str:
    joint = '<joint name="loop_joint" type="fixed"><parent link="foot"/><child link="hip_mount"/></joint>'
    return s.replace("</robot>", joint + "\n</robot>")


def _second_parent(s: str) -> str:
    joint = '<joint name="extra_joint" type="fixed"><parent link="hip_mount"/><child link="shin"/></joint>'
    return s.replace("</robot>", joint + "\n</robot>")


def _nan_inertia(s: str) -> str:
    head, sep, tail = s.partition('<link name="thigh">')
    return head + sep + re.sub(r'ixx="[^"]*"', 'ixx="nan"', tail, count=1)


def _inf_mass(s: str) -> str:
    return re.sub(r'<mass value="[^"]*"', '<mass value="inf"', s, count=1)


def _thigh_mass(s: str, value: str) -> str:
    """The thigh's mass set to ``value`` (the thigh has a real inertia; frame links may have mass 0)."""
    head, sep, tail = s.partition('<link name="thigh">')
    return head + sep + re.sub(r'<mass value="[^"]*"', f'<mass value="{value}"', tail, count=1)


def _zero_mass(s: str) -> str:
    return _thigh_mass(s, "0")


def _negative_mass(s: str) -> str:
    return _thigh_mass(s, "-2.5")


def _duplicate_link(s: str) -> str:
    m = re.search(r'<link name="thigh">.*?</link>', s, re.S)
    assert m is not None
    return s.replace("</robot>", m.group(0) + "\n</robot>")


def _duplicate_joint(s: str) -> str:
    m = re.search(r'<joint name="sole_joint".*?</joint>', s, re.S)
    assert m is not None
    return s.replace("</robot>", m.group(0).replace('child link="sole"', 'child link="ankle"') + "\n</robot>")


def _foo_comment(s: str) -> str:
    return s.replace("<!-- decart-design\n", "<!-- decart-design\nfoo = 1\n", 1)


CASES = [
    (_loop, r"joints .*'loop_joint'.* form a loop through links .*'hip_mount'"),
    (_second_parent, r"joint 'extra_joint': link 'shin' already hangs from joint 'knee_lower'"),
    (_nan_inertia, r"link 'thigh': its inertia has non-finite entries"),
    (_inf_mass, r"link '\w+': mass inf is not a finite number"),
    (_zero_mass, r"link 'thigh': mass 0.0 kg must be positive"),
    (_negative_mass, r"link 'thigh': mass -2.5 kg must be positive"),
    (_duplicate_link, r"link 'thigh': the name is used twice"),
    (_duplicate_joint, r"joint 'sole_joint': the name is used twice"),
    (_foo_comment, r"decart-design comment.*foo: a top-level value must be a table"),
]


@pytest.mark.parametrize(("edit", "message"), CASES, ids=[c[0].__name__.strip("_") for c in CASES])
def test_convert_serial_refuses_with_status_2_naming_the_problem(tmp_path, capsys, edit, message):
    path = tmp_path / "hostile.urdf"
    path.write_text(edit(_src()))
    out = tmp_path / "out.urdf"
    assert main(["convert-serial", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("decart convert-serial: error: ") and "Traceback" not in err
    assert re.search(message, err), err
    assert not out.exists()  # nothing half-written


def test_the_generated_urdf_has_no_problem_and_still_converts(tmp_path, capsys):
    urdf = parse_urdf(design_urdf_bytes(default_design()))
    assert urdf_model_problems(urdf) == []
    path = tmp_path / "leg.urdf"
    path.write_bytes(design_urdf_bytes(default_design()))
    assert main(["convert-serial", str(path), "-o", str(tmp_path / "s.urdf")]) == 0


def test_validate_urdf_model_lists_every_problem_and_to_serial_calls_it():
    urdf = parse_urdf(_negative_mass(_nan_inertia(_src())))
    problems = urdf_model_problems(urdf)
    assert len(problems) == 2 and any("must be positive" in p for p in problems)
    with pytest.raises(InvalidInput, match="2 problem"):
        validate_urdf_model(urdf, "upload")
    with pytest.raises(InvalidInput, match="must be positive"):
        to_serial(urdf)
    assert urdf_model_problems(parse_urdf(_zero_mass(_src())), positive_masses=False) == []
