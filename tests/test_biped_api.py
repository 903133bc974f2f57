"""``GET /api/model?format=biped_mjcf|biped_urdf``: the walking biped of the server's design."""

from __future__ import annotations

import mujoco
import pinocchio as pin
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from decart_kin.mjcf import design_from_mjcf


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
        yield c


@pytest.mark.parametrize(("serial", "neq", "tag"), [(False, 24, "_biped_"), (True, 0, "_s_biped_")])
def test_biped_mjcf_is_the_plant_of_the_servers_design(client, serial, neq, tag):
    r = client.get("/api/model", params={"format": "biped_mjcf", "serial": str(serial).lower()})
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/xml")
    name = r.headers["content-disposition"].split('filename="', 1)[1].rstrip('"')
    digest = client.get("/api/design").json()["digest"]
    assert tag in name and name.endswith(f"{digest[:8]}.xml")
    m = mujoco.MjModel.from_xml_string(r.text)
    assert m.nu == 12 and m.neq == neq and m.joint(0).name == "root"
    assert float(m.body_mass.sum()) == pytest.approx(34.958 if not serial else 34.798, abs=1e-6)
    assert design_from_mjcf(r.content).digest() == digest


def test_biped_urdf_loads_in_pinocchio_floating(client):
    r = client.get("/api/model", params={"format": "biped_urdf"})
    assert r.status_code == 200
    assert r.headers["content-disposition"].endswith('.urdf"')
    model = pin.buildModelFromXML(r.text, pin.JointModelFreeFlyer(), mimic=True)
    assert model.nq == 19 and model.nv == 18
    assert sum(i.mass for i in model.inertias) == pytest.approx(34.798, abs=1e-6)


def test_unknown_format_names_the_biped_formats(client):
    r = client.get("/api/model", params={"format": "biped_sdf"})
    assert r.status_code == 422 and "biped_mjcf" in r.text and "biped_urdf" in r.text
