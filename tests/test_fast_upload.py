"""``POST /api/fast`` with an uploaded URDF/MJCF (``model``): a result like the CLI's, every refusal a 422."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from decart_kin.fast.peers import peers_dir
from tests.test_fast_errors import two_link

CASSIE = peers_dir() / "cassie" / "cassie_fixed.xml"
COARSE = {"resolution_s": 0.01, "dt_s": 0.002}


@pytest.fixture()
def client():
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
        yield c


def _model(text: str, filename: str = "leg.urdf", **over):
    return {"filename": filename, "content": text, "foot_frame": "foot", "hip_pitch_joint": "hip_pitch",
            "leg_joints": ["hip_pitch", "knee"], "knee_joint": "knee", **over}


def without_files(text: str) -> str:
    """An MJCF with no file reference (an upload may have none): meshes, textures and the geoms using them dropped.

    Cassie's bodies have explicit inertials, so the leg FAST measures is the same.
    """
    import xml.etree.ElementTree as ET

    root = ET.fromstring(text)
    for parent in root.iter():
        for child in list(parent):
            if child.tag in ("mesh", "texture") or (child.tag == "geom" and "mesh" in child.attrib):
                parent.remove(child)
            for key in ("file", "meshdir", "texturedir", "texture"):
                child.attrib.pop(key, None)
    return ET.tostring(root, encoding="unicode")


def _done(client, r):
    assert r.status_code == 202, r.text
    job = r.json()
    snap = client.app.state.explorer.jobs.wait(job["id"], timeout_s=120)
    assert snap["status"] == "done", snap
    return client.get(f"/api/fast/{job['id']}").json()["result"]


def test_uploaded_urdf_gives_the_cli_result(client, tmp_path):
    from decart_kin.fast import FastParams, fast_for_urdf

    text = two_link()
    body = _done(client, client.post("/api/fast", json={"model": _model(text), "params": COARSE}))
    p = tmp_path / "leg.urdf"
    p.write_text(text)
    direct = fast_for_urdf(p, "foot", "hip_pitch", ["hip_pitch", "knee"], "knee", params=FastParams(**COARSE))
    assert body["fast_s"] == direct.fast_s and body["leg"] == "leg"
    assert body["design_digest"].startswith("file:") and body["serial"] is False


@pytest.mark.skipif(not CASSIE.is_file(), reason="../shared/peers/cassie absent")
@pytest.mark.parametrize("springs", ["rigid", "compliant"])
def test_uploaded_cassie_mjcf_with_its_loops(client, springs):
    model = {"filename": "cassie_fixed.xml", "content": without_files(CASSIE.read_text()), "foot_frame": "left-foot",
             "hip_pitch_joint": "left-hip-pitch", "knee_joint": "left-knee",
             "leg_joints": ["left-hip-roll", "left-hip-yaw", "left-hip-pitch", "left-knee", "left-shin",
                            "left-tarsus", "left-foot"]}
    params = {"resolution_s": 0.01, "springs": springs}
    body = _done(client, client.post("/api/fast", json={"model": model, "params": params}))
    assert body["constraints"] == 2 and 0 < body["max_loop_residual_m"] < 2e-4
    assert len(body["actuated_joints"]) == 5 and body["fast_s"] > 0.2 and body["status"] == "ok"
    assert body["model"]["springs"] == springs


@pytest.mark.parametrize("over, text, match", [
    ({"filename": "../etc/leg.urdf"}, None, "filename"),
    ({"filename": "leg.stl"}, None, "filename"),
    ({"leg_joints": ["hip_pitch"]}, None, "leg_joints"),
    ({}, '<!DOCTYPE x [<!ENTITY a "b">]>' + two_link(), "DOCTYPE declaration"),
    ({}, two_link(mass="-1"), "mass -1 kg"),
    ({"leg_joints": ["hip_pitch", "kne"], "knee_joint": "kne"}, None, "'kne' not in the model"),
    ({"filename": "m.xml"}, '<mujoco model="m"><include file="/etc/passwd"/></mujoco>', "uses <include>"),
])
def test_bad_uploads_are_422_naming_the_problem(client, over, text, match):
    r = client.post("/api/fast", json={"model": _model(text or two_link(), **over)})
    assert r.status_code == 422, r.text
    assert match in r.text


def test_oversize_upload_is_refused(client):
    r = client.post("/api/fast", json={"model": _model("<robot>" + " " * 1_600_000 + "</robot>")})
    assert r.status_code in (413, 422), r.text  # the body limit (413) or the field's (422), never a 5xx


def test_serial_with_a_model_is_refused(client):
    r = client.post("/api/fast", json={"model": _model(two_link()), "serial": True})
    assert r.status_code == 422 and "serial applies to the current design" in r.text
