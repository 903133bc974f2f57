"""Issue 13 item 11: live FAST in a tab, warm-started on the pool of reused workers, equals a cold search."""

from __future__ import annotations

from app.scene.events import LEGS, FastFinished
from decart_kin.fast import fast_for_design


def test_live_runs_after_design_changes_equal_cold_searches_on_the_same_workers(tab, wait_for):
    s, panels = tab.session, tab.panels
    runs = panels.fast.runs
    assert runs.live and runs.warm
    done: list[FastFinished] = []
    s.events.subscribe(FastFinished, done.append)
    jobs = s.state.jobs
    wait_for(lambda: len(jobs.worker_pids()) == 2, timeout_s=60, what="the pool's workers (started with the tab)")
    pids = set(jobs.worker_pids())
    for k, mass in enumerate((0.55, 0.61)):  # the second run is warm-started from the first
        assert panels.design.apply("thigh_mass", mass)
        digest = s.design.digest()
        wait_for(lambda d=digest: done and done[-1].design_digest == d, timeout_s=120, what=f"live run {k + 1}")
        assert runs.status == {leg: "done" for leg in LEGS}
        for leg in LEGS:
            cold = fast_for_design(s.design, serial=leg == "DecARt-S")
            got = done[-1].results[leg]
            assert got is not None and got.fast_s == cold.fast_s and got.status == cold.status, (k, leg)
            assert runs.hints[leg] == got.fast_s
            assert {"dispatch_s", "compute_s", "delivery_s"} <= set(runs.leg_timing[leg])
        assert set(runs.stamps) >= {"changed", "run", "submitted", "DecARt.final", "DecARt-S.final"}
        assert runs.stamps["run"] >= runs.stamps["changed"]  # the debounce came first
    assert set(jobs.worker_pids()) == pids  # both runs ran on the pre-started workers: no process per job
