"""Issue 10 items 5-7: the Design tab's file upload and the tab's background work.

5: the design comment is found in linear time (a hostile file timed against a 4x larger one: the ratio,
   not a wall-clock limit). 6: a design the server could not store never reaches a tab, and /api/scene
   answers for everyone when one tab cannot be read. 7: a URDF whose body contradicts its comment is refused.
"""

from __future__ import annotations

import contextlib
import io
import time

import pytest

from decart_kin.design import default_design, dumps
from decart_kin.design.check import design_from_uploaded_urdf
from decart_kin.errors import InvalidDesign
from decart_kin.models import design_urdf_bytes
from decart_kin.urdf import design_from_urdf

from .timing import time_ratio

HOSTILE_LINE = b"<!-- decart-design\n"



def _refused(data: bytes) -> None:
    with pytest.raises(InvalidDesign):
        design_from_urdf(data)


def test_design_comment_search_is_linear_on_a_hostile_file():
    small = HOSTILE_LINE * 2_500  # 48 KB (the old regex took ~0.5 s here, ~9 s at 4x)
    large = HOSTILE_LINE * 10_000  # 190 KB, under the 1 MB upload cap
    ratio = time_ratio(lambda: _refused(large), lambda: _refused(small))
    assert ratio < 8.0, f"4x the input took {ratio:.1f}x the time (linear: ~4, quadratic: ~16)"


def test_design_comment_is_still_found_behind_hostile_lines():
    good = design_urdf_bytes(default_design())
    assert design_from_urdf(HOSTILE_LINE.replace(b"<!-- ", b"<!-x ") * 100 + good).digest() == default_design().digest()


def test_uploaded_urdf_body_must_match_its_comment():
    d = default_design()
    good = design_urdf_bytes(d)
    assert design_from_uploaded_urdf(good).digest() == d.digest()
    from decart_kin.models import serial_urdf_bytes

    assert design_from_uploaded_urdf(serial_urdf_bytes(d)).digest() == d.digest()  # DecARt-S exports too
    text = good.decode()
    limit = text.index('effort="')
    tampered = (text[:limit] + 'effort="9999' + text[limit + len('effort="'):]).encode()  # body edited, comment not
    assert tampered != good and design_from_urdf(tampered).digest() == d.digest()  # the comment alone says OK
    with pytest.raises(InvalidDesign, match="differ from the URDF of the design"):
        design_from_uploaded_urdf(tampered)
    with pytest.raises(InvalidDesign, match="well-formed"):
        design_from_uploaded_urdf(good[: len(good) // 2])



@pytest.fixture()
def tab_and_app():
    """An app with its 3D scene, and one tab built on viser's server (no browser) registered in it."""
    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.scene.panels import build_panels
    from app.scene.server import Tab
    from app.scene.session import Session

    app = create_app(scene=True)
    with TestClient(app, base_url="http://127.0.0.1") as client:
        explorer = app.state.scene
        with contextlib.redirect_stdout(io.StringIO()):
            session = Session(explorer.server, app.state.explorer)
            panels = build_panels(session)
        tab = Tab(session, panels)
        explorer.tabs[-1] = tab
        try:
            yield tab, client
        finally:
            explorer.tabs.pop(-1, None)
            session.close()


def test_hostile_upload_stays_out_of_the_tab_and_the_api(tab_and_app):
    tab, client = tab_and_app
    panel = tab.panels.design
    runs = tab.panels.fast.runs
    before, run_count = tab.session.design.digest(), runs.run_count
    for name, data in [("foo.toml", ("foo = 1\n" + dumps(default_design())).encode()),
                       ("deep.toml", (dumps(default_design()) + "[x]\ny = " + "[" * 5000 + "]" * 5000 + "\n").encode()),
                       ("bomb.urdf", HOSTILE_LINE * 20_000)]:
        assert panel.load_file(name, data) is False
        assert "Refused" in panel.message.content
    time.sleep(0.5)  # a live FAST re-run would start after its debounce
    assert tab.session.design.digest() == before and runs.run_count == run_count
    r = client.get("/api/scene")
    assert r.status_code == 200 and r.json()["sessions"][0]["design_digest"] == before
    assert client.get("/api/health").status_code == 200


def test_one_unreadable_tab_does_not_fail_api_scene(tab_and_app):
    tab, client = tab_and_app
    good = tab.session.design

    class Broken:
        def digest(self) -> str:
            raise RuntimeError("a tab in a bad state")

    tab.session.design = Broken()  # type: ignore[assignment]
    try:
        r = client.get("/api/scene")
        assert r.status_code == 200, r.text[:300]
        (entry,) = r.json()["sessions"]
        assert entry["error"] and "could not be read" in entry["error"]
        assert client.get("/api/design").status_code == 200
    finally:
        tab.session.design = good
    r = client.get("/api/scene")
    assert r.status_code == 200 and r.json()["sessions"][0]["error"] is None


def test_a_refused_fast_run_is_shown_in_its_tab_only(tab_and_app):
    from app.jobs import JobLimits

    tab, client = tab_and_app
    jobs = tab.session.state.jobs
    jobs.limits = JobLimits(max_per_client=1)  # this tab may run one leg only
    runs = tab.panels.fast.runs
    runs.run()  # no exception escapes (it would kill the live-FAST timer thread)
    assert runs.status["DecARt-S"] == "failed" and "per client" in runs.message, (runs.status, runs.message)
    r = client.get("/api/scene")
    assert r.status_code == 200 and r.json()["sessions"][0]["error"] is None
    assert client.post("/api/fast", json={}).status_code == 202  # another client (the API) is not limited by it
