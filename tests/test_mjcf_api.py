"""``GET /api/model``: the MJCF (and URDF) of the server's design, and a 422 for a bad format."""

from __future__ import annotations

import mujoco
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from decart_kin.mjcf import LOOPS, design_from_mjcf


@pytest.fixture()
def client():
    with TestClient(create_app(scene=False), base_url="http://127.0.0.1") as c:
        yield c


def test_mjcf_download_loads_in_mujoco_with_its_loops(client):
    r = client.get("/api/model", params={"format": "mjcf"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/xml")
    assert r.headers["content-disposition"].endswith('.xml"')
    m = mujoco.MjModel.from_xml_string(r.text)
    assert m.nu == 6 and {m.equality(i).name for i in range(m.neq)} >= set(LOOPS)
    assert design_from_mjcf(r.content).digest() == client.get("/api/design").json()["digest"]


def test_serial_mjcf_and_urdf_formats(client):
    r = client.get("/api/model", params={"format": "mjcf", "serial": "true"})
    assert r.status_code == 200 and mujoco.MjModel.from_xml_string(r.text).neq == 0
    r = client.get("/api/model", params={"format": "urdf"})
    assert r.status_code == 200 and r.content == client.get("/api/urdf").content
    assert r.headers["content-disposition"].endswith('.urdf"')


def test_bad_format_is_a_422_naming_the_valid_ones(client):
    r = client.get("/api/model", params={"format": "sdf"})
    assert r.status_code == 422
    body = r.text
    assert "mjcf" in body and "urdf" in body


def test_export_tab_offers_the_mjcf_of_its_design():
    from types import SimpleNamespace

    from app.scene.export.panel import ExportPanel
    from decart_kin.design import default_design
    from decart_kin.mjcf import mjcf_bytes

    design = default_design().with_values({"thigh_length": 0.31})
    panel = ExportPanel.__new__(ExportPanel)
    panel.s = SimpleNamespace(design=design)  # files() reads only the tab's design
    name, data = panel.files("mjcf")
    assert name.endswith(".xml") and data == mjcf_bytes(design)
    assert design_from_mjcf(data) == design


@pytest.mark.parametrize(("fmt", "serial", "suffix"), [("mjcf", False, ".xml"), ("mjcf", True, ".xml"),
                                                       ("urdf", False, ".urdf"), ("urdf", True, ".urdf")])
def test_download_names_are_the_export_tabs(client, fmt, serial, suffix):
    """The attachment is named as the Export tab names the same file: design name, ``_s`` for DecARt-S, digest."""
    digest = client.get("/api/design").json()["digest"][:8]
    r = client.get("/api/model", params={"format": fmt, "serial": str(serial).lower()})
    assert r.status_code == 200
    name = r.headers["content-disposition"].split('filename="', 1)[1].rstrip('"')
    assert name.endswith(f"{'_s' if serial else ''}_{digest}{suffix}")
