"""The Walk tab's parts without a browser: the worker processes' limit and lifetime, the drawn biped, the charts."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from types import SimpleNamespace

import numpy as np
import pytest

from app.scene.walk import _worker
from app.scene.walk._charts import WalkHistory, chart_data
from app.scene.walk._worker import MAX_WALK_PROCESSES, WalkProcess, WalkRefused, WalkRequest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _bad_request() -> WalkRequest:
    """A walk whose worker fails at once (its design does not parse): cheap processes for the limit tests."""
    return WalkRequest(robot="decart", design_toml="this is = not [a design", speed_mps=0.5, duration_s=1.0)


def test_walks_past_the_server_limit_are_refused_naming_it_and_stopping_frees_the_slots():
    assert _worker.slots_in_use() == 0
    procs = [WalkProcess(_bad_request()) for _ in range(MAX_WALK_PROCESSES)]
    try:
        with pytest.raises(WalkRefused, match=f"the limit is {MAX_WALK_PROCESSES}"):
            WalkProcess(_bad_request())
        assert _worker.refusal_message(1) is not None
        msg = procs[0].get(60.0)  # the worker says why it could not walk: a message, not a crash
        assert msg is not None and msg[0] == "error" and "design" in msg[1].lower()
    finally:
        codes = [p.stop(grace_s=5.0) for p in procs]
    assert all(c is not None for c in codes), codes  # every process was reaped
    assert all(not p.alive for p in procs)
    assert _worker.slots_in_use() == 0 and _worker.refusal_message(MAX_WALK_PROCESSES) is None


def test_a_walk_worker_ends_when_its_server_process_is_killed():
    parent = textwrap.dedent(f"""
        import os, sys, time
        sys.path.insert(0, {REPO!r})
        from app.scene.walk._worker import WalkProcess, WalkRequest
        from decart_kin.design import default_design, dumps
        if __name__ == "__main__":
            p = WalkProcess(WalkRequest(robot="decart", design_toml=dumps(default_design()), speed_mps=0.5,
                                        duration_s=60.0))
            print(p.process.pid, flush=True)
            time.sleep(1.0)
            os._exit(9)  # as a SIGKILLed server: no cleanup of any kind
    """)
    out = subprocess.run([sys.executable, "-c", parent], capture_output=True, text=True, timeout=120, cwd=REPO)
    pid = int(out.stdout.split()[0])
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and os.path.exists(f"/proc/{pid}") and _state(pid) not in ("Z", "X"):
        time.sleep(0.2)
    assert not os.path.exists(f"/proc/{pid}") or _state(pid) in ("Z", "X"), "the worker outlived its parent"


def _state(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "X"


class _Node(SimpleNamespace):
    def remove(self) -> None:
        self.removed = True


class _Scene:
    """Records the nodes a view adds (name -> node with position, wxyz)."""

    def __init__(self) -> None:
        self.nodes: dict[str, _Node] = {}

    def add_frame(self, name, show_axes=False, **kw):
        self.nodes[name] = _Node(position=np.zeros(3), wxyz=np.array([1.0, 0, 0, 0]), **kw)
        return self.nodes[name]

    def add_mesh_simple(self, name, vertices, faces, **kw):
        self.nodes[name] = _Node(vertices=vertices, faces=faces, **kw)
        return self.nodes[name]


def _quat_matrix(wxyz) -> np.ndarray:
    import mujoco

    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(wxyz, float))
    return m.reshape(3, 3)


def test_the_drawn_biped_puts_every_geom_where_mujoco_does():
    pytest.importorskip("pinocchio")
    import mujoco

    from app.scene.walk._body import BipedView
    from decart_kin.biped import decart_robot
    from decart_kin.design import default_design
    from decart_kin.walk._simulate import build_plant
    from decart_kin.walk.config import WalkConfig

    model, data, _ = build_plant(decart_robot(default_design()), WalkConfig(speed_mps=0.5, duration_s=1.0))
    scene = _Scene()
    view = BipedView(scene, model, "/walk/decart")
    rng = np.random.default_rng(3)
    qpos = np.array(data.qpos) + rng.normal(0.0, 0.2, model.nq)
    qpos[3:7] /= np.linalg.norm(qpos[3:7])
    view.pose(qpos)
    check = mujoco.MjData(model)  # an independent forward pass of MuJoCo's own
    check.qpos[:] = qpos
    mujoco.mj_forward(model, check)
    drawn = 0
    for name, node in scene.nodes.items():
        if "/g" not in name:
            continue
        g = int(name.rsplit("/g", 1)[1])
        body = scene.nodes[name.rsplit("/", 1)[0]]
        Rb = _quat_matrix(body.wxyz)
        pos = np.asarray(body.position) + Rb @ np.asarray(node.position)
        R = Rb @ _quat_matrix(node.wxyz)
        np.testing.assert_allclose(pos, check.geom_xpos[g], atol=1e-9)
        np.testing.assert_allclose(R, check.geom_xmat[g].reshape(3, 3), atol=1e-9)
        # the mesh is the geom's size: its extent along each local axis matches MuJoCo's bounding box
        ext = np.ptp(np.asarray(node.vertices, float), axis=0) / 2
        assert np.all(ext <= model.geom_aabb[g][3:] + 1e-6)
        drawn += 1
    visual = sum(1 for g in range(model.ngeom) if model.geom_bodyid[g] and model.geom_group[g] != 3)
    assert drawn == visual > 50


def test_the_charts_cursor_is_a_vertical_line_at_the_drawn_time():
    h = WalkHistory()
    for k in range(60):
        t = k / 30
        h.add(t, 0.5, 0.4 + 0.001 * k, np.full(12, 0.1 * (k % 10)), 1e-5 * k, 12)
    names = tuple(f"m{j}" for j in range(12))
    d = chart_data(h, 1.005, names)  # between two frames (at 1.0 s and 1.0333 s)
    x, cmd, spd, cursor = d["speed"]
    assert np.all(np.diff(x) >= 0)  # uPlot needs a sorted x column
    assert all(np.all(np.isfinite(c)) for k in d for c in d[k])  # a NaN blanks a uPlot chart
    i = np.flatnonzero(x == 1.005)
    assert len(i) == 2 and cursor[i[0]] == 0.0 and cursor[i[1]] > 0.5
    assert np.all(np.delete(cursor, i[1]) == 0.0)  # on the floor elsewhere: one vertical line
    assert spd[i[0]] == pytest.approx(0.4 + 0.001 * 30.15)  # the data series pass through the cursor unchanged
    assert len(d["torque"]) == 1 + 12 + 1 + 1  # x, each motor, the limit line, the cursor
    d_late = chart_data(h, 1.9, names)
    assert d_late["speed"][0][0] >= 1.9 - 12.0
