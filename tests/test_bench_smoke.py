"""The benchmarks run (tiny sizes) and end with one JSON line: they must not rot between releases.

No timing is asserted; the figures only have to be there and finite.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import pytest

from tests.conftest import REPO


def _last_json(args: list[str], timeout_s: float = 240) -> dict:
    # the checkout's packages first: a script's sys.path starts at bench/, where an installed copy would win
    path = os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH", "")) if p)
    env = {**os.environ, "PYTHONPATH": path}
    out = subprocess.run(
        [sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=timeout_s, check=True, env=env
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.slow
@pytest.mark.parametrize(
    "args,keys",
    [
        (["bench/ik_bench.py", "--n", "20000", "--sample", "5"], ["batch_poses_per_s", "ratio_dls_over_single"]),
        (["bench/rods_bench.py", "--n", "2000", "--sample", "5", "--repeat", "1"], ["n_poses"]),
        (["bench/ui_latency.py", "--n", "30", "--fast-n", "1"], ["p95_ms", "capability_force_p95_ms", "settle_s",
                                                            "speedup_p95_vs_stock", "fast_identical",
                                                            "fast_speedup_p50_old_path_over_warm"]),
        (["bench/fast_bench.py", "--repeat", "1"], ["legs"]),
        (["bench/fast_sensitivity.py"], ["rows", "wall_s"]),
        (["bench/study_bench.py", "--n", "1"], ["points_per_s_1_worker", "scaling_efficiency"]),
        (["bench/soak.py", "--seconds", "3", "--clients", "2", "--baseline", "5"],
         ["requests", "errors_5xx", "rss_growth_mb", "idle_cancel_max_ms", "idle_cancel_gone_max_ms",
          "probe_load_gone_p95_ms"]),
        (["bench/ui_load.py", "--runs", "1"], ["median_s", "baseline_median_s"]),
    ],
    ids=["ik", "rods", "ui", "fast", "fast_sensitivity", "study", "soak", "ui_load"],
)
def test_benchmark_runs_and_prints_its_json_figures(args, keys):
    figures = _last_json(args)
    for k in keys:
        assert k in figures
        v = figures[k]
        if isinstance(v, float):
            assert math.isfinite(v) and v > 0


@pytest.mark.slow
def test_fast_table_writes_its_table_and_chart(tmp_path):
    figures = _last_json(["bench/fast_table.py", "--out", str(tmp_path)])
    assert (tmp_path / "fast_table.md").read_text().count("| DecARt") >= 2
    assert (tmp_path / "fast_table.png").stat().st_size > 1000
    assert figures
