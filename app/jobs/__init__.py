"""Background jobs (FAST runs) in a pool of killable worker processes; the package's public face.

The parts are private modules: the job manager with its slots, limits and cancellation
(``_manager``), the job record, limits and refusal (``_types``), the worker processes
(``_worker``) and the FAST job a tab or the API submits (``_fast``).
"""

from __future__ import annotations

from ._fast import FastJob, FastJobResult, design_fields, design_from_fields, fast_job, fast_params
from ._manager import JobManager
from ._types import FINISHED, Job, JobFn, JobLimits, JobRefused, JobSnapshot, Progress, Status, client_key

__all__ = [
    "FINISHED",
    "FastJob",
    "FastJobResult",
    "Job",
    "JobFn",
    "JobLimits",
    "JobManager",
    "JobRefused",
    "JobSnapshot",
    "Progress",
    "Status",
    "client_key",
    "design_fields",
    "design_from_fields",
    "fast_job",
    "fast_params",
]
