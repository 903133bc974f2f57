"""The `decart ik` contract: JSON keys, Pinocchio-checked error, unreachable targets exit non-zero."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from decart_kin.cli import main


def _ik(capsys, *args):
    rc = main(["ik", *args])
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.mark.parametrize(
    "x,y,h,r,p,w",
    [(0.0, 0.0, 0.7, 0, 0, 0), (0.12, -0.05, 0.55, 0.1, -0.2, 0.3), (-0.2, 0.1, 0.45, -0.1, 0.2, -0.2)],
)
def test_ik_json_drives_the_committed_urdf_to_the_target(capsys, x, y, h, r, p, w):
    import pinocchio as pin

    rc, out, _ = _ik(
        capsys,
        "--x",
        str(x),
        "--y",
        str(y),
        "--height",
        str(h),
        "--roll",
        str(r),
        "--pitch",
        str(p),
        "--yaw",
        str(w),
        "--json",
    )
    assert rc == 0
    res = json.loads(out)
    assert {"joints", "urdf", "foot_frame", "fk_error_m"} <= set(res)
    # Independent check: load the reported URDF with mimic joints, set the reported joints, read the frame.
    model = pin.buildModelFromUrdf(res["urdf"], mimic=True)
    data = model.createData()
    q = np.array([res["joints"][model.names[i]] for i in range(1, model.njoints) if model.joints[i].nq == 1])
    pin.framesForwardKinematics(model, data, q)
    pos = data.oMf[model.getFrameId(res["foot_frame"])].translation
    assert np.linalg.norm(pos - [x, y, -h]) < 1e-9
    assert res["fk_error_m"] < 1e-9
    # mimic joints are reported with their multiplier applied
    assert res["joints"]["knee_upper"] == -res["joints"]["leg_length"]


def test_ik_unreachable_exits_nonzero_with_range_on_stderr(capsys):
    rc, out, err = _ik(capsys, "--x", "0", "--y", "0", "--height", "0.9", "--json")
    assert rc != 0 and out == ""
    assert "out of reach" in err and "0.2099 to 0.7200 m" in err


def test_ik_published_form_reports_its_error(capsys):
    rc, out, _ = _ik(capsys, "--x", "0.15", "--y", "0.15", "--height", "0.55", "--pitch", "-0.6", "--form", "published",
                     "--json")
    assert rc == 0
    assert json.loads(out)["fk_error_m"] > 0.01


def test_ik_rejects_non_numbers():
    r = subprocess.run(
        [sys.executable, "-m", "decart_kin.cli", "ik", "--x", "nan", "--y", "0", "--height", "0.6"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "'nan' is not a finite number" in r.stderr


def test_ik_text_output(capsys):
    rc, out, _ = _ik(capsys, "--x", "0.05", "--y", "0", "--height", "0.6")
    assert rc == 0 and "leg_length" in out and "Pinocchio FK of sole" in out
