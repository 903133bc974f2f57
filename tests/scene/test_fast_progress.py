"""A FAST run shows its progress as it goes: the bar and one line per trial (duration tried, pass/fail)."""

from __future__ import annotations

from app.scene.events import FastFinished, FastUpdated


def test_a_run_reports_each_trial_as_it_goes(tab, wait_for):
    s, fast = tab.session, tab.panels.fast
    seen: list[FastUpdated] = []
    s.events.subscribe(FastUpdated, seen.append)
    fast.runs.run()
    wait_for(lambda: any(isinstance(e, FastFinished) for e in seen), timeout_s=120, what="the run")
    result = fast.runs.results["DecARt"]
    tried = {f"{t.duration_s:.3f}": t.passed for t in result.trials}
    lines = seen[-1].trials["DecARt"]
    assert lines, "no trial line was shown"
    for line in lines:  # every line is a trial of the result, with its verdict
        dur, verdict = line.removeprefix("T = ").split(" s ")
        assert tried[dur] == (verdict == "passed"), line
    during = [e.progress for e in seen if not isinstance(e, FastFinished)]
    assert any(0.0 < p < 1.0 for p in during), f"the bar never moved between 0 and 1: {during}"
    s.flush()
    assert "trials (" in fast.trial_log.content and "✓" in fast.trial_log.content  # every trial, once done


def test_the_limit_chart_draws_pass_and_fail_differently_for_both_legs(tab, wait_for):
    from app.scene.fast.chart import charts
    from decart_kin.fast.plot import limit_chart

    s, fast = tab.session, tab.panels.fast
    done: list[FastFinished] = []
    s.events.subscribe(FastFinished, done.append)
    fast.runs.run()
    wait_for(lambda: done, timeout_s=120, what="the run")
    assert len(fast.charts) == 3 and "DecARt" in fast.chart_note.content
    for leg in ("DecARt", "DecARt-S"):
        fast.chart_leg.value = leg
        assert len(fast.charts) == 3
        torque, speed, error = charts(limit_chart(fast.runs.results[leg]))
        assert torque.title.startswith(f"{leg}:")
        passes = [x for x in torque.series if " pass " in x["label"]]
        fails = [x for x in torque.series if " fail " in x["label"]]
        assert passes and fails and all("dash" in x for x in fails) and not any("dash" in x for x in passes)
        # the legend names the style (its swatch is a plain colour): issue 25
        assert all(x["label"].endswith("╌╌ dashed") for x in fails + [error.series[-1]])
        assert all(x["label"].endswith("── solid") for x in passes + [error.series[-2]])
        assert any("saturated" in x["label"] for x in torque.series + speed.series)  # the limit is marked
        assert len(error.data) == 4 and set(error.data[1]) == {0.1}  # bound, then pass and fail
        assert all(len(col) == len(torque.data[0]) for col in torque.data)
