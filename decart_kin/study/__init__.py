"""Design studies: FAST of DecARt and DecARt-S over grids, quasi-random samples and catalogue actuators.

Public API::

    from decart_kin.study import Space, space_from_args, run_study, make_backend, StudySummary
    space = space_from_args(vary=["leg_pitch_motor.effort=60:240:4"])
    summary = run_study(space, "out/", backend=make_backend(workers=2))

Results go to ``DIR/results.parquet`` (one row per point; see docs/study.md for the columns).
"""

from ._execute import Backend, DaskBackend, LocalPool, make_backend
from ._run import StudyInterrupted, StudySummary, point_id, run_study
from ._space import Axis, Choice, Range, Space, space_from_args

__all__ = [
    "Axis",
    "Backend",
    "Choice",
    "DaskBackend",
    "LocalPool",
    "Range",
    "Space",
    "StudyInterrupted",
    "StudySummary",
    "make_backend",
    "point_id",
    "run_study",
    "space_from_args",
]
