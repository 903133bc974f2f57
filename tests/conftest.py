"""Shared fixtures: the default design, its generated URDF on disk and its Pinocchio model."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from decart_kin.fast.peers import PEERS, peer_path

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("DECART_SHARED", REPO.parent / "shared"))

settings.register_profile("ci", max_examples=200, deadline=None, derandomize=True)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture(scope="session")
def design():
    from decart_kin.design import default_design

    return default_design()


@pytest.fixture(scope="session")
def urdf_path(tmp_path_factory, design) -> Path:
    """The URDF generated from the default design, written to a temp file (independent of urdf/decart.urdf)."""
    from decart_kin.urdf import write_urdf

    return write_urdf(design, tmp_path_factory.mktemp("urdf") / "decart.urdf")


@pytest.fixture(scope="session")
def pin_model(urdf_path):
    import pinocchio as pin

    return pin.buildModelFromUrdf(str(urdf_path), mimic=True)


@pytest.fixture(scope="session")
def pin_fk(pin_model):
    """Pinocchio FK of a frame: f(q, frame) -> (position (3,), rotation (3, 3))."""
    import pinocchio as pin

    data = pin_model.createData()

    def fk(q, frame: str = "sole"):
        pin.framesForwardKinematics(pin_model, data, np.asarray(q, dtype=float))
        M = data.oMf[pin_model.getFrameId(frame)]
        return np.array(M.translation), np.array(M.rotation)

    return fk


@pytest.fixture()
def manager():
    """``manager(**limits)``: a job manager with those :class:`app.jobs.JobLimits`, shut down after the test."""
    from app.jobs import JobLimits, JobManager

    made: list[JobManager] = []

    def make(**limits) -> JobManager:
        jm = JobManager(limits=JobLimits(**limits))
        made.append(jm)
        return jm

    yield make
    for jm in made:
        jm.shutdown()


@pytest.fixture(params=sorted(PEERS))
def peer(request):
    """(path, table arguments) of each peer URDF of ``../shared/peers``, one test each; skipped when absent."""
    path = peer_path(request.param)
    if path is None:
        pytest.skip(f"{request.param} absent from ../shared/peers")
    return path, PEERS[request.param]
