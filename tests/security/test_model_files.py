"""Issue 21 items 1-3, 11, 12: no uploaded model crashes, exhausts or reads from the server; every number is checked.

Every hostile file is built here (:mod:`tests.security.hostile_models`) and sent the way a client sends it:
``POST /api/fast`` with a ``model``, and the FAST tab's "Add a robot" (its upload handler and its form).
"""

from __future__ import annotations

import os

import psutil
import pytest

from app import model_parse
from decart_kin.errors import InvalidModelFile
from decart_kin.model_prescan import MAX_CHAIN, MAX_DEPTH, MAX_ELEMENTS, prescan

from . import jobfns
from .hostile_models import (
    FILE_REFERENCES,
    mjcf_generator,
    mjcf_hfield,
    mjcf_nested,
    mjcf_replicated,
    mjcf_self_attach,
    mjcf_with,
    urdf_chain,
)
from .test_uploads import tab_and_app  # noqa: F401 - the fixture

MJCF_LEG = {"foot_frame": "foot", "hip_pitch_joint": "hip_pitch", "leg_joints": ["hip_pitch", "knee"],
            "knee_joint": "knee"}

#: (file name, text, words the refusal must contain): each shape that crashed or exhausted the server.
SHAPES = [
    ("chain.urdf", urdf_chain(3000), f"at most {MAX_CHAIN} links"),
    ("wide.urdf", urdf_chain(6000), f"at most {MAX_ELEMENTS} are read"),
    ("nest.xml", mjcf_nested(3000), f"at most {MAX_DEPTH} levels"),
    ("self.xml", mjcf_self_attach("self.xml"), "<model>"),
    ("rep.xml", mjcf_replicated(), "<replicate>"),
    ("comp.xml", mjcf_generator("composite"), "<composite>"),
    ("flex.xml", mjcf_generator("flexcomp"), "<flexcomp>"),
    ("hf.xml", mjcf_hfield(), "<hfield>"),
]


def _post(client, name: str, text: str, **leg):
    model = {"filename": name, "content": text, **(leg or {"foot_frame": "l1", "hip_pitch_joint": "j0",
                                                            "leg_joints": ["j0", "j1"]})}
    return client.post("/api/fast", json={"model": model, "params": {"resolution_s": 0.01}})


@pytest.mark.parametrize("name, text, words", SHAPES, ids=[s[0] for s in SHAPES])
def test_each_hostile_shape_is_422_naming_the_bound_and_the_server_lives(client, name, text, words):
    me = psutil.Process()
    before = me.memory_info().rss
    r = _post(client, name, text)
    grown = me.memory_info().rss - before
    assert r.status_code == 422, r.text[:300]
    assert words in r.json()["message"], r.json()["message"]
    assert client.get("/api/health").status_code == 200
    assert grown < 100 * 2**20, f"the server grew by {grown / 2**20:.0f} MB on {name}"


@pytest.mark.parametrize("name, text, words", SHAPES[:4], ids=[s[0] for s in SHAPES[:4]])
def test_add_a_robot_refuses_each_shape_in_the_tab(tab_and_app, name, text, words):  # noqa: F811
    from app.scene.fast.robot import FieldRefused, parse_form

    tab, client = tab_and_app
    robot = tab.panels.fast.robot
    assert not robot.accept_file(name, text.encode())
    assert "Refused" in robot.message.content and words in robot.message.content, robot.message.content
    with pytest.raises(FieldRefused, match="file"):
        parse_form(name, text, "l1", "j0", "j0, j1", "", "")
    assert client.get("/api/health").status_code == 200


def test_the_bounds_leave_the_peer_sized_models_alone():
    """A chain and a nesting just inside the bounds pass the pre-scan (the bound is the stated one)."""
    assert prescan(urdf_chain(MAX_CHAIN).encode(), "ok.urdf").chain == MAX_CHAIN
    with pytest.raises(InvalidModelFile, match=f"at most {MAX_CHAIN} links"):
        prescan(urdf_chain(MAX_CHAIN + 1).encode(), "long.urdf")
    prescan(mjcf_nested(MAX_DEPTH - 3).encode(), "ok.xml")
    with pytest.raises(InvalidModelFile, match=f"at most {MAX_DEPTH} levels"):
        prescan(mjcf_nested(MAX_DEPTH).encode(), "deep.xml")


# -- item 3: no file reference, and no word about whether a path exists --------------------------------------
@pytest.mark.parametrize("kind", sorted(FILE_REFERENCES))
def test_an_uploaded_mjcf_references_no_file_and_never_tells_whether_it_exists(client, tmp_path, kind):
    secret = tmp_path / "secret.xml"
    secret.write_text(mjcf_with(""))  # a readable, valid model: what an attacker hopes to attach
    answers = []
    for path in (str(secret), str(tmp_path / "missing.xml"), "secret.xml", "/etc"):
        text = mjcf_with(FILE_REFERENCES[kind].format(path=path))
        r = _post(client, "leg.xml", text, **MJCF_LEG)
        assert r.status_code == 422, r.text[:300]
        body = r.json()["message"]
        assert path not in body and "exist" not in body and "secret" not in body, body
        answers.append(body)
    assert len(set(answers)) == 1, answers  # the same answer whether the path exists or not


def test_a_reference_free_mjcf_leg_is_measured(client):
    r = _post(client, "leg.xml", mjcf_with(""), **MJCF_LEG)
    assert r.status_code == 202, r.text[:300]
    snap = client.app.state.explorer.jobs.wait(r.json()["id"], timeout_s=120)
    assert snap["status"] == "done", snap
    assert snap["result"].result.fast_s > 0


# -- items 1-2: the checks run in a capped process of their own ---------------------------------------------
def test_model_checks_run_in_another_process():
    assert model_parse.run_isolated(jobfns.pid) != os.getpid()


def test_a_reader_crash_is_a_refusal_and_the_server_lives():
    with pytest.raises(InvalidModelFile, match="crashed.*SIGSEGV"):
        model_parse.run_isolated(jobfns.crash, source="m.xml")
    assert model_parse.run_isolated(jobfns.pid) > 0  # the next check runs as usual


def test_a_model_check_has_a_memory_cap():
    with pytest.raises(InvalidModelFile, match=f"more than {model_parse.PARSE_MEMORY_BYTES / 2**30:g} GiB"):
        model_parse.run_isolated(jobfns.hog, 1.5 * model_parse.PARSE_MEMORY_BYTES / 2**30)
    assert model_parse.run_isolated(jobfns.hog, 0.05) > 0  # a modest model check is left alone


def test_a_model_check_has_cpu_and_wall_clock_caps(monkeypatch):
    monkeypatch.setattr(model_parse, "PARSE_CPU_S", 1)
    with pytest.raises(InvalidModelFile, match="more than 1 s of CPU"):
        model_parse.run_isolated(jobfns.spin)
    monkeypatch.setattr(model_parse, "PARSE_CPU_S", 60)
    monkeypatch.setattr(model_parse, "PARSE_WALL_S", 1.0)
    with pytest.raises(InvalidModelFile, match="longer than 1 s"):
        model_parse.run_isolated(jobfns.nap, 30.0)


# -- items 11-12: every number of every element is checked; the valid MJCF forms are accepted -----------------
URDF_NUMBERS = [
    ('<inertial><origin xyz="0 0 -0.2"/>', '<inertial><origin xyz="nan 0 -0.2"/>',
     "link 'thigh' has inertial origin xyz"),
    ('<mass value="2"/>', '<mass value="inf"/>', "link 'thigh' has mass value"),
    ('izz="0.002"', 'izz="1e999"', "link 'thigh' has inertia izz"),
    ('<axis xyz="0 1 0"/>', '<axis xyz="0 NaN 0"/>', "joint 'hip_pitch' has axis xyz"),
    ('effort="50"', 'effort="-inf"', "joint 'hip_pitch' has limit effort"),
    ('<origin xyz="0 0 -0.4"/>', '<origin xyz="0 0 -0.4" rpy="0 nan 0"/>', "joint 'knee' has origin rpy"),
]


def _two_link_urdf() -> str:
    return ('<robot name="leg"><link name="base"/>'
            '<link name="thigh"><inertial><origin xyz="0 0 -0.2"/><mass value="2"/>'
            '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.002"/></inertial></link>'
            '<link name="shin"><inertial><origin xyz="0 0 -0.2"/><mass value="1"/>'
            '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial></link>'
            '<link name="foot"/>'
            '<joint name="hip_pitch" type="revolute"><parent link="base"/><child link="thigh"/>'
            '<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="50" velocity="10"/></joint>'
            '<joint name="knee" type="revolute"><parent link="thigh"/><child link="shin"/><origin xyz="0 0 -0.4"/>'
            '<axis xyz="0 1 0"/><limit lower="-2" upper="0" effort="50" velocity="10"/></joint>'
            '<joint name="ankle" type="fixed"><parent link="shin"/><child link="foot"/><origin xyz="0 0 -0.4"/>'
            '</joint></robot>')


@pytest.mark.parametrize("good, bad, words", URDF_NUMBERS, ids=[w for _, _, w in URDF_NUMBERS])
def test_every_urdf_number_is_checked(client, good, bad, words):
    text = _two_link_urdf()
    assert good in text
    ok = _post(client, "leg.urdf", text, **MJCF_LEG)
    assert ok.status_code == 202, ok.text[:300]  # the valid file is measured
    r = _post(client, "leg.urdf", text.replace(good, bad, 1), **MJCF_LEG)
    assert r.status_code == 422, r.text[:300]
    assert words in r.json()["message"] and "finite" in r.json()["message"], r.json()["message"]


MJCF_NUMBERS = [
    ('range="-1 1"', 'range="nan 1"', "joint 'hip_pitch' has range"),
    ('mass="2"', 'mass="inf"', "body 'thigh' has inertial mass"),
    ('pos="0 0 -0.2" mass="1"', 'pos="0 nan -0.2" mass="1"', "body 'shin' has inertial pos"),
    ('gear="10" ctrlrange="-5 5"/><motor name="m_knee"', 'gear="1e400" ctrlrange="-5 5"/><motor name="m_knee"',
     "motor 'm_hip' has gear"),
    ('diaginertia="0.02 0.02 0.002"', 'fullinertia="0.02 0.02 0.002 0 0 nan"', "fullinertia"),
]


@pytest.mark.parametrize("good, bad, words", MJCF_NUMBERS, ids=[w for _, _, w in MJCF_NUMBERS])
def test_every_mjcf_number_is_checked(client, good, bad, words):
    text = mjcf_with("")
    assert good in text
    r = _post(client, "leg.xml", text.replace(good, bad, 1), **MJCF_LEG)
    assert r.status_code == 422, r.text[:300]
    assert words in r.json()["message"] and "finite" in r.json()["message"], r.json()["message"]


def test_mjcf_diaginertia_is_accepted_and_a_zero_gear_refused(client):
    r = _post(client, "leg.xml", mjcf_with(""), **MJCF_LEG)  # every body uses diaginertia
    assert r.status_code == 202, r.text[:300]
    zero = mjcf_with("").replace('<motor name="m_knee" joint="knee" gear="10"', '<motor name="m_knee" joint="knee" '
                                 'gear="0"')
    r = _post(client, "leg.xml", zero, **MJCF_LEG)
    assert r.status_code == 422, r.text[:300]
    assert "actuator 'm_knee'" in r.json()["message"] and "gear 0" in r.json()["message"], r.json()["message"]
