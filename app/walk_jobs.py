"""Walking jobs for :mod:`app.jobs`: one ``decart walk`` run or search as a picklable job function.

A :class:`WalkJob` carries the plan of :func:`decart_kin.walk.options.walk_plan` (the CLI's one
validator, so the API takes exactly the CLI's options) and returns the CLI's ``--json`` object. A search
runs its trials one after another in the job's worker (a job worker cannot start processes of its own),
so its work is bounded: at most :data:`MAX_SEARCH_SIM_S` simulated seconds in its worst case (trials
times trial length), refused with 422 naming the bound otherwise; a running job is also stopped by the
pool's time limit (:attr:`app.jobs.JobLimits.time_limit_s`).
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Final

from decart_kin.errors import InvalidInput
from decart_kin.walk.config import RobotRef, WalkConfig
from decart_kin.walk.search import SearchSpec

from .jobs import Progress

#: Most simulated seconds a search job may need in its worst case (its trials one after another).
MAX_SEARCH_SIM_S: Final = 200.0


@dataclass(frozen=True)
class WalkJob:
    """One walk (``config``) or one search (``spec``) of the robot ``ref``, run in a job worker."""

    ref: RobotRef
    config: WalkConfig | None = None
    spec: SearchSpec | None = None

    def __call__(self, progress: Progress, cancel: threading.Event) -> dict[str, Any]:
        """Run it (in the worker process); returns the CLI's ``--json`` object."""
        from decart_kin.walk import simulate
        from decart_kin.walk.search import Inline, find, robot_of

        robot = robot_of(self.ref)
        if self.config is not None:
            result = simulate(robot, self.config, progress=lambda f: progress(f, "simulating"),
                              cancel=cancel.is_set)
            result.robot = self.ref.name  # decart, decart_s or g1 (the model's own name may differ)
            return result.to_json()
        if self.spec is None:
            raise InvalidInput("a walk job needs a walk (config) or a search (spec); it was given neither")
        return find(self.ref, self.spec, backend=Inline(1), progress=progress, cancel=cancel.is_set).to_json()


def walk_job(options: Mapping[str, Any], design_toml: str | None) -> WalkJob:
    """The job of the CLI options ``options`` on the server's design; bad or too costly options raise InvalidInput."""
    from decart_kin.walk.options import walk_plan

    plan = walk_plan(options, design_toml=design_toml)
    if plan.spec is not None:
        spec = plan.spec
        longest = spec.length_at(spec.grid()[-1])
        work = spec.max_trials(1) * longest
        if work > MAX_SEARCH_SIM_S:
            raise InvalidInput(f"duration {longest:g} s: a {spec.kind} search of up to "
                               f"{spec.max_trials(1)} trials needs up to {work:g} simulated seconds; "
                               f"a server job may use at most {MAX_SEARCH_SIM_S:g} s (shorter trials, or the CLI)")
    return WalkJob(ref=plan.ref, config=plan.config, spec=plan.spec)


__all__ = ["MAX_SEARCH_SIM_S", "WalkJob", "walk_job"]
