"""Items 13 and 14 of issue 21: ``--design FILE`` on every command goes through the API's checked loader.

A bad file gives exit status 2 and exactly one line on stderr (no traceback, no list of characters),
and ``decart export --design X.urdf`` checks the whole file: an exported URDF whose body was edited
(negative mass, NaN inertia, a duplicate joint, a loop), one with a DTD (XXE, entity bomb) and an
oversized one are refused, and no output file is written. Every hostile file is built here.
"""

from __future__ import annotations

import os
import pickle
import re
from pathlib import Path

import pytest

from decart_kin.cli import main
from decart_kin.design import default_design, dumps
from decart_kin.errors import InvalidDesign
from decart_kin.models import design_urdf_bytes

#: Every command with --design, with the arguments it needs to reach the design (nothing heavy runs:
#: the design is loaded before any computation).
COMMANDS = {
    "urdf": ["urdf"],
    "ik": ["ik", "--x", "0", "--y", "0", "--height", "0.6"],
    "rods": ["rods", "--leg-length-angle", "-0.5", "--ankle-roll", "0", "--ankle-pitch", "0"],
    "fast": ["fast", "--json"],
    "export": ["export"],
    "study": ["study", "--vary", "thigh_length=0.25:0.3:2", "--jobs", "1"],
    "optimize": ["optimize", "--space", "thigh_length=0.25:0.3", "--trials", "1", "--jobs", "1"],
}


def _default_toml() -> str:
    return dumps(default_design())


def _hostile_designs(tmp: Path) -> dict[str, Path]:
    text = _default_toml()
    files = {
        # a top-level value that is not a table (the API refuses it; `rods` used to accept it)
        "top-level-scalar": ("toml", "foo = 1\n" + text),
        "not-utf8": ("toml", text.encode().replace(b'name = "', b'name = "\xff\xfe', 1)),
        "nul-in-name": ("toml", text.replace('name = "', 'name = "a\\u0000', 1)),
        "not-toml": ("toml", "this is [not toml\n"),
        "urdf-malformed-comment": ("urdf", '<?xml version="1.0"?>\n<robot name="x"><!-- decart-design\nname = [\n'
                                           "--><link name=\"a\"/></robot>\n"),
        "urdf-no-comment": ("urdf", '<robot name="x"><link name="a"/></robot>'),
    }
    out = {}
    for name, (ext, content) in files.items():
        p = tmp / f"{name}.{ext}"
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8")
        out[name] = p
    d = tmp / "a-directory.toml"
    d.mkdir()
    out["a-directory"] = d
    return out


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    rc = main(argv)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def _assert_one_line_refusal(rc: int, err: str, command: str, source: Path) -> None:
    assert rc == 2, err
    lines = err.strip("\n").split("\n")
    assert len(lines) == 1, err[:2000]
    assert lines[0].startswith(f"decart {command}: error: "), lines[0]
    assert str(source) in lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_command_refuses_a_bad_design_file_in_one_line(command, tmp_path: Path, capsys):
    files = _hostile_designs(tmp_path)
    for name, path in files.items():
        argv = [*COMMANDS[command], "--design", str(path)]
        if command in ("study", "optimize"):
            argv += ["-o", str(tmp_path / f"out-{name}")]
        rc, _, err = _run(argv, capsys)
        _assert_one_line_refusal(rc, err, command, path)
        if command in ("study", "optimize"):
            assert not (tmp_path / f"out-{name}").exists()  # refused before anything was created


def test_every_problem_of_a_design_file_is_on_the_one_line(tmp_path: Path, capsys):
    f = tmp_path / "two.toml"
    f.write_text(_default_toml().replace("thigh_length = ", "thigh_length = -", 1)
                 .replace("shin_mass = ", "shin_mass = -", 1))
    rc, _, err = _run(["urdf", "--design", str(f)], capsys)
    _assert_one_line_refusal(rc, err, "urdf", f)
    assert "thigh_length" in err and "shin_mass" in err


def test_an_invalid_design_crossing_a_process_keeps_its_problems():
    # a worker's InvalidDesign is pickled: unpickling re-ran __init__ with the message as the problems, so
    # its text (what the CLI printed for study/optimize) listed one "problem" per character
    sent = InvalidDesign(["name: bad", "thigh_length: bad"], "f.toml")
    exc = pickle.loads(pickle.dumps(sent))
    assert (exc.problems, exc.source) == (["name: bad", "thigh_length: bad"], "f.toml")
    assert str(exc) == str(sent)


# -- item 14: decart export --design X.urdf checks the whole file ------------------------------------------


def _urdf() -> str:
    return design_urdf_bytes(default_design()).decode("utf-8")


def _edited_urdfs() -> dict[str, bytes]:
    u = _urdf()
    first_joint = re.search(r"<joint .*?</joint>", u, re.S)
    assert first_joint is not None
    root = re.search(r'<link name="([^"]+)"', u)
    leaf = re.findall(r'<child link="([^"]+)"', u)
    assert root is not None and leaf
    loop = (f'<joint name="loop" type="fixed"><parent link="{leaf[-1]}"/><child link="{root.group(1)}"/>'
            "</joint></robot>")
    decl_end = u.index("?>") + 2 if u.startswith("<?xml") else 0
    xxe = (u[:decl_end] + '\n<!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/hostname">]>' + u[decl_end:]
           ).replace("</robot>", "<link name=\"&x;\"/></robot>")
    lol = "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10 if i else "lol"}">' for i in range(10))
    bomb = (u[:decl_end] + f"\n<!DOCTYPE robot [{lol}]>" + u[decl_end:]).replace("</robot>", "<link name=\"&l9;\"/>"
                                                                                     "</robot>")
    cases = {
        "negative-mass": re.sub(r'<mass value="[^"]+"', '<mass value="-1.0"', u, count=1),
        "nan-inertia": re.sub(r'ixx="[^"]+"', 'ixx="nan"', u, count=1),
        "duplicate-joint": u.replace(first_joint.group(0), first_joint.group(0) * 2, 1),
        "loop": u.replace("</robot>", loop),
        "xxe": xxe,
        "entity-bomb": bomb,
        "dtd-only": u[:decl_end] + "\n<!DOCTYPE robot>" + u[decl_end:],
    }
    out = {k: v.encode("utf-8") for k, v in cases.items()}
    for k, v in out.items():
        assert v != u.encode(), k
    return out


def test_export_refuses_every_edited_or_hostile_urdf(tmp_path: Path, capsys):
    for name, data in _edited_urdfs().items():
        f = tmp_path / f"{name}.urdf"
        f.write_bytes(data)
        out = tmp_path / f"{name}-out.urdf"
        rc, stdout, err = _run(["export", "--design", str(f), "-o", str(out)], capsys)
        _assert_one_line_refusal(rc, err, "export", f)
        assert not out.exists(), name
        assert stdout == ""


def test_export_refuses_a_50_mb_urdf_without_reading_it(tmp_path: Path, capsys):
    f = tmp_path / "huge.urdf"
    with open(f, "wb") as fh:
        fh.write(design_urdf_bytes(default_design()))
        fh.truncate(50 * 2**20)  # a sparse tail of NULs: 50 MB on paper
    rc, _, err = _run(["export", "--design", str(f), "-o", str(tmp_path / "o.urdf")], capsys)
    _assert_one_line_refusal(rc, err, "export", f)
    assert "bytes" in err


def test_export_refuses_an_edited_mjcf_and_reloads_unedited_exports(tmp_path: Path, capsys):
    for fmt, ext in (("urdf", "urdf"), ("mjcf", "xml")):
        for serial in ([], ["--serial"]):
            f = tmp_path / f"leg{''.join(serial)}.{ext}"
            rc, _, err = _run(["export", "--format", fmt, *serial, "-o", str(f)], capsys)
            assert rc == 0, err
            again = tmp_path / f"again-{f.name}"
            rc, _, err = _run(["export", "--design", str(f), "--format", fmt, *serial, "-o", str(again)], capsys)
            assert rc == 0, err
            assert again.read_bytes() == f.read_bytes()
    mj = (tmp_path / "leg.xml").read_text()
    edited = re.sub(r'mass="([0-9.]+)"', lambda m: f'mass="{float(m.group(1)) + 1.0:g}"', mj, count=1)
    assert edited != mj
    f = tmp_path / "edited.xml"
    f.write_text(edited)
    rc, _, err = _run(["export", "--design", str(f), "-o", str(tmp_path / "o.urdf")], capsys)
    _assert_one_line_refusal(rc, err, "export", f)
    assert "differ" in err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_as_design_file_is_refused_not_waited_on(tmp_path: Path, capsys):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    rc, _, err = _run(["urdf", "--design", str(fifo)], capsys)
    _assert_one_line_refusal(rc, err, "urdf", fifo)


def test_an_unwritable_output_file_is_one_line(tmp_path: Path, capsys):
    target = tmp_path / "no-such-dir" / "leg.urdf"
    for command in ("urdf", "export"):
        rc, _, err = _run([command, "-o", str(target)], capsys)
        _assert_one_line_refusal(rc, err, command, target)
